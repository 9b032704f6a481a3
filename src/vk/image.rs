//! Images with their own device memory and a view: the offscreen colour and depth targets.

use ash::vk;

use super::{GpuContext, GpuError, Owned, VkContext};

pub struct Image {
    // Declared in the order they go: view, image, memory.
    pub view: Owned<vk::ImageView>,
    pub image: Owned<vk::Image>,
    _memory: Owned<vk::DeviceMemory>,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
}

impl Image {
    pub fn new(
        ctx: &GpuContext,
        label: &str,
        extent: vk::Extent2D,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
    ) -> Result<Image, GpuError> {
        let device = &ctx.device;
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid device and create info.
        let image = Owned::new(
            device,
            unsafe { device.create_image(&info, None) }.context("vkCreateImage")?,
        );
        ctx.label(*image, label);
        // SAFETY: the image was just created on this device.
        let req = unsafe { device.get_image_memory_requirements(*image) };
        let memory = super::buffer::allocate(
            ctx,
            label,
            &req,
            vk::MemoryPropertyFlags::DEVICE_LOCAL,
            None,
        )?;
        // SAFETY: the memory is unbound and large enough for the image.
        unsafe { device.bind_image_memory(*image, *memory, 0) }.context("vkBindImageMemory")?;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(*image)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format)
            .subresource_range(subresource_range(aspect));
        // SAFETY: the image has memory bound; the view's format and range match it.
        let view = Owned::new(
            device,
            unsafe { device.create_image_view(&view_info, None) }.context("vkCreateImageView")?,
        );
        ctx.label(*view, label);
        Ok(Image {
            view,
            image,
            _memory: memory,
            format,
            extent,
        })
    }
}

/// A copy between a whole `width` x `height` colour image and a buffer of its texels.
pub fn whole_color_copy(width: u32, height: u32) -> vk::BufferImageCopy {
    vk::BufferImageCopy::default()
        .image_subresource(
            vk::ImageSubresourceLayers::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .layer_count(1),
        )
        .image_extent(vk::Extent3D {
            width,
            height,
            depth: 1,
        })
}

pub fn subresource_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default()
        .aspect_mask(aspect)
        .level_count(1)
        .layer_count(1)
}
