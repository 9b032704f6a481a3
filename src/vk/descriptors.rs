//! A descriptor set of storage buffers at bindings 0, 1, 2, ... in order, with its layout and
//! pool, and the pipeline layout over it: what both passes bind.

use ash::vk;

use super::buffer::Buffer;
use super::{GpuContext, GpuError, VkContext};

pub struct StorageSet {
    pub layout: vk::DescriptorSetLayout,
    pub set: vk::DescriptorSet,
    pool: vk::DescriptorPool,
}

impl StorageSet {
    pub fn new(
        ctx: &GpuContext,
        label: &str,
        stages: vk::ShaderStageFlags,
        buffers: &[&Buffer],
    ) -> Result<StorageSet, GpuError> {
        let device = &ctx.device;
        let bindings: Vec<_> = (0..buffers.len() as u32)
            .map(|b| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b)
                    .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                    .descriptor_count(1)
                    .stage_flags(stages)
            })
            .collect();
        let pool_sizes = [vk::DescriptorPoolSize::default()
            .ty(vk::DescriptorType::STORAGE_BUFFER)
            .descriptor_count(buffers.len() as u32)];
        // SAFETY: create infos live until their calls return; everything is destroyed in
        // `destroy`, after the GPU is done with it.
        unsafe {
            let layout = device
                .create_descriptor_set_layout(
                    &vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings),
                    None,
                )
                .context("vkCreateDescriptorSetLayout")?;
            ctx.label(layout, &format!("{label} set layout"));
            let pool = device
                .create_descriptor_pool(
                    &vk::DescriptorPoolCreateInfo::default()
                        .max_sets(1)
                        .pool_sizes(&pool_sizes),
                    None,
                )
                .context("vkCreateDescriptorPool")?;
            ctx.label(pool, &format!("{label} descriptor pool"));
            let layouts = [layout];
            let set = device
                .allocate_descriptor_sets(
                    &vk::DescriptorSetAllocateInfo::default()
                        .descriptor_pool(pool)
                        .set_layouts(&layouts),
                )
                .context("vkAllocateDescriptorSets")?[0];
            ctx.label(set, &format!("{label} descriptor set"));
            let infos: Vec<[vk::DescriptorBufferInfo; 1]> = buffers
                .iter()
                .map(|b| {
                    [vk::DescriptorBufferInfo::default()
                        .buffer(b.buffer)
                        .range(vk::WHOLE_SIZE)]
                })
                .collect();
            let writes: Vec<_> = infos
                .iter()
                .enumerate()
                .map(|(i, info)| {
                    vk::WriteDescriptorSet::default()
                        .dst_set(set)
                        .dst_binding(i as u32)
                        .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                        .buffer_info(info)
                })
                .collect();
            device.update_descriptor_sets(&writes, &[]);
            Ok(StorageSet { layout, set, pool })
        }
    }

    /// A pipeline layout of this set and `push_bytes` of push constants for `stages`.
    pub fn pipeline_layout(
        &self,
        ctx: &GpuContext,
        label: &str,
        stages: vk::ShaderStageFlags,
        push_bytes: usize,
    ) -> Result<vk::PipelineLayout, GpuError> {
        let push = [vk::PushConstantRange::default()
            .stage_flags(stages)
            .size(push_bytes as u32)];
        let layouts = [self.layout];
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&layouts)
            .push_constant_ranges(&push);
        // SAFETY: the create info lives until the call returns; the caller destroys the layout.
        let layout = unsafe { ctx.device.create_pipeline_layout(&info, None) }
            .context("vkCreatePipelineLayout")?;
        ctx.label(layout, &format!("{label} pipeline layout"));
        Ok(layout)
    }

    pub fn destroy(&mut self, ctx: &GpuContext) {
        // SAFETY: the caller waited for every submission that used the set.
        unsafe {
            ctx.device.destroy_descriptor_pool(self.pool, None);
            ctx.device.destroy_descriptor_set_layout(self.layout, None);
        }
    }
}
