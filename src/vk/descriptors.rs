//! A descriptor set of storage buffers at bindings 0, 1, 2, ... in order, with its layout and
//! pool, and the pipeline layout over it: what both passes bind.

use ash::vk;

use super::buffer::Buffer;
use super::{GpuContext, GpuError, Owned, VkContext};

pub struct StorageSet {
    pub set: vk::DescriptorSet,
    // The set goes back with its pool.
    _pool: Owned<vk::DescriptorPool>,
    pub layout: Owned<vk::DescriptorSetLayout>,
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
        let layout_info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: the create info lives until the call returns.
        let layout = Owned::new(
            device,
            unsafe { device.create_descriptor_set_layout(&layout_info, None) }
                .context("vkCreateDescriptorSetLayout")?,
        );
        ctx.label(*layout, &format!("{label} set layout"));
        let pool_info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(1)
            .pool_sizes(&pool_sizes);
        // SAFETY: as above.
        let pool = Owned::new(
            device,
            unsafe { device.create_descriptor_pool(&pool_info, None) }
                .context("vkCreateDescriptorPool")?,
        );
        ctx.label(*pool, &format!("{label} descriptor pool"));
        let layouts = [*layout];
        let alloc = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(*pool)
            .set_layouts(&layouts);
        // SAFETY: the pool has room for this one set.
        let set = unsafe { device.allocate_descriptor_sets(&alloc) }
            .context("vkAllocateDescriptorSets")?[0];
        ctx.label(set, &format!("{label} descriptor set"));
        let infos: Vec<[vk::DescriptorBufferInfo; 1]> = buffers
            .iter()
            .map(|b| {
                [vk::DescriptorBufferInfo::default()
                    .buffer(*b.buffer)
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
        // SAFETY: the set is new and unused; every buffer is alive.
        unsafe { device.update_descriptor_sets(&writes, &[]) };
        Ok(StorageSet {
            set,
            _pool: pool,
            layout,
        })
    }

    /// A pipeline layout of this set and `push_bytes` of push constants for `stages`.
    pub fn pipeline_layout(
        &self,
        ctx: &GpuContext,
        label: &str,
        stages: vk::ShaderStageFlags,
        push_bytes: usize,
    ) -> Result<Owned<vk::PipelineLayout>, GpuError> {
        let push = [vk::PushConstantRange::default()
            .stage_flags(stages)
            .size(push_bytes as u32)];
        let layouts = [*self.layout];
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&layouts)
            .push_constant_ranges(&push);
        // SAFETY: the create info lives until the call returns.
        let layout = unsafe { ctx.device.create_pipeline_layout(&info, None) }
            .context("vkCreatePipelineLayout")?;
        ctx.label(layout, &format!("{label} pipeline layout"));
        Ok(Owned::new(&ctx.device, layout))
    }
}
