// Steps every agent's motion at a fixed dt towards its desired velocity: speed within a
// bounded acceleration, heading within a bounded turn rate, then position and gait phase at
// the new speed's blended cycle. This mirrors MotionState::step (src/sim/motion.rs) and the
// cycle of Gait::blend_at (src/anim/gait.rs) step for step. Layouts are defined once in Rust
// (src/render/layout.rs); a test checks these against them.

struct StepParams {
    dt: f32,
    agent_count: u32,
    // Moving gait clips, slowest first, in `gait`.
    moving_count: u32,
    min_rate: f32,
    max_rate: f32,
    acceleration: f32,
    turn_rate: f32,
    max_speed: f32,
}

struct GpuMotionState {
    position: vec2<f32>,
    heading: f32,
    speed: f32,
    phase: f32,
    time: f32,
    pad0: f32,
    pad1: f32,
}

struct GpuGaitClip {
    speed: f32,
    duration: f32,
    pad0: f32,
    pad1: f32,
}

struct States { data: array<GpuMotionState> }
struct Desired { data: array<vec2<f32>> }
struct GaitClips { data: array<GpuGaitClip> }

var<immediate> params: StepParams;
@group(0) @binding(0) var<storage, read_write> states: States;
@group(0) @binding(1) var<storage, read> desired: Desired;
@group(0) @binding(2) var<storage, read> gait: GaitClips;

const PI: f32 = 3.14159265358979;
const TAU: f32 = 6.28318530717959;

// As f32::rem_euclid for a positive divisor.
fn rem_euclid(a: f32, b: f32) -> f32 {
    let r = a - b * trunc(a / b);
    if r < 0.0 {
        return r + b;
    }
    return r;
}

// `a` in (-pi, pi].
fn wrap_angle(a_in: f32) -> f32 {
    let a = rem_euclid(a_in, TAU);
    if a > PI {
        return a - TAU;
    }
    return a;
}

// The blended gait cycle at `speed` (Gait::blend_at's cycle), seconds.
fn blend_cycle(speed_in: f32) -> f32 {
    let speed = clamp(speed_in, 0.0, params.max_speed);
    let slow = gait.data[0];
    if speed < slow.speed * params.min_rate {
        return slow.duration / params.min_rate;
    }
    if speed <= slow.speed {
        return slow.duration / (speed / slow.speed);
    }
    let fast = gait.data[params.moving_count - 1u];
    if speed >= fast.speed {
        return fast.duration / (speed / fast.speed);
    }
    var i = 1u;
    loop {
        if speed <= gait.data[i].speed || i + 1u >= params.moving_count {
            break;
        }
        i = i + 1u;
    }
    let a = gait.data[i - 1u];
    let b = gait.data[i];
    let w = a.duration * (speed - a.speed)
        / (b.duration * (b.speed - speed) + a.duration * (speed - a.speed));
    return (1.0 - w) * a.duration + w * b.duration;
}

@compute @workgroup_size(64)
fn step(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.agent_count {
        return;
    }
    let s = states.data[i];
    let want_velocity = desired.data[i];
    let dt = params.dt;
    let wanted = min(length(want_velocity), params.max_speed);
    let dv = clamp(wanted - s.speed, -params.acceleration * dt, params.acceleration * dt);
    let speed = max(s.speed + dv, 0.0);
    var heading = s.heading;
    if length(want_velocity) > 1e-6 {
        let aim = atan2(want_velocity.x, want_velocity.y);
        let turn = wrap_angle(aim - heading);
        let max_turn = params.turn_rate * dt;
        heading = wrap_angle(heading + clamp(turn, -max_turn, max_turn));
    }
    let direction = vec2<f32>(sin(heading), cos(heading));
    let cycle = blend_cycle(speed);
    var phase = s.phase;
    if cycle > 0.0 {
        phase = rem_euclid(s.phase + dt / cycle, 1.0);
    }
    states.data[i] = GpuMotionState(
        s.position + direction * (speed * dt),
        heading,
        speed,
        phase,
        s.time + dt,
        0.0,
        0.0,
    );
}
