//! Images with their own device memory and a view: the offscreen colour and depth targets.

use ash::vk;

use super::{GpuContext, GpuError, VkContext};

pub struct Image {
    pub image: vk::Image,
    pub view: vk::ImageView,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    memory: vk::DeviceMemory,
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
        // SAFETY: valid create infos; everything is destroyed in `destroy`.
        unsafe {
            let image = device.create_image(&info, None).context("vkCreateImage")?;
            ctx.label(image, label);
            let req = device.get_image_memory_requirements(image);
            let type_index = (0..ctx.memory.memory_type_count)
                .find(|&i| {
                    req.memory_type_bits & (1 << i) != 0
                        && ctx.memory.memory_types[i as usize]
                            .property_flags
                            .contains(vk::MemoryPropertyFlags::DEVICE_LOCAL)
                })
                .ok_or(GpuError::NoMemoryType(
                    vk::MemoryPropertyFlags::DEVICE_LOCAL,
                ))?;
            let memory = device
                .allocate_memory(
                    &vk::MemoryAllocateInfo::default()
                        .allocation_size(req.size)
                        .memory_type_index(type_index),
                    None,
                )
                .context("vkAllocateMemory")?;
            ctx.label(memory, label);
            device
                .bind_image_memory(image, memory, 0)
                .context("vkBindImageMemory")?;
            let view = device
                .create_image_view(
                    &vk::ImageViewCreateInfo::default()
                        .image(image)
                        .view_type(vk::ImageViewType::TYPE_2D)
                        .format(format)
                        .subresource_range(subresource_range(aspect)),
                    None,
                )
                .context("vkCreateImageView")?;
            ctx.label(view, label);
            Ok(Image {
                image,
                view,
                format,
                extent,
                memory,
            })
        }
    }

    pub fn destroy(&mut self, ctx: &GpuContext) {
        // SAFETY: the caller waited for the GPU to finish with the image.
        unsafe {
            ctx.device.destroy_image_view(self.view, None);
            ctx.device.destroy_image(self.image, None);
            ctx.device.free_memory(self.memory, None);
        }
    }
}

pub fn subresource_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default()
        .aspect_mask(aspect)
        .level_count(1)
        .layer_count(1)
}
