// Animates the whole crowd: per agent, the clip-local time, the key interval, slerp / nlerp /
// step per joint, forward kinematics in parents-first order and the agent's placement. Two
// entry points, two dispatch shapes: `animate` (a thread per agent, the default) and
// `animate_joints` (a thread per joint of each agent).
//
// This mirrors the CPU reference step for step (src/anim/interp.rs, src/anim/sampling.rs, src/sim/crowd.rs,
// src/anim/transform.rs): the same shortest-path flip, small-angle threshold, polynomial acos and
// formulas, so the two agree to f32 rounding. The struct layouts are defined once in Rust
// (src/render/layout.rs); a test checks that these match them.

struct Params {
    time: f32,
    agent_count: u32,
    joint_count: u32,
    ground_size: f32,
}

struct GpuClip {
    first_key: u32,
    key_count: u32,
    looping: u32,
    duration: f32,
}

struct GpuPose {
    rotation: vec4<f32>,
    translation: vec4<f32>,
    scale: vec4<f32>,
}

struct GpuAgent {
    start: vec2<f32>,
    direction: vec2<f32>,
    // sin and cos of half the heading: the placement quaternion is (0, s, 0, c).
    half_heading: vec2<f32>,
    clip: u32,
    time_offset: f32,
    rate: f32,
    speed: f32,
    scale: f32,
    // Crossfade from the previous clip (Crowd::agent_blend); blend_duration 0 when none.
    from_clip: u32,
    from_time_offset: f32,
    from_rate: f32,
    blend_start: f32,
    blend_duration: f32,
}

// The top three rows of a joint's world matrix; the bottom row is (0, 0, 0, 1).
// Storage arrays are wrapped in structs: synchronization validation does not see writes through
// a bare runtime-sized array in naga's output.
struct Parents { data: array<i32> }
struct Clips { data: array<GpuClip> }
struct KeyTimes { data: array<f32> }
struct Poses { data: array<GpuPose> }
struct Modes { data: array<u32> }
struct Agents { data: array<GpuAgent> }
struct Output { data: array<JointMatrix> }

var<immediate> params: Params;
@group(0) @binding(0) var<storage, read> parents: Parents;
@group(0) @binding(1) var<storage, read> clips: Clips;
@group(0) @binding(2) var<storage, read> key_times: KeyTimes;
// Key-major per clip: pose of joint j at key k of a clip is poses[(first_key + k) * joints + j].
@group(0) @binding(3) var<storage, read> poses: Poses;
// Interpolation mode of joint j in clip c: modes[c * joints + j] (0 slerp, 1 nlerp, 2 step).
@group(0) @binding(4) var<storage, read> modes: Modes;
@group(0) @binding(5) var<storage, read> agents: Agents;
@group(0) @binding(6) var<storage, read_write> output: Output;

// Interpolation codes, as src/anim/interp.rs numbers them (a test checks both).
const MODE_SLERP: u32 = 0u;
const MODE_NLERP: u32 = 1u;
const MODE_STEP: u32 = 2u;

fn wrap_ground(v: f32, size: f32) -> f32 {
    let s = v + size * 0.5;
    return s - floor(s / size) * size - size * 0.5;
}

fn store(index: u32, m: mat4x4<f32>) {
    let t = transpose(m);
    output.data[index].rows[0] = t[0];
    output.data[index].rows[1] = t[1];
    output.data[index].rows[2] = t[2];
}

fn load(index: u32) -> mat4x4<f32> {
    let r = output.data[index].rows;
    return transpose(mat4x4<f32>(r[0], r[1], r[2], vec4<f32>(0.0, 0.0, 0.0, 1.0)));
}

@compute @workgroup_size(64)
fn animate(@builtin(global_invocation_id) id: vec3<u32>) {
    let agent_index = id.x;
    if agent_index >= params.agent_count {
        return;
    }
    let agent = agents.data[agent_index];
    let joints = params.joint_count;
    let interval = key_interval_of(agent.clip, agent.rate, agent.time_offset);
    let weight = blend_weight(agent);
    var previous = interval;
    if weight < 1.0 {
        previous = key_interval_of(agent.from_clip, agent.from_rate, agent.from_time_offset);
    }
    let placement = placement_of(agent);
    let base = agent_index * joints;
    for (var j = 0u; j < joints; j++) {
        let local = agent_local(agent, interval, previous, weight, j);
        // Forward kinematics: the parent comes first and is already in the output.
        let parent = parents.data[j];
        var world: mat4x4<f32>;
        if parent < 0 {
            world = placement * local;
        } else {
            world = load(base + u32(parent)) * local;
        }
        store(base + j, world);
    }
}

// The other dispatch shape: one thread per (agent, joint). A workgroup holds
// floor(64 / joints) agents; each thread samples its joint into workgroup memory, then forward
// kinematics runs level by level of the hierarchy with a barrier between levels.
const GROUP_THREADS: u32 = 64u;
var<workgroup> group_world: array<mat4x4<f32>, GROUP_THREADS>;

@compute @workgroup_size(64)
fn animate_joints(
    @builtin(local_invocation_index) lane: u32,
    @builtin(workgroup_id) group: vec3<u32>,
) {
    let joints = params.joint_count;
    let agents_per_group = GROUP_THREADS / joints;
    let slot = lane / joints;
    let j = lane % joints;
    let agent_index = group.x * agents_per_group + slot;
    let in_use = slot < agents_per_group && agent_index < params.agent_count;

    var depth = 0u;
    var parent = -1;
    if in_use {
        parent = parents.data[j];
        var up = parent;
        while up >= 0 {
            depth += 1u;
            up = parents.data[u32(up)];
        }
        let agent = agents.data[agent_index];
        let interval = key_interval_of(agent.clip, agent.rate, agent.time_offset);
        let weight = blend_weight(agent);
        var previous = interval;
        if weight < 1.0 {
            previous = key_interval_of(agent.from_clip, agent.from_rate, agent.from_time_offset);
        }
        let local = agent_local(agent, interval, previous, weight, j);
        if parent < 0 {
            group_world[lane] = placement_of(agent) * local;
        } else {
            group_world[lane] = local;
        }
    }
    for (var level = 1u; level < joints; level++) {
        workgroupBarrier();
        if in_use && depth == level {
            group_world[lane] = group_world[lane - j + u32(parent)] * group_world[lane];
        }
    }
    if in_use {
        store(agent_index * joints + j, group_world[lane]);
    }
}

struct Interval {
    first: u32,
    second: u32,
    alpha: f32,
}

// Clip-local time (clip_local_time) and key interval (key_interval) of a clip played at
// `rate` from `offset`.
fn key_interval_of(clip_index: u32, rate: f32, offset: f32) -> Interval {
    let clip = clips.data[clip_index];
    var time = params.time * rate + offset;
    if clip.looping != 0u {
        time = time - floor(time / clip.duration) * clip.duration;
    }
    var lo = 0u;
    var hi = clip.key_count;
    while lo < hi {
        let mid = (lo + hi) / 2u;
        if key_times.data[clip.first_key + mid] <= time {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    var out = Interval(0u, 0u, 0.0);
    if lo > 0u {
        out.first = lo - 1u;
        out.second = out.first;
        if out.first + 1u < clip.key_count {
            out.second = out.first + 1u;
            let t0 = key_times.data[clip.first_key + out.first];
            let t1 = key_times.data[clip.first_key + out.second];
            out.alpha = (time - t0) / (t1 - t0);
        }
    }
    return out;
}

fn placement_of(agent: GpuAgent) -> mat4x4<f32> {
    let p = agent.start + agent.direction * (agent.speed * params.time);
    return trs_matrix(
        vec3<f32>(wrap_ground(p.x, params.ground_size), 0.0, wrap_ground(p.y, params.ground_size)),
        vec4<f32>(0.0, agent.half_heading.x, 0.0, agent.half_heading.y),
        vec3<f32>(agent.scale),
    );
}

struct Trs {
    t: vec3<f32>,
    q: vec4<f32>,
    s: vec3<f32>,
}

// One joint between two keys (interpolate in src/anim/sampling.rs).
fn local_trs(a: GpuPose, b: GpuPose, alpha: f32, mode: u32) -> Trs {
    if mode == MODE_STEP {
        if alpha < 1.0 {
            return Trs(a.translation.xyz, a.rotation, a.scale.xyz);
        }
        return Trs(b.translation.xyz, b.rotation, b.scale.xyz);
    }
    var q: vec4<f32>;
    if mode == MODE_NLERP {
        q = nlerp_quat(a.rotation, b.rotation, alpha);
    } else {
        q = slerp_quat(a.rotation, b.rotation, alpha);
    }
    let t = a.translation.xyz + (b.translation.xyz - a.translation.xyz) * alpha;
    let s = a.scale.xyz + (b.scale.xyz - a.scale.xyz) * alpha;
    return Trs(t, q, s);
}

// Joint j of a clip at a key interval.
fn sample_joint(clip_index: u32, interval: Interval, j: u32) -> Trs {
    let joints = params.joint_count;
    let clip = clips.data[clip_index];
    return local_trs(
        poses.data[(clip.first_key + interval.first) * joints + j],
        poses.data[(clip.first_key + interval.second) * joints + j],
        interval.alpha,
        modes.data[clip_index * joints + j],
    );
}

// The weight of the agent's current clip: 1 when it is not crossfading (Crowd::agent_blend).
fn blend_weight(agent: GpuAgent) -> f32 {
    if agent.blend_duration <= 0.0 {
        return 1.0;
    }
    return clamp((params.time - agent.blend_start) / agent.blend_duration, 0.0, 1.0);
}

// The agent's local matrix of joint j: its clip, crossfaded from the previous one (BlendJob).
fn agent_local(agent: GpuAgent, interval: Interval, previous: Interval, weight: f32, j: u32) -> mat4x4<f32> {
    let to = sample_joint(agent.clip, interval, j);
    if weight >= 1.0 {
        return trs_matrix(to.t, to.q, to.s);
    }
    let was = sample_joint(agent.from_clip, previous, j);
    var sum = BlendSum(vec3<f32>(0.0), vec4<f32>(0.0), vec3<f32>(0.0), 0.0);
    sum = blend_add(sum, was, 1.0 - weight);
    sum = blend_add(sum, to, weight);
    return trs_matrix(sum.t / sum.w, normalize(sum.q), sum.s / sum.w);
}

// A running weighted sum of joint transforms, as BlendingJob keeps it (src/anim/blending.rs):
// each rotation flipped into the hemisphere of the sum so far. A crossfade's weights add up
// to 1, above the job's threshold, so the rest pose never enters here.
struct BlendSum {
    t: vec3<f32>,
    q: vec4<f32>,
    s: vec3<f32>,
    w: f32,
}

fn blend_add(sum: BlendSum, x: Trs, w: f32) -> BlendSum {
    var q = x.q;
    if dot(sum.q, q) < 0.0 {
        q = -q;
    }
    return BlendSum(sum.t + x.t * w, sum.q + q * w, sum.s + x.s * w, sum.w + w);
}
