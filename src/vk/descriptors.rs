//! A descriptor set of storage buffers at named bindings, with its layout and pool, and the
//! pipeline layout over it: what every pass binds.

use ash::vk;

use super::barrier::Scope;
use super::buffer::Buffer;
use super::recorder::Use;
use super::{GpuContext, GpuError, Owned, VkContext};

/// A storage-buffer binding as a shader declares it: `@binding(index) var<storage> name`.
/// Passes list theirs by name; a test checks them against the WGSL.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Binding {
    pub index: u32,
    pub name: &'static str,
}

impl Binding {
    pub const fn new(index: u32, name: &'static str) -> Binding {
        Binding { index, name }
    }
}

/// What one entry point reads and writes of its set's bindings (`writes` may also be read).
/// The layout declares one per entry point and a test checks it against naga's analysis of
/// the WGSL; [`StorageSet::uses`] hands them to the recorder, which places the barriers.
#[derive(Debug, Clone, Copy)]
pub struct EntryUses {
    pub entry: &'static std::ffi::CStr,
    pub reads: &'static [Binding],
    pub writes: &'static [Binding],
}

pub struct StorageSet {
    pub set: vk::DescriptorSet,
    /// The buffer at each binding, for the uses of an entry point.
    buffers: Vec<(Binding, vk::Buffer)>,
    // The set goes back with its pool.
    _pool: Owned<vk::DescriptorPool>,
    pub layout: Owned<vk::DescriptorSetLayout>,
}

impl StorageSet {
    pub fn new(
        ctx: &GpuContext,
        label: &str,
        stages: vk::ShaderStageFlags,
        buffers: &[(Binding, &Buffer)],
    ) -> Result<StorageSet, GpuError> {
        let device = &ctx.device;
        debug_assert!(
            (1..buffers.len()).all(|i| buffers[..i]
                .iter()
                .all(|(b, _)| b.index != buffers[i].0.index)),
            "{label}: two buffers at one binding"
        );
        let bindings: Vec<_> = buffers
            .iter()
            .map(|(b, _)| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b.index)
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
            .map(|(_, b)| {
                [vk::DescriptorBufferInfo::default()
                    .buffer(*b.buffer)
                    .range(vk::WHOLE_SIZE)]
            })
            .collect();
        let writes: Vec<_> = infos
            .iter()
            .zip(buffers)
            .map(|(info, (binding, _))| {
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(binding.index)
                    .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                    .buffer_info(info)
            })
            .collect();
        // SAFETY: the set is new and unused; every buffer is alive.
        unsafe { device.update_descriptor_sets(&writes, &[]) };
        Ok(StorageSet {
            set,
            buffers: buffers
                .iter()
                .map(|(b, buffer)| (*b, *buffer.buffer))
                .collect(),
            _pool: pool,
            layout,
        })
    }

    /// `entry`'s uses of this set's buffers by shaders at `stages`.
    pub fn uses(&self, entry: &EntryUses, stages: vk::PipelineStageFlags) -> Vec<Use> {
        let buffer = |b: &Binding| {
            self.buffers
                .iter()
                .find(|(bound, _)| bound == b)
                .map(|(_, buffer)| *buffer)
                .unwrap_or_else(|| panic!("{:?} uses {} outside its set", entry.entry, b.name))
        };
        let read = Scope::new(stages, vk::AccessFlags::SHADER_READ);
        let write = read.and(Scope::new(stages, vk::AccessFlags::SHADER_WRITE));
        let reads = entry.reads.iter().map(|b| Use::read(buffer(b), read));
        reads
            .chain(entry.writes.iter().map(|b| Use::write(buffer(b), write)))
            .collect()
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
