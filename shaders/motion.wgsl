// A walking crowd on the GPU (src/sim/walkers.rs): per step, each member's desired velocity
// from its steering (`steer`), then its motion state stepped towards it and its feet locked
// (`step`); per frame, its pose from its state (`pose`): the gait's blend at its speed sampled
// at its phase, forward kinematics, and two-bone IK on each held foot's leg. The states stay
// on the GPU between frames.
//
// This mirrors the CPU reference step for step: MotionState::step, lock_feet and pose
// (src/sim/motion.rs), Gait::blend_at, contact and clip_time (src/anim/gait.rs), TwoBoneIkJob
// (src/anim/ik.rs) and Wave::velocity. Layouts are defined once in Rust (src/render/layout);
// a test checks these against them.

// include: clip_data.wgsl
// include: joint_output.wgsl
// include: motion_state.wgsl

struct MotionParams {
    dt: f32,
    agent_count: u32,
    joint_count: u32,
    // Clips of the gait, slowest first, in `gait`; the first stands when `standing` is 1.
    gait_count: u32,
    standing: u32,
    min_rate: f32,
    max_rate: f32,
    max_speed: f32,
    acceleration: f32,
    turn_rate: f32,
    release: f32,
    wave_period: f32,
    // Ankle joints; joint_count when the skeleton has no feet to lock.
    left_ankle: u32,
    right_ankle: u32,
    // Steps recorded before this one: which workgroups look for a foot to step.
    step_index: u32,
    pad0: u32,
}

struct GpuGaitClip {
    clip: u32,
    speed: f32,
    duration: f32,
    stance: f32,
    left_down: f32,
    right_down: f32,
    // 1 for a cycle with sync points, 0 for a clip in place.
    synced: u32,
    pad: u32,
}

struct GpuWave {
    peak: f32,
    phase: f32,
    radius: f32,
    // +1 or -1 around the ring; 0 holds the velocity the host set.
    sense: f32,
}

struct States { data: array<GpuMotionState> }
struct Desired { data: array<vec2<f32>> }
struct GaitClips { data: array<GpuGaitClip> }
struct Waves { data: array<GpuWave> }

var<immediate> params: MotionParams;
@group(0) @binding(5) var<storage, read_write> states: States;
@group(0) @binding(7) var<storage, read_write> desired: Desired;
@group(0) @binding(8) var<storage, read> gait: GaitClips;
@group(0) @binding(9) var<storage, read> waves: Waves;

const PI: f32 = 3.14159265358979;
const TAU: f32 = 6.28318530717959;
// How far short of a straight leg IK stops (REACH_MARGIN in src/anim/ik.rs).
const REACH_MARGIN: f32 = 1e-2;
// The farthest a held foot stays from the clips' foot (MAX_HOLD in src/sim/motion.rs).
const MAX_HOLD: f32 = 0.2;
const TURN_FULL_SPEED: f32 = 0.05;
// A standing body's steps (STEP_AFTER, HOLD_FADE, STEP_TIME, STEP_LIFT, STEP_MOVES).
const STEP_AFTER: f32 = 0.12;
const HOLD_FADE: f32 = 0.15;
const STEP_TIME: f32 = 0.3;
const STEP_LIFT: f32 = 0.05;
const STEP_MOVES: vec2<f32> = vec2<f32>(0.2, 0.75);
// Standing bodies look for a foot to step one step in STEP_LOOK_EVERY, a workgroup at a time
// (looks_for_steps, with STEP_LOOK_GROUP the workgroup size).
const STEP_LOOK_EVERY: u32 = 4u;
const STEP_LOOK_GROUP: u32 = 64u;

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

// Up to two gait clips and their weights (Gait::blend_at).
struct Blend {
    first: u32,
    second: u32,
    first_weight: f32,
    // 0 when the blend has one layer.
    second_weight: f32,
    layers: u32,
    cycle: f32,
}

fn alone(i: u32, rate: f32) -> Blend {
    return Blend(i, i, 1.0, 0.0, 1u, gait.data[i].duration / rate);
}

fn gait_blend(speed_in: f32) -> Blend {
    let speed = clamp(speed_in, 0.0, params.max_speed);
    let slowest = params.standing;
    let fastest = params.gait_count - 1u;
    let slow = gait.data[slowest];
    if speed < slow.speed * params.min_rate {
        let weight = speed / (slow.speed * params.min_rate);
        if params.standing == 1u {
            return Blend(0u, slowest, 1.0 - weight, weight, 2u, slow.duration / params.min_rate);
        }
        return alone(slowest, params.min_rate);
    }
    if speed <= slow.speed {
        return alone(slowest, speed / slow.speed);
    }
    let fast = gait.data[fastest];
    if speed >= fast.speed {
        return alone(fastest, speed / fast.speed);
    }
    var upper = slowest + 1u;
    loop {
        if speed <= gait.data[upper].speed || upper >= fastest {
            break;
        }
        upper = upper + 1u;
    }
    let a = gait.data[upper - 1u];
    let b = gait.data[upper];
    let w = a.duration * (speed - a.speed)
        / (b.duration * (b.speed - speed) + a.duration * (speed - a.speed));
    let cycle = (1.0 - w) * a.duration + w * b.duration;
    return Blend(upper - 1u, upper, 1.0 - w, w, 2u, cycle);
}

// Whether `blend` stands: a clip in place has weight in it, or no moving clip has
// (Gait::stands).
fn stands(blend: Blend) -> bool {
    var standing = false;
    var moving = false;
    for (var k = 0u; k < blend.layers; k++) {
        var i = blend.first;
        var w = blend.first_weight;
        if k == 1u {
            i = blend.second;
            w = blend.second_weight;
        }
        if w > 0.0 {
            standing = standing || gait.data[i].synced == 0u;
            moving = moving || gait.data[i].synced == 1u;
        }
    }
    return standing || !moving;
}

// The hold of each foot (left, right) at `phase` in `blend`, -1 in the air (Gait::contact).
fn contact(blend: Blend, phase: f32) -> vec2<f32> {
    if stands(blend) {
        return vec2<f32>(1.0, 1.0);
    }
    var weight = 0.0;
    var stance_sum = 0.0;
    var heaviest = 0u;
    var heaviest_weight = -1.0;
    for (var k = 0u; k < blend.layers; k++) {
        var i = blend.first;
        var w = blend.first_weight;
        if k == 1u {
            i = blend.second;
            w = blend.second_weight;
        }
        let c = gait.data[i];
        if c.synced == 1u && w > 0.0 {
            weight += w;
            stance_sum += w * c.stance;
            // The last of equal weights, as Iterator::max_by picks.
            if w >= heaviest_weight {
                heaviest = i;
                heaviest_weight = w;
            }
        }
    }
    let stance = stance_sum / weight;
    let c = gait.data[heaviest];
    let right_offset = rem_euclid(c.right_down - c.left_down, c.duration) / c.duration;
    return vec2<f32>(foot_hold(phase, stance), foot_hold(phase - right_offset, stance));
}

fn foot_hold(foot_phase: f32, stance: f32) -> f32 {
    let p = rem_euclid(foot_phase, 1.0);
    if p < stance {
        return min((stance - p) / params.release, 1.0);
    }
    return -1.0;
}

// Clip-local time of a layer: a cycle at the gait phase (Gait::clip_time), a clip in place at
// the state's own time.
fn layer_time(i: u32, s: GpuMotionState) -> f32 {
    let c = gait.data[i];
    if c.synced == 0u {
        return clip_local_time(c.clip, s.time);
    }
    let t = c.left_down + rem_euclid(s.phase, 1.0) * c.duration;
    return t - floor(t / c.duration) * c.duration;
}

// The blend's key intervals, sampled per joint by blended_local.
struct Sampling {
    blend: Blend,
    first: Interval,
    second: Interval,
}

fn sampling_of(s: GpuMotionState) -> Sampling {
    return sampling_in(gait_blend(s.speed), s);
}

// The key intervals of `blend` (the blend at the state's speed).
fn sampling_in(blend: Blend, s: GpuMotionState) -> Sampling {
    let first = key_interval(gait.data[blend.first].clip, layer_time(blend.first, s));
    var second = first;
    if blend.layers == 2u {
        second = key_interval(gait.data[blend.second].clip, layer_time(blend.second, s));
    }
    return Sampling(blend, first, second);
}

// Joint j's local matrix in the blend (BlendingJob over the layers).
fn blended_local(sampling: Sampling, j: u32) -> mat4x4<f32> {
    let b = sampling.blend;
    var sum = blend_start();
    sum = blend_add(sum, sample_joint(gait.data[b.first].clip, sampling.first, j, params.joint_count), b.first_weight);
    if b.layers == 2u {
        sum = blend_add(sum, sample_joint(gait.data[b.second].clip, sampling.second, j, params.joint_count), b.second_weight);
    }
    return blend_matrix(sum);
}

// On the ground at the position, turned to the heading (MotionState::placement).
fn placement(s: GpuMotionState) -> mat4x4<f32> {
    let half = 0.5 * s.heading;
    return trs_matrix(
        vec3<f32>(s.position.x, 0.0, s.position.y),
        vec4<f32>(0.0, sin(half), 0.0, cos(half)),
        vec3<f32>(1.0),
    );
}

// Joint j's ancestor `up` joints above it (j itself at 0).
fn ancestor(j: u32, up: u32) -> u32 {
    var a = j;
    for (var k = 0u; k < up; k++) {
        a = u32(parents.data[a]);
    }
    return a;
}

// The world position of `ankle` without locks: forward kinematics down its chain only, root
// first, then the placement (pose_unlocked). The chain is walked again for each joint rather
// than kept in an array: a local array costs its zeroing at every call, on every lane.
fn unlocked_ankle(s: GpuMotionState, sampling: Sampling, ankle: u32) -> vec3<f32> {
    var depth = 0u;
    var j = parents.data[ankle];
    while j >= 0 {
        depth += 1u;
        j = parents.data[u32(j)];
    }
    var model = blended_local(sampling, ancestor(ankle, depth));
    for (var up = depth; up > 0u; up--) {
        model = model * blended_local(sampling, ancestor(ankle, up - 1u));
    }
    return (placement(s) * model)[3].xyz;
}

// Wave::velocity.
fn wave_velocity(wave: GpuWave, position: vec2<f32>, time: f32) -> vec2<f32> {
    let swell = 0.5 - 0.5 * cos(TAU * (time / params.wave_period + wave.phase));
    let level = clamp(1.3 * swell - 0.15, 0.0, 1.0);
    let r = length(position);
    var out = vec2<f32>(1.0, 0.0);
    if r > 1e-3 {
        out = position / r;
    }
    let along = vec2<f32>(-out.y, out.x) * wave.sense;
    let direction = normalize(along + out * clamp(0.5 * (wave.radius - r), -1.0, 1.0));
    return direction * (wave.peak * level);
}

@compute @workgroup_size(64)
fn steer(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.agent_count {
        return;
    }
    let wave = waves.data[i];
    if wave.sense != 0.0 {
        let s = states.data[i];
        desired.data[i] = wave_velocity(wave, s.position, s.time);
    }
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
        // sim::motion: slower than TURN_FULL_SPEED, in proportion.
        let rate = params.turn_rate * min(length(want_velocity) / TURN_FULL_SPEED, 1.0);
        let max_turn = rate * dt;
        heading = wrap_angle(heading + clamp(turn, -max_turn, max_turn));
    }
    let direction = vec2<f32>(sin(heading), cos(heading));
    let blend = gait_blend(speed);
    var phase = s.phase;
    if blend.cycle > 0.0 {
        phase = rem_euclid(s.phase + dt / blend.cycle, 1.0);
    }
    var next = GpuMotionState(
        s.position + direction * (speed * dt),
        heading,
        speed,
        phase,
        s.time + dt,
        s.left_step,
        s.right_step,
        s.left_lock,
        s.right_lock,
    );
    // Feet: one that has come down is held where the clips put it, one held stays held, one
    // in the air is free (MotionState::lock_feet).
    // The clips are sampled only when a foot comes down: twice a cycle.
    if params.left_ankle < params.joint_count {
        let hold = contact(blend, next.phase);
        if hold.x < 0.0 {
            next.left_lock = vec4<f32>(0.0);
        } else if next.left_lock.w == 0.0 {
            let sampling = sampling_in(blend, next);
            next.left_lock = vec4<f32>(unlocked_ankle(next, sampling, params.left_ankle), 1.0);
        }
        if hold.y < 0.0 {
            next.right_lock = vec4<f32>(0.0);
        } else if next.right_lock.w == 0.0 {
            let sampling = sampling_in(blend, next);
            next.right_lock = vec4<f32>(unlocked_ankle(next, sampling, params.right_ankle), 1.0);
        }
        if stands(blend) {
            let looks = (i / STEP_LOOK_GROUP + params.step_index) % STEP_LOOK_EVERY == 0u;
            next = step_feet(next, blend, looks, dt);
        } else {
            // Walking, a hold carried over from standing fades (steps: what is left of it).
            let stood = stands(gait_blend(s.speed));
            var left = vec2<f32>(s.left_step, s.right_step) - dt / HOLD_FADE;
            if stood {
                left = vec2<f32>(1.0 - dt / HOLD_FADE);
            }
            next.left_step = 0.0;
            next.right_step = 0.0;
            if hold.x < 0.0 && s.left_lock.w != 0.0 && left.x > 0.0 {
                next.left_lock = s.left_lock;
                next.left_step = left.x;
            }
            if hold.y < 0.0 && s.right_lock.w != 0.0 && left.y > 0.0 {
                next.right_lock = s.right_lock;
                next.right_step = left.y;
            }
        }
    }
    states.data[i] = next;
}

// How far along the ground a standing body's step has carried the foot (step_travel).
fn step_travel(progress: f32) -> f32 {
    let t = clamp((progress - STEP_MOVES.x) / (STEP_MOVES.y - STEP_MOVES.x), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

// One stretch of a standing body's step of a held foot (MotionState::step_feet).
fn step_foot(lock: vec4<f32>, goal: vec3<f32>, progress: f32, dt: f32) -> vec4<f32> {
    let to = min(progress + dt / STEP_TIME, 1.0);
    let was = step_travel(progress);
    let now = step_travel(to);
    var share = 0.0;
    if was < 1.0 {
        share = 1.0;
        if now < 1.0 {
            share = (now - was) / (1.0 - was);
        }
    }
    var step = 0.0;
    if to < 1.0 {
        step = to;
    }
    // xyz the hold, w the step's progress.
    return vec4<f32>(lock.xyz + (goal - lock.xyz) * share, step);
}

// A standing body's steps (MotionState::step_feet): a held foot the clips' foot has left
// more than STEP_AFTER behind steps to it, one at a time, the farther first; a step begins
// only where the body looks.
fn step_feet(s: GpuMotionState, blend: Blend, looks: bool, dt: f32) -> GpuMotionState {
    var next = s;
    var left = s.left_step > 0.0;
    var right = s.right_step > 0.0;
    if !left && !right && !looks {
        return next;
    }
    // Sampled only here: finding the key intervals costs more than the rest of the step.
    let sampling = sampling_in(blend, s);
    var left_spot = vec3<f32>(0.0);
    var right_spot = vec3<f32>(0.0);
    if left {
        left_spot = unlocked_ankle(s, sampling, params.left_ankle);
    }
    if right {
        right_spot = unlocked_ankle(s, sampling, params.right_ankle);
    }
    if !left && !right {
        left_spot = unlocked_ankle(s, sampling, params.left_ankle);
        right_spot = unlocked_ankle(s, sampling, params.right_ankle);
        var far = vec2<f32>(0.0);
        if s.left_lock.w != 0.0 {
            far.x = length(left_spot.xz - s.left_lock.xz);
        }
        if s.right_lock.w != 0.0 {
            far.y = length(right_spot.xz - s.right_lock.xz);
        }
        if far.y > far.x {
            right = far.y > STEP_AFTER;
        } else {
            left = far.x > STEP_AFTER;
        }
    }
    if left && s.left_lock.w != 0.0 {
        let stepped = step_foot(s.left_lock, left_spot, s.left_step, dt);
        next.left_lock = vec4<f32>(stepped.xyz, 1.0);
        next.left_step = stepped.w;
    }
    if right && s.right_lock.w != 0.0 {
        let stepped = step_foot(s.right_lock, right_spot, s.right_step, dt);
        next.right_lock = vec4<f32>(stepped.xyz, 1.0);
        next.right_step = stepped.w;
    }
    return next;
}

fn axis_angle(axis: vec3<f32>, angle: f32) -> vec4<f32> {
    let half = 0.5 * angle;
    return vec4<f32>(axis * sin(half), cos(half));
}

fn angle_between(u: vec3<f32>, v: vec3<f32>) -> f32 {
    return atan2(length(cross(u, v)), dot(u, v));
}

fn descends_from(j_in: u32, ancestor: u32) -> bool {
    var j = parents.data[j_in];
    while j >= 0 {
        if u32(j) == ancestor {
            return true;
        }
        j = parents.data[u32(j)];
    }
    return false;
}

// Turns joint `top` of the member at `base` and every joint below it by `q` about `pivot`.
fn rotate_below(base: u32, top: u32, pivot: vec3<f32>, q: vec4<f32>) {
    let r = trs_matrix(vec3<f32>(0.0), q, vec3<f32>(1.0));
    var to_pivot = mat4x4<f32>(
        vec4<f32>(1.0, 0.0, 0.0, 0.0),
        vec4<f32>(0.0, 1.0, 0.0, 0.0),
        vec4<f32>(0.0, 0.0, 1.0, 0.0),
        vec4<f32>(pivot, 1.0),
    );
    var from_pivot = to_pivot;
    from_pivot[3] = vec4<f32>(-pivot, 1.0);
    let turn = to_pivot * r * from_pivot;
    for (var j = top; j < params.joint_count; j++) {
        if j == top || descends_from(j, top) {
            store(base + j, turn * load(base + j));
        }
    }
}

// TwoBoneIkJob: the ankle of hip -> knee -> ankle reaches `goal`, the knee bending in the
// leg's own plane, by `weight`.
fn two_bone_ik(base: u32, hip: u32, knee: u32, ankle: u32, goal: vec3<f32>, weight: f32) {
    if weight <= 0.0 {
        return;
    }
    let a = load(base + hip)[3].xyz;
    let b = load(base + knee)[3].xyz;
    let c = load(base + ankle)[3].xyz;
    let lab = length(b - a);
    let lcb = length(c - b);
    if lab < 1e-6 || lcb < 1e-6 {
        return;
    }
    let lat = clamp(length(goal - a), abs(lab - lcb) + REACH_MARGIN, lab + lcb - REACH_MARGIN);
    let ac_ab_0 = angle_between(c - a, b - a);
    let ba_bc_0 = angle_between(a - b, c - b);
    let ac_ab_1 = acos_signed(clamp((lcb * lcb - lab * lab - lat * lat) / (-2.0 * lab * lat), -1.0, 1.0));
    let ba_bc_1 = acos_signed(clamp((lat * lat - lab * lab - lcb * lcb) / (-2.0 * lab * lcb), -1.0, 1.0));
    let plane = cross(c - a, b - a);
    var axis: vec3<f32>;
    if length(plane) > 1e-6 {
        axis = normalize(plane);
    } else {
        let bent = cross(c - a, load(base + hip)[2].xyz);
        axis = vec3<f32>(1.0, 0.0, 0.0);
        if length(bent) > 0.0 {
            axis = normalize(bent);
        }
    }
    rotate_below(base, knee, b, axis_angle(axis, (ba_bc_1 - ba_bc_0) * weight));
    rotate_below(base, hip, a, axis_angle(axis, (ac_ab_1 - ac_ab_0) * weight));
    let c1 = load(base + ankle)[3].xyz;
    let reached = normalize(c1 - a);
    let wanted = normalize(goal - a);
    let half = 1.0 + dot(reached, wanted);
    if half > 1e-6 {
        let arc = normalize(vec4<f32>(cross(reached, wanted), half));
        let turn = normalize(vec4<f32>(0.0, 0.0, 0.0, 1.0) * (1.0 - weight) + arc * weight);
        rotate_below(base, hip, a, turn);
    }
}

// Reaches a held foot by IK on its leg in model space (hold_feet); its height still follows
// the clips.
fn hold_foot(base: u32, s: GpuMotionState, ankle: u32, lock: vec4<f32>, hold: f32, step: f32, standing: bool) {
    if lock.w == 0.0 || (hold < 0.0 && step <= 0.0) {
        return;
    }
    // Standing, a step lifts the foot; setting off, a hold carried over fades.
    var weight = hold;
    var lift = 0.0;
    if standing {
        lift = STEP_LIFT * sin(PI * step);
    } else if hold < 0.0 {
        weight = step;
    }
    let knee = parents.data[ankle];
    if knee < 0 {
        return;
    }
    let hip = parents.data[u32(knee)];
    if hip < 0 {
        return;
    }
    // World to model space (MotionState::to_model).
    let half = -0.5 * s.heading;
    let to_model = vec4<f32>(0.0, sin(half), 0.0, cos(half));
    let on_ground = rotate(to_model, vec3<f32>(lock.x, 0.0, lock.z) - vec3<f32>(s.position.x, 0.0, s.position.y));
    let foot = load(base + ankle)[3];
    // Dragged along past MAX_HOLD from the clips' foot (a body turning on it).
    let clips_foot = vec3<f32>(foot.x, 0.0, foot.z);
    let away = on_ground - clips_foot;
    let far = length(away);
    var held = on_ground;
    if far > MAX_HOLD {
        held = clips_foot + away * (MAX_HOLD / far);
    }
    two_bone_ik(base, u32(hip), u32(knee), ankle, vec3<f32>(held.x, foot.y + lift, held.z), weight);
}

@compute @workgroup_size(64)
fn pose(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.agent_count {
        return;
    }
    let s = states.data[i];
    let sampling = sampling_of(s);
    let joints = params.joint_count;
    let base = i * joints;
    // Model space first (pose_model), the held feet reached there, then placed.
    for (var j = 0u; j < joints; j++) {
        let local = blended_local(sampling, j);
        let parent = parents.data[j];
        var model = local;
        if parent >= 0 {
            model = load(base + u32(parent)) * local;
        }
        store(base + j, model);
    }
    if params.left_ankle < joints {
        let hold = contact(sampling.blend, s.phase);
        let standing = stands(sampling.blend);
        hold_foot(base, s, params.left_ankle, s.left_lock, hold.x, s.left_step, standing);
        hold_foot(base, s, params.right_ankle, s.right_lock, hold.y, s.right_step, standing);
    }
    let root = placement(s);
    for (var j = 0u; j < joints; j++) {
        store(base + j, root * load(base + j));
    }
}

// Joint 0 alone, placed, as `pose` makes it (its model matrix is its local one, and no held
// foot moves it): for the cull pass, which reads only joint 0, over the frames before a
// replay's first. `MotionPass` uses it only where the legs' chains leave joint 0 alone.
@compute @workgroup_size(64)
fn pose_root(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.agent_count {
        return;
    }
    let s = states.data[i];
    let base = i * params.joint_count;
    store(base, blended_local(sampling_of(s), 0u));
    store(base, placement(s) * load(base));
}
