//! SPIR-V compiled from `shaders/*.wgsl` by build.rs, embedded in the binary.

use ash::vk;

use super::{GpuContext, GpuError, VkContext};

/// `shaders/animate.wgsl`, entry point `animate`.
pub const ANIMATE_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/animate.spv"));

/// `shaders/draw.wgsl`, entry points `bone_vertex`, `bone_fragment`, `ground_vertex`,
/// `ground_fragment`.
pub const DRAW_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/draw.spv"));

pub fn create_module(
    ctx: &GpuContext,
    label: &str,
    spv: &[u8],
) -> Result<vk::ShaderModule, GpuError> {
    let words: Vec<u32> = spv
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    let info = vk::ShaderModuleCreateInfo::default().code(&words);
    // SAFETY: the code is SPIR-V that naga validated and wrote at build time.
    let module =
        unsafe { ctx.device.create_shader_module(&info, None) }.context("vkCreateShaderModule")?;
    ctx.label(module, label);
    Ok(module)
}
