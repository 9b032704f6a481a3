// Animates the whole crowd: per agent, the clip-local time, the key interval, slerp / nlerp /
// step per joint, forward kinematics in parents-first order and the agent's placement. Two
// dispatch shapes: `animate` (a thread per agent, the default; its entry point is made for
// each skeleton, below) and `animate_joints` (a thread per joint of each agent).
//
// This mirrors the CPU reference step for step (src/anim/interp.rs, src/anim/sampling.rs, src/sim/crowd.rs,
// src/anim/transform.rs): the same shortest-path flip, small-angle threshold, polynomial acos and
// formulas, so the two agree to f32 rounding. The struct layouts are defined once in Rust
// (src/render/layout); a test checks that these match them.

// include: clip_data.wgsl
// include: joint_output.wgsl

struct Params {
    time: f32,
    agent_count: u32,
    joint_count: u32,
    ground_size: f32,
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

struct Agents { data: array<GpuAgent> }

// render::layout::GpuInterval: one joint between two keys, ready to interpolate.
struct GpuInterval {
    from_rotation: vec4<f32>,
    to_rotation: vec4<f32>,
    from_translation: vec3<f32>,
    angle: f32,
    to_translation: vec3<f32>,
    inverse_sine: f32,
    from_scale: vec3<f32>,
    mode: u32,
    to_scale: vec3<f32>,
    pad: u32,
}

struct Intervals { data: array<GpuInterval> }

var<immediate> params: Params;
@group(0) @binding(5) var<storage, read> agents: Agents;
// Laid out as the poses: the interval from key k of a clip of joint j at
// (first_key + k) * joints + j.
@group(0) @binding(7) var<storage, read> intervals: Intervals;

fn wrap_ground(v: f32, size: f32) -> f32 {
    let s = v + size * 0.5;
    return s - floor(s / size) * size - size * 0.5;
}

// What a thread of the agent shape works out once for all of an agent's joints.
struct AgentFrame {
    interval: KeyRow,
    previous: KeyRow,
    weight: f32,
    placement: mat4x4<f32>,
    base: u32,
}

fn agent_frame(agent_index: u32) -> AgentFrame {
    let agent = agents.data[agent_index];
    let interval = key_row_of(agent.clip, agent.rate, agent.time_offset);
    let weight = blend_weight(agent);
    var previous = interval;
    if weight < 1.0 {
        previous = key_row_of(agent.from_clip, agent.from_rate, agent.from_time_offset);
    }
    return AgentFrame(interval, previous, weight, placement_of(agent), agent_index * params.joint_count);
}

// The agent shape's entry point `animate` is made for each skeleton (render::animate,
// agent_entry_point). Unrolled (up to 8 joints by default), each joint's world matrix is kept
// in a register for its children:
//
//   let f = agent_frame(agent_index);
//   let w0 = f.placement * agent_local(f.interval, f.previous, f.weight, 0u);
//   store(f.base + 0u, w0);
//   let w1 = w0 * agent_local(f.interval, f.previous, f.weight, 1u);
//   ...
//
// Looped (above 8), one loop over the joints takes each parent from the joint before it (a
// register) or reads it back from the output:
//
//   var last = f.placement;
//   for (var j = 0u; j < JOINTS; j++) {
//       ... above = last, or load(f.base + parent) ...
//       last = above * agent_local(f.interval, f.previous, f.weight, j);
//       store(f.base + j, last);
//   }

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
        let interval = key_row_of(agent.clip, agent.rate, agent.time_offset);
        let weight = blend_weight(agent);
        var previous = interval;
        if weight < 1.0 {
            previous = key_row_of(agent.from_clip, agent.from_rate, agent.from_time_offset);
        }
        let local = agent_local(interval, previous, weight, j);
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

// Where a clip's key interval starts in the interval records, and how far into it.
struct KeyRow {
    row: u32,
    alpha: f32,
}

// The key interval of a clip played at `rate` from `offset`, at the frame's time.
fn key_row_of(clip_index: u32, rate: f32, offset: f32) -> KeyRow {
    let interval = key_interval(clip_index, clip_local_time(clip_index, params.time * rate + offset));
    return KeyRow((clips.data[clip_index].first_key + interval.first) * params.joint_count, interval.alpha);
}

fn placement_of(agent: GpuAgent) -> mat4x4<f32> {
    let p = agent.start + agent.direction * (agent.speed * params.time);
    return trs_matrix(
        vec3<f32>(wrap_ground(p.x, params.ground_size), 0.0, wrap_ground(p.y, params.ground_size)),
        vec4<f32>(0.0, agent.half_heading.x, 0.0, agent.half_heading.y),
        vec3<f32>(agent.scale),
    );
}

// The weight of the agent's current clip: 1 when it is not crossfading (Crowd::agent_blend).
fn blend_weight(agent: GpuAgent) -> f32 {
    if agent.blend_duration <= 0.0 {
        return 1.0;
    }
    return clamp((params.time - agent.blend_start) / agent.blend_duration, 0.0, 1.0);
}

// Joint j of a clip at a key interval, from its interval record: the arithmetic of
// local_trs (slerp_quat, nlerp_quat) after their dot product, flip and acos, which the record
// holds.
fn sample_interval(key: KeyRow, j: u32) -> Trs {
    let r = intervals.data[key.row + j];
    let alpha = key.alpha;
    if r.mode == MODE_STEP {
        if alpha < 1.0 {
            return Trs(r.from_translation, r.from_rotation, r.from_scale);
        }
        return Trs(r.to_translation, r.to_rotation, r.to_scale);
    }
    var q: vec4<f32>;
    if r.inverse_sine == 0.0 {
        q = normalize(r.from_rotation * (1.0 - alpha) + r.to_rotation * alpha);
    } else {
        let wa = sin((1.0 - alpha) * r.angle) * r.inverse_sine;
        let wb = sin(alpha * r.angle) * r.inverse_sine;
        q = normalize(r.from_rotation * wa + r.to_rotation * wb);
    }
    let t = r.from_translation + (r.to_translation - r.from_translation) * alpha;
    let s = r.from_scale + (r.to_scale - r.from_scale) * alpha;
    return Trs(t, q, s);
}

// The agent's local matrix of joint j: its clip, crossfaded from the previous one (BlendJob).
fn agent_local(interval: KeyRow, previous: KeyRow, weight: f32, j: u32) -> mat4x4<f32> {
    let to = sample_interval(interval, j);
    if weight >= 1.0 {
        return trs_matrix(to.t, to.q, to.s);
    }
    let was = sample_interval(previous, j);
    var sum = blend_start();
    sum = blend_add(sum, was, 1.0 - weight);
    sum = blend_add(sum, to, weight);
    return blend_matrix(sum);
}
