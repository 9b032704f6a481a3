//! Shader modules from SPIR-V words, and the compute and graphics pipelines made of them.

use ash::vk;

use super::descriptors::{EntryUses, StorageSet};
use super::recorder::Use;
use super::{GpuContext, GpuError, Owned, VkContext};

pub fn create_module(
    ctx: &GpuContext,
    label: &str,
    spv: &[u8],
) -> Result<Owned<vk::ShaderModule>, GpuError> {
    let words: Vec<u32> = spv
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    let info = vk::ShaderModuleCreateInfo::default().code(&words);
    // SAFETY: the code is SPIR-V that naga validated and wrote at build time.
    let module =
        unsafe { ctx.device.create_shader_module(&info, None) }.context("vkCreateShaderModule")?;
    ctx.label(module, label);
    Ok(Owned::new(&ctx.device, module))
}

/// A compute pipeline of `entry` in `module`, labelled.
pub fn compute_pipeline(
    ctx: &GpuContext,
    module: vk::ShaderModule,
    layout: vk::PipelineLayout,
    entry: &std::ffi::CStr,
    label: &str,
) -> Result<Owned<vk::Pipeline>, GpuError> {
    let stage = vk::PipelineShaderStageCreateInfo::default()
        .stage(vk::ShaderStageFlags::COMPUTE)
        .module(module)
        .name(entry);
    let info = [vk::ComputePipelineCreateInfo::default()
        .stage(stage)
        .layout(layout)];
    // SAFETY: the create info and what it points to live until the call returns.
    let pipeline = unsafe {
        ctx.device
            .create_compute_pipelines(ctx.pipeline_cache.raw(), &info, None)
    }
    .map_err(|(_, result)| GpuError::Vulkan {
        what: "vkCreateComputePipelines",
        result,
    })?[0];
    let pipeline = Owned::new(&ctx.device, pipeline);
    ctx.label(*pipeline, label);
    Ok(pipeline)
}

/// A graphics pipeline of `vertex` and `fragment` in `module`, labelled: triangle lists,
/// counter-clockwise front faces, `cull`ed, depth-tested (less) and written, drawn with dynamic
/// rendering into one `color` target and a `depth` target, with a dynamic viewport and scissor
/// so that a new target size needs no new pipeline.
#[allow(clippy::too_many_arguments)]
pub fn graphics_pipeline(
    ctx: &GpuContext,
    module: vk::ShaderModule,
    layout: vk::PipelineLayout,
    vertex: &std::ffi::CStr,
    fragment: &std::ffi::CStr,
    cull: vk::CullModeFlags,
    (color_format, depth_format): (vk::Format, vk::Format),
    label: &str,
) -> Result<Owned<vk::Pipeline>, GpuError> {
    let stages = [
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(module)
            .name(vertex),
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::FRAGMENT)
            .module(module)
            .name(fragment),
    ];
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default();
    let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
        .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default()
        .viewport_count(1)
        .scissor_count(1);
    // Box faces are counter-clockwise seen from outside. Vulkan's framebuffer y points down and
    // the projection flips y to match, which leaves that winding counter-clockwise on screen.
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(cull)
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0);
    let multisample = vk::PipelineMultisampleStateCreateInfo::default()
        .rasterization_samples(vk::SampleCountFlags::TYPE_1);
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(true)
        .depth_write_enable(true)
        .depth_compare_op(vk::CompareOp::LESS);
    let blend_attachment = [vk::PipelineColorBlendAttachmentState::default()
        .color_write_mask(vk::ColorComponentFlags::RGBA)];
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachment);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let color_formats = [color_format];
    let mut rendering = vk::PipelineRenderingCreateInfo::default()
        .color_attachment_formats(&color_formats)
        .depth_attachment_format(depth_format);
    let info = [vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&input_assembly)
        .viewport_state(&viewport)
        .rasterization_state(&raster)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(layout)
        .push_next(&mut rendering)];
    // SAFETY: the create info and everything it points to live until the call returns.
    let pipeline = unsafe {
        ctx.device
            .create_graphics_pipelines(ctx.pipeline_cache.raw(), &info, None)
    }
    .map_err(|(_, result)| GpuError::Vulkan {
        what: "vkCreateGraphicsPipelines",
        result,
    })?[0];
    let pipeline = Owned::new(&ctx.device, pipeline);
    ctx.label(*pipeline, label);
    Ok(pipeline)
}

/// A compute pipeline of one entry point over a set, with what the entry point reads and
/// writes of it (for the recorder's barriers).
pub struct ComputeEntry {
    pub pipeline: Owned<vk::Pipeline>,
    pub uses: Vec<Use>,
}

impl ComputeEntry {
    /// The pipeline of `uses.entry` in `module` on `layout` (a layout of `set`).
    pub fn new(
        ctx: &GpuContext,
        module: vk::ShaderModule,
        layout: vk::PipelineLayout,
        set: &StorageSet,
        uses: &EntryUses,
        label: &str,
    ) -> Result<ComputeEntry, GpuError> {
        Ok(ComputeEntry {
            pipeline: compute_pipeline(ctx, module, layout, uses.entry, label)?,
            uses: set.uses(uses, vk::PipelineStageFlags::COMPUTE_SHADER),
        })
    }
}

/// What one compute dispatch binds: the pipeline, its layout, the descriptor set and the push
/// constants.
pub struct Dispatch<'a> {
    pub pipeline: vk::Pipeline,
    pub layout: vk::PipelineLayout,
    pub set: vk::DescriptorSet,
    pub push: &'a [u8],
}

impl Dispatch<'_> {
    /// Records the dispatch of `groups` workgroups into `cmd`, which is recording; what it
    /// binds must outlive the submission.
    pub fn record(&self, ctx: &GpuContext, cmd: vk::CommandBuffer, groups: u32) {
        self.bind(ctx, cmd);
        // SAFETY: `cmd` is recording, with the pipeline and its bindings bound.
        unsafe { ctx.device.cmd_dispatch(cmd, groups, 1, 1) };
    }

    /// Records the dispatch of as many workgroups as the `VkDispatchIndirectCommand` at
    /// `offset` in `args` says when it runs (written by an earlier pass, or zero to skip).
    pub fn record_indirect(
        &self,
        ctx: &GpuContext,
        cmd: vk::CommandBuffer,
        args: vk::Buffer,
        offset: u64,
    ) {
        self.bind(ctx, cmd);
        // SAFETY: `cmd` is recording, with the pipeline and its bindings bound; the caller
        // keeps `args` alive and made with INDIRECT_BUFFER usage.
        unsafe { ctx.device.cmd_dispatch_indirect(cmd, args, offset) };
    }

    fn bind(&self, ctx: &GpuContext, cmd: vk::CommandBuffer) {
        // SAFETY: `cmd` is recording; the caller keeps every bound object alive until the
        // submission has finished.
        unsafe {
            let d = &ctx.device;
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline);
            d.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::COMPUTE,
                self.layout,
                0,
                &[self.set],
                &[],
            );
            d.cmd_push_constants(
                cmd,
                self.layout,
                vk::ShaderStageFlags::COMPUTE,
                0,
                self.push,
            );
        }
    }
}
