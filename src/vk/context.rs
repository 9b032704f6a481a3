//! The GPU context: instance, device, queue and command pool, chosen and made together, and a
//! window surface when the context is made for a window.

use std::path::PathBuf;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Arc;

use ash::{ext::debug_utils, vk};
use raw_window_handle::{RawDisplayHandle, RawWindowHandle};

use super::device::{pick_device, Device};
use super::instance::Instance;
use super::owned::{Owned, PooledCommandBuffer};
use super::pipeline_cache::{self, PipelineCache};
use super::{GpuError, VkContext};

/// How to set up the GPU.
#[derive(Debug, Clone, Default)]
pub struct GpuOptions {
    /// Turn on the Khronos validation layer with synchronization validation.
    pub validation: bool,
    /// Pick the first device whose name contains this (case-insensitive).
    pub device: Option<String>,
    /// The folder the pipeline cache is kept in between runs; `None`: in memory only.
    pub pipeline_cache: Option<PathBuf>,
}

impl GpuOptions {
    /// Options from the environment: `CROWD_VALIDATION=1`, `CROWD_DEVICE=name`, and the
    /// pipeline cache in [`pipeline_cache::default_folder`].
    pub fn from_env() -> GpuOptions {
        GpuOptions {
            validation: std::env::var("CROWD_VALIDATION").is_ok_and(|v| v != "0" && !v.is_empty()),
            device: std::env::var("CROWD_DEVICE").ok().filter(|v| !v.is_empty()),
            pipeline_cache: pipeline_cache::default_folder(),
        }
    }
}

pub struct GpuContext {
    pub device: Arc<Device>,
    pub physical_device: vk::PhysicalDevice,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub properties: vk::PhysicalDeviceProperties,
    pub memory: vk::PhysicalDeviceMemoryProperties,
    /// Whether the queue can write timestamps, and the nanoseconds per tick.
    pub timestamp_period: Option<f32>,
    /// Vulkan 1.3 dynamic rendering, which the draw pass needs.
    pub dynamic_rendering: bool,
    pub command_pool: Owned<vk::CommandPool>,
    /// Every pipeline is made through it.
    pub pipeline_cache: PipelineCache,
    validation_errors: Arc<AtomicU32>,
}

/// A window's surface; it keeps the device, and so the instance it belongs to, alive.
pub struct Surface {
    pub raw: vk::SurfaceKHR,
    pub loader: ash::khr::surface::Instance,
    _device: Arc<Device>,
}

impl Drop for Surface {
    fn drop(&mut self) {
        // SAFETY: the surface was made from this instance; its swapchain is dropped first
        // (the viewer declares it before the surface).
        unsafe { self.loader.destroy_surface(self.raw, None) };
    }
}

impl GpuContext {
    pub fn new(options: &GpuOptions) -> Result<GpuContext, GpuError> {
        GpuContext::create(options, None).map(|(ctx, _)| ctx)
    }

    /// A context that can present to a window, and the window's surface.
    pub fn with_window(
        options: &GpuOptions,
        display: RawDisplayHandle,
        window: RawWindowHandle,
    ) -> Result<(GpuContext, Surface), GpuError> {
        let (ctx, surface) = GpuContext::create(options, Some((display, window)))?;
        Ok((ctx, surface.expect("a surface was asked for")))
    }

    fn create(
        options: &GpuOptions,
        window: Option<(RawDisplayHandle, RawWindowHandle)>,
    ) -> Result<(GpuContext, Option<Surface>), GpuError> {
        let instance = Instance::new(options.validation, window.map(|(d, _)| d))?;
        // The surface is made before the device, which it decides; it is destroyed by hand on
        // the way out if no device comes of it.
        let surface = match window {
            // SAFETY: the handles come from a live window that outlives the surface.
            Some((display, handle)) => Some(
                unsafe {
                    ash_window::create_surface(
                        &instance.entry,
                        &instance.raw,
                        display,
                        handle,
                        None,
                    )
                }
                .context("vkCreate*SurfaceKHR")?,
            ),
            None => None,
        };
        let surface_loader = ash::khr::surface::Instance::new(&instance.entry, &instance.raw);
        let destroy_surface = |surface: Option<vk::SurfaceKHR>| {
            if let Some(s) = surface {
                // SAFETY: nothing was made from the surface yet.
                unsafe { surface_loader.destroy_surface(s, None) };
            }
        };
        let can_present = |pd: vk::PhysicalDevice, family: u32| match surface {
            // SAFETY: a plain query on a valid device, family and surface.
            Some(s) => unsafe { surface_loader.get_physical_device_surface_support(pd, family, s) }
                .unwrap_or(false),
            None => true,
        };
        let (physical_device, queue_family) =
            match pick_device(&instance.raw, options.device.as_deref(), can_present) {
                Ok(picked) => picked,
                Err(e) => {
                    destroy_surface(surface);
                    return Err(e);
                }
            };
        // SAFETY: plain queries on a valid physical device.
        let (properties, memory, queue_props) = unsafe {
            (
                instance.raw.get_physical_device_properties(physical_device),
                instance
                    .raw
                    .get_physical_device_memory_properties(physical_device),
                instance
                    .raw
                    .get_physical_device_queue_family_properties(physical_device),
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
        let raw = match unsafe {
            instance
                .raw
                .create_device(physical_device, &device_info, None)
        } {
            Ok(raw) => raw,
            Err(result) => {
                destroy_surface(surface);
                return Err(GpuError::Vulkan {
                    what: "vkCreateDevice",
                    result,
                });
            }
        };
        let debug = instance
            .validation_enabled()
            .then(|| debug_utils::Device::new(&instance.raw, &raw));
        let validation_errors = Arc::clone(&instance.validation_errors);
        let device = Arc::new(Device {
            raw,
            debug,
            instance,
        });
        let surface = surface.map(|raw| Surface {
            raw,
            loader: surface_loader.clone(),
            _device: Arc::clone(&device),
        });
        // SAFETY: queue 0 of the family was requested above.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid device and create info.
        let command_pool = unsafe { device.create_command_pool(&pool_info, None) }
            .context("vkCreateCommandPool")?;
        let pipeline_cache =
            PipelineCache::open(&device, &properties, options.pipeline_cache.as_deref())?;
        let ctx = GpuContext {
            command_pool: Owned::new(&device, command_pool),
            pipeline_cache,
            device,
            physical_device,
            queue,
            queue_family,
            properties,
            memory,
            timestamp_period,
            dynamic_rendering,
            validation_errors,
        };
        Ok((ctx, surface))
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
        self.device.instance.validation_enabled()
    }

    /// Names the object in validation messages and debuggers.
    pub fn label<H: vk::Handle>(&self, handle: H, name: &str) {
        let (Some(loader), Ok(name)) = (&self.device.debug, std::ffi::CString::new(name)) else {
            return;
        };
        let info = vk::DebugUtilsObjectNameInfoEXT::default()
            .object_handle(handle)
            .object_name(&name);
        // SAFETY: the handle belongs to this device; naming it has no other effect. A name that
        // cannot be set only makes messages less helpful, so the result is ignored.
        let _ = unsafe { loader.set_debug_utils_object_name(&info) };
    }

    /// A primary command buffer from the context's pool, freed when dropped.
    pub fn command_buffer(&self) -> Result<Owned<PooledCommandBuffer>, GpuError> {
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(*self.command_pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool belongs to this device and is used from this thread only.
        let cmd = unsafe { self.device.allocate_command_buffers(&alloc) }
            .context("vkAllocateCommandBuffers")?[0];
        Ok(Owned::new(
            &self.device,
            PooledCommandBuffer {
                pool: *self.command_pool,
                cmd,
            },
        ))
    }

    /// A fence, signalled already when `signalled`.
    pub fn fence(&self, signalled: bool) -> Result<Owned<vk::Fence>, GpuError> {
        let flags = if signalled {
            vk::FenceCreateFlags::SIGNALED
        } else {
            vk::FenceCreateFlags::empty()
        };
        // SAFETY: valid device and create info.
        let fence = unsafe {
            self.device
                .create_fence(&vk::FenceCreateInfo::default().flags(flags), None)
        }
        .context("vkCreateFence")?;
        Ok(Owned::new(&self.device, fence))
    }

    pub fn semaphore(&self) -> Result<Owned<vk::Semaphore>, GpuError> {
        // SAFETY: valid device and create info.
        let semaphore = unsafe {
            self.device
                .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
        }
        .context("vkCreateSemaphore")?;
        Ok(Owned::new(&self.device, semaphore))
    }

    /// Records commands into a one-off command buffer, submits it and waits for it, so that
    /// nothing the commands used is in flight when this returns.
    pub fn submit_and_wait(&self, record: impl FnOnce(vk::CommandBuffer)) -> Result<(), GpuError> {
        let cmd = self.command_buffer()?;
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the command buffer was just allocated and is recorded from this thread only.
        unsafe { self.device.begin_command_buffer(cmd.cmd, &begin) }
            .context("vkBeginCommandBuffer")?;
        record(cmd.cmd);
        // SAFETY: as above; recording began.
        unsafe { self.device.end_command_buffer(cmd.cmd) }.context("vkEndCommandBuffer")?;
        let fence = self.fence(false)?;
        let cmds = [cmd.cmd];
        let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
        // SAFETY: the command buffer is recorded; the fence is unsignalled and unused. The
        // wait ends before the command buffer and fence are dropped.
        unsafe {
            self.device
                .queue_submit(self.queue, &submit, *fence)
                .context("vkQueueSubmit")?;
            self.device
                .wait_for_fences(&[*fence], true, u64::MAX)
                .context("vkWaitForFences")
        }
    }

    /// Destroys the device and instance and returns the validation errors reported over the
    /// context's whole life, teardown included (objects left alive are reported then). Objects
    /// still held elsewhere keep the device alive, so its teardown cannot be checked: that
    /// counts as one more error.
    pub fn close(self) -> u32 {
        let GpuContext {
            device,
            command_pool,
            pipeline_cache,
            validation_errors,
            ..
        } = self;
        drop(command_pool);
        drop(pipeline_cache);
        let leaked = match Arc::try_unwrap(device) {
            Ok(device) => {
                drop(device);
                0
            }
            Err(shared) => {
                eprintln!(
                    "vulkan teardown: {} objects still hold the device when the context closes",
                    Arc::strong_count(&shared) - 1
                );
                1
            }
        };
        validation_errors.load(Ordering::SeqCst) + leaked
    }
}
