//! SPIR-V compiled from `shaders/*.wgsl` by build.rs, embedded in the binary, and the one
//! shader finished at run time.

use super::RenderError;

/// `shaders/animate.wgsl`, entry point `animate_joints`.
pub const ANIMATE_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/animate.spv"));

/// `shaders/animate.wgsl` as build.rs composes it, for the entry point made for a skeleton.
pub const ANIMATE_WGSL: &str = include_str!(concat!(env!("OUT_DIR"), "/animate.composed.wgsl"));

/// SPIR-V of WGSL made at run time, compiled as build.rs compiles the shipped shaders.
pub fn compile(label: &str, source: &str) -> Result<Vec<u8>, RenderError> {
    let fail = |message: String| RenderError::ShaderCompile {
        label: label.to_string(),
        message,
    };
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| fail(e.emit_to_string_with_path(source, label)))?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::IMMEDIATES,
    )
    .validate(&module)
    .map_err(|e| fail(e.emit_to_string_with_path(source, label)))?;
    let options = naga::back::spv::Options {
        lang_version: (1, 3),
        flags: naga::back::spv::WriterFlags::empty(),
        ..Default::default()
    };
    let words = naga::back::spv::write_vec(&module, &info, &options, None)
        .map_err(|e| fail(format!("SPIR-V output failed: {e}")))?;
    Ok(words.iter().flat_map(|w| w.to_le_bytes()).collect())
}

/// `shaders/cull.wgsl`, entry point `cull`.
pub const CULL_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/cull.spv"));

/// `shaders/draw.wgsl`, entry points `bone_vertex`, `bone_fragment`, `ground_vertex`,
/// `ground_fragment`.
pub const DRAW_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/draw.spv"));

/// `shaders/motion.wgsl`, entry points `steer`, `step`, `pose`.
pub const MOTION_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/motion.spv"));

/// `shaders/orca.wgsl`, entry points `clear`, `count`, `scan`, `scatter`, `velocities`.
pub const ORCA_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/orca.spv"));

/// `shaders/skin.wgsl`, entry point `skin`.
pub const SKIN_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/skin.spv"));

/// `shaders/step.wgsl`, entry points `prefer`, `advance`, `contacts`, `apply`, `goals`.
pub const STEP_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/step.spv"));
