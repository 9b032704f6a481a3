// A walking member's motion state (sim::motion::MotionState): shared by the walking crowd's
// passes (motion.wgsl) and the simulation step that gives agents bodies (step.wgsl).

struct GpuMotionState {
    position: vec2<f32>,
    heading: f32,
    speed: f32,
    phase: f32,
    time: f32,
    // How far each foot is through a standing body's step, 0 when not stepping.
    left_step: f32,
    right_step: f32,
    // Where each foot is held (xyz), w 1 while held and 0 when free.
    left_lock: vec4<f32>,
    right_lock: vec4<f32>,
}
