//! Instance, device and queue, with the Khronos validation layer (and synchronization
//! validation) when asked for, and a debug messenger that logs and counts errors.

use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicU32, Ordering};

use ash::{ext::debug_utils, vk};
use raw_window_handle::{RawDisplayHandle, RawWindowHandle};

use super::{GpuError, VkContext};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// How to set up the GPU.
#[derive(Debug, Clone, Default)]
pub struct GpuOptions {
    /// Turn on the Khronos validation layer with synchronization validation.
    pub validation: bool,
    /// Pick the first device whose name contains this (case-insensitive).
    pub device: Option<String>,
}

impl GpuOptions {
    /// Options from the environment: `CROWD_VALIDATION=1` and `CROWD_DEVICE=name`.
    pub fn from_env() -> GpuOptions {
        GpuOptions {
            validation: std::env::var("CROWD_VALIDATION").is_ok_and(|v| v != "0" && !v.is_empty()),
            device: std::env::var("CROWD_DEVICE").ok().filter(|v| !v.is_empty()),
        }
    }
}

pub struct GpuContext {
    pub instance: ash::Instance,
    pub physical_device: vk::PhysicalDevice,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub properties: vk::PhysicalDeviceProperties,
    pub memory: vk::PhysicalDeviceMemoryProperties,
    /// Whether the queue can write timestamps, and the nanoseconds per tick.
    pub timestamp_period: Option<f32>,
    /// Vulkan 1.3 dynamic rendering, which the draw pass needs.
    pub dynamic_rendering: bool,
    pub command_pool: vk::CommandPool,
    debug: Option<(debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    debug_device: Option<debug_utils::Device>,
    validation_errors: Box<AtomicU32>,
    closed: bool,
    surface_loader: Option<ash::khr::surface::Instance>,
    _entry: ash::Entry,
}

impl GpuContext {
    pub fn new(options: &GpuOptions) -> Result<GpuContext, GpuError> {
        GpuContext::create(options, None).map(|(ctx, _)| ctx)
    }

    /// A context that can present to a window, and the window's surface (destroy it with
    /// [`GpuContext::destroy_surface`] before the context goes).
    pub fn with_window(
        options: &GpuOptions,
        display: RawDisplayHandle,
        window: RawWindowHandle,
    ) -> Result<(GpuContext, vk::SurfaceKHR), GpuError> {
        let (ctx, surface) = GpuContext::create(options, Some((display, window)))?;
        Ok((ctx, surface.expect("a surface was asked for")))
    }

    fn create(
        options: &GpuOptions,
        window: Option<(RawDisplayHandle, RawWindowHandle)>,
    ) -> Result<(GpuContext, Option<vk::SurfaceKHR>), GpuError> {
        // SAFETY: loading the system's Vulkan loader runs its initialisation code; that is what
        // any Vulkan program does.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| GpuError::NoLoader(e.to_string()))?;
        let validation_errors = Box::new(AtomicU32::new(0));

        if options.validation {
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
        if options.validation {
            extensions.push(debug_utils::NAME.as_ptr());
        }
        if let Some((display, _)) = window {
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
        if options.validation {
            instance_info = instance_info
                .enabled_layer_names(&layers)
                .push_next(&mut validation_features)
                // Also reports problems in vkCreateInstance and vkDestroyInstance themselves.
                .push_next(&mut instance_debug_info);
        }
        // SAFETY: the create info and everything it points to live until the call returns.
        let instance = unsafe { entry.create_instance(&instance_info, None) }.map_err(
            |result| match result {
                vk::Result::ERROR_INCOMPATIBLE_DRIVER => GpuError::NoDevice,
                result => GpuError::Vulkan {
                    what: "vkCreateInstance",
                    result,
                },
            },
        )?;

        let debug = if options.validation {
            let loader = debug_utils::Instance::new(&entry, &instance);
            // SAFETY: the messenger's user data (the error counter) is boxed and outlives it.
            let messenger = unsafe {
                loader.create_debug_utils_messenger(&messenger_info(&validation_errors), None)
            }
            .context("vkCreateDebugUtilsMessengerEXT")?;
            Some((loader, messenger))
        } else {
            None
        };

        let surface_loader = window.map(|_| ash::khr::surface::Instance::new(&entry, &instance));
        let surface = match window {
            // SAFETY: the handles come from a live window that outlives the surface.
            Some((display, handle)) => Some(
                unsafe { ash_window::create_surface(&entry, &instance, display, handle, None) }
                    .map_err(|result| GpuError::Vulkan {
                        what: "vkCreate*SurfaceKHR",
                        result,
                    }),
            )
            .transpose(),
            None => Ok(None),
        };
        let picked = surface.and_then(|surface| {
            let can_present = |pd: vk::PhysicalDevice, family: u32| match (&surface_loader, surface)
            {
                // SAFETY: a plain query on a valid device, family and surface.
                (Some(loader), Some(s)) => {
                    unsafe { loader.get_physical_device_surface_support(pd, family, s) }
                        .unwrap_or(false)
                }
                _ => true,
            };
            pick_device(&instance, options.device.as_deref(), can_present).map(|p| (p, surface))
        });
        let ((physical_device, queue_family), surface) = match picked {
            Ok(p) => p,
            Err(e) => {
                // SAFETY: nothing was created from the instance but the messenger (and the
                // surface, which `picked` does not hold on failure).
                unsafe {
                    if let Some((loader, messenger)) = &debug {
                        loader.destroy_debug_utils_messenger(*messenger, None);
                    }
                    instance.destroy_instance(None);
                }
                return Err(e);
            }
        };
        // SAFETY: plain queries on a valid physical device.
        let (properties, memory, queue_props) = unsafe {
            (
                instance.get_physical_device_properties(physical_device),
                instance.get_physical_device_memory_properties(physical_device),
                instance.get_physical_device_queue_family_properties(physical_device),
            )
        };
        let timestamp_period = (queue_props[queue_family as usize].timestamp_valid_bits > 0
            && properties.limits.timestamp_period > 0.0)
            .then_some(properties.limits.timestamp_period);

        let priorities = [1.0];
        let queue_info = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        // Drawing uses dynamic rendering (core in Vulkan 1.3); compute needs nothing beyond 1.1.
        let dynamic_rendering = vk::api_version_major(properties.api_version) > 1
            || vk::api_version_minor(properties.api_version) >= 3;
        let mut features13 = vk::PhysicalDeviceVulkan13Features::default().dynamic_rendering(true);
        let device_extensions = [ash::khr::swapchain::NAME.as_ptr()];
        let mut device_info = vk::DeviceCreateInfo::default().queue_create_infos(&queue_info);
        if surface.is_some() {
            device_info = device_info.enabled_extension_names(&device_extensions);
        }
        if dynamic_rendering {
            device_info = device_info.push_next(&mut features13);
        }
        // SAFETY: the create info lives until the call returns; the queue family exists.
        let device = unsafe { instance.create_device(physical_device, &device_info, None) }
            .context("vkCreateDevice")?;
        // SAFETY: queue 0 of the family was requested above.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid device and create info.
        let command_pool = unsafe { device.create_command_pool(&pool_info, None) }
            .context("vkCreateCommandPool")?;

        let debug_device = debug
            .as_ref()
            .map(|_| debug_utils::Device::new(&instance, &device));

        let ctx = GpuContext {
            instance,
            physical_device,
            device,
            queue,
            queue_family,
            properties,
            memory,
            timestamp_period,
            dynamic_rendering,
            command_pool,
            debug,
            debug_device,
            validation_errors,
            closed: false,
            surface_loader,
            _entry: entry,
        };
        Ok((ctx, surface))
    }

    pub fn surface_loader(&self) -> &ash::khr::surface::Instance {
        self.surface_loader
            .as_ref()
            .expect("the context was made for a window")
    }

    pub fn entry(&self) -> &ash::Entry {
        &self._entry
    }

    /// Destroys a window surface made with this context; the swapchain goes first.
    pub fn destroy_surface(&self, surface: vk::SurfaceKHR) {
        // SAFETY: the caller destroyed the swapchain on the surface.
        unsafe { self.surface_loader().destroy_surface(surface, None) };
    }

    pub fn device_name(&self) -> String {
        self.properties.device_name_as_c_str().map_or_else(
            |_| "unknown device".into(),
            |n| n.to_string_lossy().into_owned(),
        )
    }

    /// Validation errors reported so far (always 0 without validation).
    pub fn validation_errors(&self) -> u32 {
        self.validation_errors.load(Ordering::SeqCst)
    }

    pub fn validation_enabled(&self) -> bool {
        self.debug.is_some()
    }

    /// Names the object in validation messages and debuggers.
    pub fn label<H: vk::Handle>(&self, handle: H, name: &str) {
        let (Some(loader), Ok(name)) = (&self.debug_device, std::ffi::CString::new(name)) else {
            return;
        };
        let info = vk::DebugUtilsObjectNameInfoEXT::default()
            .object_handle(handle)
            .object_name(&name);
        // SAFETY: the handle belongs to this device; naming it has no other effect. A name that
        // cannot be set only makes messages less helpful, so the result is ignored.
        let _ = unsafe { loader.set_debug_utils_object_name(&info) };
    }

    /// Records commands into a one-off command buffer, submits it and waits for it.
    pub fn submit_and_wait(&self, record: impl FnOnce(vk::CommandBuffer)) -> Result<(), GpuError> {
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.command_pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool belongs to this device and is used from this thread only; the
        // command buffer and fence are freed before returning, after the fence has signalled.
        unsafe {
            let cmd = self
                .device
                .allocate_command_buffers(&alloc)
                .context("vkAllocateCommandBuffers")?[0];
            let begin = vk::CommandBufferBeginInfo::default()
                .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            self.device
                .begin_command_buffer(cmd, &begin)
                .context("vkBeginCommandBuffer")?;
            record(cmd);
            self.device
                .end_command_buffer(cmd)
                .context("vkEndCommandBuffer")?;
            let fence = self
                .device
                .create_fence(&vk::FenceCreateInfo::default(), None)
                .context("vkCreateFence")?;
            let cmds = [cmd];
            let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
            let result = self
                .device
                .queue_submit(self.queue, &submit, fence)
                .context("vkQueueSubmit")
                .and_then(|_| {
                    self.device
                        .wait_for_fences(&[fence], true, u64::MAX)
                        .context("vkWaitForFences")
                });
            self.device.destroy_fence(fence, None);
            self.device.free_command_buffers(self.command_pool, &cmds);
            result
        }
    }
}

impl GpuContext {
    /// Destroys the device and instance and returns the validation errors reported over the
    /// context's whole life, teardown included (objects left alive are reported then).
    pub fn close(mut self) -> u32 {
        self.teardown();
        self.validation_errors()
    }

    fn teardown(&mut self) {
        if std::mem::replace(&mut self.closed, true) {
            return;
        }
        // SAFETY: every object made from the device is destroyed by its owner before the
        // context (owners borrow the context); waiting idle makes sure nothing is in flight.
        unsafe {
            let _ = self.device.device_wait_idle();
            self.device.destroy_command_pool(self.command_pool, None);
            self.device.destroy_device(None);
            if let Some((loader, messenger)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

impl Drop for GpuContext {
    fn drop(&mut self) {
        self.teardown();
    }
}

/// A real GPU when there is one (discrete, then integrated, then virtual), the CPU driver
/// otherwise, or the first device whose name contains `wanted`. It needs a queue that does
/// compute and graphics.
fn pick_device(
    instance: &ash::Instance,
    wanted: Option<&str>,
    can_present: impl Fn(vk::PhysicalDevice, u32) -> bool,
) -> Result<(vk::PhysicalDevice, u32), GpuError> {
    // SAFETY: plain queries on a valid instance.
    let devices =
        unsafe { instance.enumerate_physical_devices() }.context("vkEnumeratePhysicalDevices")?;
    let mut candidates = Vec::new();
    for pd in devices {
        // SAFETY: as above.
        let (props, families) = unsafe {
            (
                instance.get_physical_device_properties(pd),
                instance.get_physical_device_queue_family_properties(pd),
            )
        };
        let name = props
            .device_name_as_c_str()
            .map_or_else(|_| String::new(), |n| n.to_string_lossy().into_owned());
        let family = families.iter().enumerate().position(|(i, f)| {
            f.queue_flags
                .contains(vk::QueueFlags::COMPUTE | vk::QueueFlags::GRAPHICS)
                && can_present(pd, i as u32)
        });
        if let Some(family) = family {
            let rank = match props.device_type {
                vk::PhysicalDeviceType::DISCRETE_GPU => 0,
                vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
                vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
                vk::PhysicalDeviceType::CPU => 3,
                _ => 4,
            };
            candidates.push((rank, name, pd, family as u32));
        }
    }
    if candidates.is_empty() {
        return Err(GpuError::NoDevice);
    }
    if let Some(wanted) = wanted {
        let w = wanted.to_lowercase();
        return candidates
            .iter()
            .find(|c| c.1.to_lowercase().contains(&w))
            .map(|c| (c.2, c.3))
            .ok_or_else(|| GpuError::DeviceNotFound {
                wanted: wanted.to_string(),
                available: candidates.iter().map(|c| c.1.clone()).collect(),
            });
    }
    candidates.sort_by_key(|c| c.0);
    Ok((candidates[0].2, candidates[0].3))
}

/// Warnings and errors of every type go to [`debug_callback`], which counts the errors.
fn messenger_info(counter: &AtomicU32) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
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
        .user_data(counter as *const AtomicU32 as *mut c_void)
}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes valid callback data; user_data is the context's boxed counter.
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
