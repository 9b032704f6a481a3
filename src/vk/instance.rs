//! The Vulkan instance: the loader, the Khronos validation layer with synchronization
//! validation when asked for, and a debug messenger that logs and counts errors.

use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Arc;

use ash::{ext::debug_utils, vk};
use raw_window_handle::RawDisplayHandle;

use super::{GpuError, VkContext};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

pub struct Instance {
    pub raw: ash::Instance,
    pub entry: ash::Entry,
    debug: Option<(debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// Validation errors counted by the messenger; it points at this counter, which the
    /// `Arc` keeps in place for as long as the messenger lives.
    pub validation_errors: Arc<AtomicU32>,
}

impl Instance {
    /// An instance with validation when `validation` is set, and the extensions to present to
    /// a window on `display` when given.
    pub fn new(validation: bool, display: Option<RawDisplayHandle>) -> Result<Instance, GpuError> {
        // SAFETY: loading the system's Vulkan loader runs its initialisation code; that is what
        // any Vulkan program does.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| GpuError::NoLoader(e.to_string()))?;
        let validation_errors = Arc::new(AtomicU32::new(0));
        if validation {
            // SAFETY: a plain query on a loaded entry.
            let layers = unsafe { entry.enumerate_instance_layer_properties() }
                .context("vkEnumerateInstanceLayerProperties")?;
            let found = layers
                .iter()
                .any(|l| l.layer_name_as_c_str().is_ok_and(|n| n == VALIDATION_LAYER));
            if !found {
                return Err(GpuError::NoValidationLayer);
            }
        }

        let app_info = vk::ApplicationInfo::default()
            .application_name(c"crowd")
            .api_version(vk::API_VERSION_1_3);
        let layers = [VALIDATION_LAYER.as_ptr()];
        let mut extensions = Vec::new();
        if validation {
            extensions.push(debug_utils::NAME.as_ptr());
        }
        if let Some(display) = display {
            extensions.extend_from_slice(
                ash_window::enumerate_required_extensions(display)
                    .context("vkEnumerateInstanceExtensionProperties")?,
            );
        }
        let enabled_features = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut validation_features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&enabled_features);
        let mut instance_debug_info = messenger_info(&validation_errors);
        let mut instance_info = vk::InstanceCreateInfo::default()
            .application_info(&app_info)
            .enabled_extension_names(&extensions);
        if validation {
            instance_info = instance_info
                .enabled_layer_names(&layers)
                .push_next(&mut validation_features)
                // Also reports problems in vkCreateInstance and vkDestroyInstance themselves.
                .push_next(&mut instance_debug_info);
        }
        // SAFETY: the create info and everything it points to live until the call returns.
        let raw =
            unsafe { entry.create_instance(&instance_info, None) }.map_err(
                |result| match result {
                    vk::Result::ERROR_INCOMPATIBLE_DRIVER => GpuError::NoDevice,
                    result => GpuError::Vulkan {
                        what: "vkCreateInstance",
                        result,
                    },
                },
            )?;
        // From here on, Drop destroys what was made.
        let mut instance = Instance {
            raw,
            entry,
            debug: None,
            validation_errors,
        };
        if validation {
            let loader = debug_utils::Instance::new(&instance.entry, &instance.raw);
            let info = messenger_info(&instance.validation_errors);
            // SAFETY: the messenger's user data (the error counter) outlives it: the instance
            // holds the counter and destroys the messenger first.
            let messenger = unsafe { loader.create_debug_utils_messenger(&info, None) }
                .context("vkCreateDebugUtilsMessengerEXT")?;
            instance.debug = Some((loader, messenger));
        }
        Ok(instance)
    }

    pub fn validation_enabled(&self) -> bool {
        self.debug.is_some()
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: the device made from this instance, and with it every object, is gone: the
        // device owns the instance and destroys itself first.
        unsafe {
            if let Some((loader, messenger)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.raw.destroy_instance(None);
        }
    }
}

/// Warnings and errors of every type go to [`debug_callback`], which counts the errors.
fn messenger_info(counter: &Arc<AtomicU32>) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(debug_callback))
        .user_data(Arc::as_ptr(counter) as *mut c_void)
}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes valid callback data; user_data is the instance's error counter,
    // which outlives the messenger.
    unsafe {
        let message = if data.is_null() || (*data).p_message.is_null() {
            "(no message)".into()
        } else {
            CStr::from_ptr((*data).p_message).to_string_lossy()
        };
        if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
            if let Some(counter) = (user_data as *const AtomicU32).as_ref() {
                counter.fetch_add(1, Ordering::SeqCst);
            }
            eprintln!("vulkan validation error: {message}");
        } else {
            eprintln!("vulkan validation warning: {message}");
        }
    }
    vk::FALSE
}
