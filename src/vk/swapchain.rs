//! The window's swapchain: made for the window's current size, made again when the window
//! resizes or the swapchain goes out of date.

use ash::vk;

use std::sync::Arc;

use super::device::Device;
use super::{GpuContext, GpuError, Surface, VkContext};

pub struct Swapchain {
    loader: ash::khr::swapchain::Device,
    pub swapchain: vk::SwapchainKHR,
    _device: Arc<Device>,
    pub images: Vec<vk::Image>,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
}

impl Swapchain {
    /// A swapchain for `surface` of about `width` x `height` pixels (the surface may decide).
    pub fn new(
        ctx: &GpuContext,
        surface: &Surface,
        width: u32,
        height: u32,
        old: Option<&Swapchain>,
    ) -> Result<Swapchain, GpuError> {
        let surfaces = &surface.loader;
        let surface_handle = surface.raw;
        let pd = ctx.physical_device;
        // SAFETY: plain queries on a valid device and surface.
        let (caps, formats) = unsafe {
            (
                surfaces
                    .get_physical_device_surface_capabilities(pd, surface_handle)
                    .context("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?,
                surfaces
                    .get_physical_device_surface_formats(pd, surface_handle)
                    .context("vkGetPhysicalDeviceSurfaceFormatsKHR")?,
            )
        };
        // UNORM, like the PNG frames: the colours are written as they are.
        let format = formats
            .iter()
            .find(|f| {
                matches!(
                    f.format,
                    vk::Format::B8G8R8A8_UNORM | vk::Format::R8G8B8A8_UNORM
                )
            })
            .or(formats.first())
            .copied()
            .ok_or(GpuError::Vulkan {
                what: "vkGetPhysicalDeviceSurfaceFormatsKHR (no format)",
                result: vk::Result::ERROR_FORMAT_NOT_SUPPORTED,
            })?;
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: width.clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: height.clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        };
        let mut count = caps.min_image_count + 1;
        if caps.max_image_count > 0 {
            count = count.min(caps.max_image_count);
        }
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface_handle)
            .min_image_count(count)
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::COLOR_ATTACHMENT)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(vk::CompositeAlphaFlagsKHR::OPAQUE)
            .present_mode(vk::PresentModeKHR::FIFO)
            .clipped(true)
            .old_swapchain(old.map_or(vk::SwapchainKHR::null(), |o| o.swapchain));
        let loader = ash::khr::swapchain::Device::new(&ctx.device.instance.raw, &ctx.device);
        // SAFETY: valid create info; the old swapchain is retired by this call and destroyed by
        // its owner afterwards.
        let swapchain =
            unsafe { loader.create_swapchain(&info, None) }.context("vkCreateSwapchainKHR")?;
        ctx.label(swapchain, "window swapchain");
        // SAFETY: the swapchain was just created.
        let images =
            unsafe { loader.get_swapchain_images(swapchain) }.context("vkGetSwapchainImagesKHR")?;
        Ok(Swapchain {
            loader,
            swapchain,
            _device: Arc::clone(&ctx.device),
            images,
            format: format.format,
            extent,
        })
    }

    /// The next image to draw into, or `None` when the swapchain must be made again.
    pub fn acquire(&self, signal: vk::Semaphore) -> Result<Option<u32>, GpuError> {
        // SAFETY: the semaphore is unsignalled and belongs to this device.
        match unsafe {
            self.loader
                .acquire_next_image(self.swapchain, u64::MAX, signal, vk::Fence::null())
        } {
            Ok((index, false)) => Ok(Some(index)),
            Ok((_, true)) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(None),
            Err(result) => Err(GpuError::Vulkan {
                what: "vkAcquireNextImageKHR",
                result,
            }),
        }
    }

    /// Presents an image; `false` when the swapchain must be made again.
    pub fn present(
        &self,
        queue: vk::Queue,
        index: u32,
        wait: vk::Semaphore,
    ) -> Result<bool, GpuError> {
        let swapchains = [self.swapchain];
        let indices = [index];
        let waits = [wait];
        let info = vk::PresentInfoKHR::default()
            .wait_semaphores(&waits)
            .swapchains(&swapchains)
            .image_indices(&indices);
        // SAFETY: the image was acquired from this swapchain and rendered by a submission that
        // signals `wait`.
        match unsafe { self.loader.queue_present(queue, &info) } {
            Ok(false) => Ok(true),
            Ok(true) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(false),
            Err(result) => Err(GpuError::Vulkan {
                what: "vkQueuePresentKHR",
                result,
            }),
        }
    }
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        // SAFETY: the owner waited for the device to finish with the swapchain's images; a
        // swapchain made from this one as `old` has retired it already.
        unsafe { self.loader.destroy_swapchain(self.swapchain, None) };
    }
}
