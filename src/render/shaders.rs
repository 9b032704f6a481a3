//! SPIR-V compiled from `shaders/*.wgsl` by build.rs, embedded in the binary, and the one
//! shader finished at run time.

use super::RenderError;

/// `shaders/animate.wgsl`, entry point `animate_joints`.
pub const ANIMATE_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/animate.spv"));

/// `shaders/animate.wgsl` as build.rs composes it, for the entry point made for a skeleton.
pub const ANIMATE_WGSL: &str = include_str!(concat!(env!("OUT_DIR"), "/animate.composed.wgsl"));

mod spirv {
    include!(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders/spirv.rs"));
}

/// SPIR-V of WGSL made at run time, compiled as build.rs compiles the shipped shaders.
pub fn compile(label: &str, source: &str) -> Result<Vec<u8>, RenderError> {
    let words =
        spirv::wgsl_to_spirv(source, label).map_err(|message| RenderError::ShaderCompile {
            label: label.to_string(),
            message,
        })?;
    Ok(words.iter().flat_map(|w| w.to_le_bytes()).collect())
}

/// `shaders/cull.wgsl`, entry points `cull`, `compact`, `scatter`.
pub const CULL_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/cull.spv"));

/// `shaders/draw.wgsl`, entry points `bone_vertex`, `impostor_vertex`, `wall_vertex`,
/// `bone_fragment`, `mesh_vertex`, `mesh_fragment`, `character_vertex`, `character_fragment`,
/// `ground_vertex`, `ground_fragment`, and the compute `skin_vertices`.
pub const DRAW_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/draw.spv"));

/// `shaders/motion.wgsl`, entry points `steer`, `step`, `pose`, `pose_root`.
pub const MOTION_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/motion.spv"));

/// `shaders/orca.wgsl`, entry points `clear`, `count`, `scan`, `scatter`, `velocities`.
pub const ORCA_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/orca.spv"));

/// `shaders/skin.wgsl`, entry point `skin`.
pub const SKIN_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/skin.spv"));

/// `shaders/step.wgsl`, entry points `prefer`, `advance`, `lead_bodies`, `follow_bodies`,
/// `place_bodies`, `contacts`, `gate`, `apply`, `goals`.
pub const STEP_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/step.spv"));
