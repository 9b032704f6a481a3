//! SPIR-V compiled from `shaders/*.wgsl` by build.rs, embedded in the binary.

/// `shaders/animate.wgsl`, entry point `animate`.
pub const ANIMATE_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/animate.spv"));

/// `shaders/cull.wgsl`, entry point `cull`.
pub const CULL_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/cull.spv"));

/// `shaders/draw.wgsl`, entry points `bone_vertex`, `bone_fragment`, `ground_vertex`,
/// `ground_fragment`.
pub const DRAW_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/draw.spv"));

/// `shaders/motion.wgsl`, entry points `steer`, `step`, `pose`.
pub const MOTION_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/motion.spv"));

/// `shaders/orca.wgsl`, entry points `clear`, `count`, `scan`, `scatter`, `velocities`.
pub const ORCA_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/orca.spv"));

/// `shaders/step.wgsl`, entry points `prefer`, `advance`, `contacts`, `apply`, `goals`.
pub const STEP_SPV: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/step.spv"));
