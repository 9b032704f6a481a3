//! A sampled RGBA8 texture: the image uploaded once through a host buffer, its sampler, and
//! a descriptor set of the two for a fragment shader (`@binding(0)` texture, `@binding(1)`
//! sampler).

use ash::vk;

use super::barrier::Scope;
use super::buffer::{Buffer, Location};
use super::image::{whole_color_copy, Image};
use super::recorder::{Access, Recorder, Use};
use super::{GpuContext, GpuError, Owned, VkContext};

pub struct Texture {
    pub image: Image,
    pub sampler: Owned<vk::Sampler>,
    pub set: vk::DescriptorSet,
    _pool: Owned<vk::DescriptorPool>,
    pub layout: Owned<vk::DescriptorSetLayout>,
}

impl Texture {
    /// Uploads `rgba` (rows top to bottom) as a `width` x `height` texture, sampled linearly
    /// and repeating, and waits for the upload.
    pub fn upload(
        ctx: &GpuContext,
        label: &str,
        width: u32,
        height: u32,
        rgba: &[u8],
    ) -> Result<Texture, GpuError> {
        let extent = vk::Extent2D { width, height };
        let image = Image::new(
            ctx,
            label,
            extent,
            vk::Format::R8G8B8A8_UNORM,
            vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::SAMPLED,
            vk::ImageAspectFlags::COLOR,
        )?;
        let staging = Buffer::new(
            ctx,
            &format!("{label} upload"),
            rgba.len() as u64,
            vk::BufferUsageFlags::TRANSFER_SRC,
            Location::Host,
        )?;
        staging.write(0, rgba);
        ctx.submit_and_wait(|cmd| {
            let mut rec = Recorder::new(ctx, cmd);
            let texture = |layout, access, scope, discard| Use::Image {
                image: *image.image,
                aspect: vk::ImageAspectFlags::COLOR,
                layout,
                access,
                scope,
                discard,
            };
            let to_copy = texture(
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                Access::Write,
                Scope::TRANSFER_WRITE,
                true,
            );
            rec.pass(&[to_copy], |cmd| {
                // SAFETY: `cmd` is recording; the image is in TRANSFER_DST_OPTIMAL and the
                // buffer holds the whole image.
                unsafe {
                    ctx.device.cmd_copy_buffer_to_image(
                        cmd,
                        *staging.buffer,
                        *image.image,
                        vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                        &[whole_color_copy(width, height)],
                    )
                };
            });
            rec.wait_for(&[texture(
                vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                Access::Read,
                Scope::new(
                    vk::PipelineStageFlags::FRAGMENT_SHADER,
                    vk::AccessFlags::SHADER_READ,
                ),
                false,
            )]);
        })?;
        let device = &ctx.device;
        let sampler_info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::REPEAT)
            .address_mode_v(vk::SamplerAddressMode::REPEAT)
            .address_mode_w(vk::SamplerAddressMode::REPEAT)
            .max_lod(0.0);
        // SAFETY: valid device and create info.
        let sampler = Owned::new(
            device,
            unsafe { device.create_sampler(&sampler_info, None) }.context("vkCreateSampler")?,
        );
        ctx.label(*sampler, &format!("{label} sampler"));
        let bindings = [
            vk::DescriptorSetLayoutBinding::default()
                .binding(0)
                .descriptor_type(vk::DescriptorType::SAMPLED_IMAGE)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::FRAGMENT),
            vk::DescriptorSetLayoutBinding::default()
                .binding(1)
                .descriptor_type(vk::DescriptorType::SAMPLER)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::FRAGMENT),
        ];
        let layout_info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: the create info lives until the call returns.
        let layout = Owned::new(
            device,
            unsafe { device.create_descriptor_set_layout(&layout_info, None) }
                .context("vkCreateDescriptorSetLayout")?,
        );
        ctx.label(*layout, &format!("{label} set layout"));
        let sizes = [
            vk::DescriptorPoolSize::default()
                .ty(vk::DescriptorType::SAMPLED_IMAGE)
                .descriptor_count(1),
            vk::DescriptorPoolSize::default()
                .ty(vk::DescriptorType::SAMPLER)
                .descriptor_count(1),
        ];
        let pool_info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(1)
            .pool_sizes(&sizes);
        // SAFETY: as above.
        let pool = Owned::new(
            device,
            unsafe { device.create_descriptor_pool(&pool_info, None) }
                .context("vkCreateDescriptorPool")?,
        );
        let layouts = [*layout];
        let alloc = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(*pool)
            .set_layouts(&layouts);
        // SAFETY: the pool has room for this one set.
        let set = unsafe { device.allocate_descriptor_sets(&alloc) }
            .context("vkAllocateDescriptorSets")?[0];
        ctx.label(set, &format!("{label} descriptor set"));
        let image_info = [vk::DescriptorImageInfo::default()
            .image_view(*image.view)
            .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)];
        let sampler_info = [vk::DescriptorImageInfo::default().sampler(*sampler)];
        let writes = [
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(0)
                .descriptor_type(vk::DescriptorType::SAMPLED_IMAGE)
                .image_info(&image_info),
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(1)
                .descriptor_type(vk::DescriptorType::SAMPLER)
                .image_info(&sampler_info),
        ];
        // SAFETY: the set is new and unused; the view and sampler are alive.
        unsafe { device.update_descriptor_sets(&writes, &[]) };
        Ok(Texture {
            image,
            sampler,
            set,
            _pool: pool,
            layout,
        })
    }
}
