//! Shader modules from SPIR-V words.

use ash::vk;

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
