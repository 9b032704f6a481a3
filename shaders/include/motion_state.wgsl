// A walking member's motion state (sim::motion::MotionState): shared by the walking crowd's
// passes (motion.wgsl) and the simulation step that gives agents bodies (step.wgsl).

struct GpuMotionState {
    position: vec2<f32>,
    heading: f32,
    speed: f32,
    phase: f32,
    time: f32,
    pad0: f32,
    pad1: f32,
    // Where each foot is held (xyz), w 1 while held and 0 when free.
    left_lock: vec4<f32>,
    right_lock: vec4<f32>,
}
