// Chooses what is drawn of each agent: its bounding sphere (about joint 0, from the animation
// pass's matrices) against the view frustum, then a level of detail from the sphere's height
// on screen, with hysteresis against the agent's level last frame. Each agent in view is
// appended to its level's list and adds itself to that level's indirect draw (near and middle:
// an instance a body; far: its indices in one instance, as far bodies are only 8 vertices), so
// the CPU never sees the crowd. This mirrors src/render/lod.rs step for step; layouts are defined once
// in Rust (src/render/layout.rs) and a test checks these against them.

// include: cull_params.wgsl

// VkDrawIndexedIndirectCommand.
struct GpuDrawArgs {
    index_count: atomic<u32>,
    instance_count: atomic<u32>,
    first_index: u32,
    vertex_offset: i32,
    first_instance: u32,
}

struct Matrices { data: array<JointMatrix> }
struct AgentList { data: array<u32> }
struct DrawArgsList { data: array<GpuDrawArgs, 3> }
struct Levels { data: array<u32> }

const LEVEL_NEAR: u32 = 0u;
const LEVEL_MIDDLE: u32 = 1u;
const LEVEL_FAR: u32 = 2u;
const LEVEL_HIDDEN: u32 = 3u;
// An agent's first frame: no level yet, so no hysteresis (render::lod::NO_LEVEL).
const NO_LEVEL: u32 = 0xffffffffu;

var<immediate> params: CullParams;
@group(0) @binding(0) var<storage, read> matrices: Matrices;
@group(0) @binding(5) var<storage, read_write> visible: AgentList;
@group(0) @binding(6) var<storage, read_write> draw_args: DrawArgsList;
@group(0) @binding(7) var<storage, read_write> levels: Levels;

// LodSettings::level_of.
fn level_of(pixels: f32) -> u32 {
    if pixels >= params.near_pixels {
        return LEVEL_NEAR;
    }
    if pixels >= params.middle_pixels {
        return LEVEL_MIDDLE;
    }
    if pixels >= params.far_pixels {
        return LEVEL_FAR;
    }
    return LEVEL_HIDDEN;
}

// LodSettings::choose.
fn choose(previous: u32, pixels: f32) -> u32 {
    if previous == NO_LEVEL {
        return level_of(pixels);
    }
    let finest = level_of(pixels / (1.0 + params.hysteresis));
    let coarsest = level_of(pixels / (1.0 - params.hysteresis));
    return clamp(previous, coarsest, finest);
}

// frustum_planes and sphere_in_frustum.
fn in_frustum(center: vec3<f32>) -> bool {
    let m = transpose(params.view_proj);
    let planes = array<vec4<f32>, 6>(m[3] + m[0], m[3] - m[0], m[3] + m[1], m[3] - m[1], m[2], m[3] - m[2]);
    for (var i = 0u; i < 6u; i++) {
        let p = planes[i] / length(planes[i].xyz);
        if dot(p.xyz, center) + p.w < -params.radius {
            return false;
        }
    }
    return true;
}

@compute @workgroup_size(64)
fn cull(@builtin(global_invocation_id) id: vec3<u32>) {
    let agent = id.x;
    if agent >= params.agent_count {
        return;
    }
    let rows = matrices.data[agent * params.joint_count].rows;
    let center = vec3<f32>(rows[0].w, rows[1].w, rows[2].w);
    // projected_pixels: the depth in view is clip w.
    let depth = dot(transpose(params.view_proj)[3], vec4<f32>(center, 1.0));
    let pixels = 2.0 * params.radius * params.pixels_per_unit / max(depth, 1e-3);
    let level = choose(levels.data[agent], pixels);
    levels.data[agent] = level;
    if level == LEVEL_HIDDEN || !in_frustum(center) {
        return;
    }
    var slot: u32;
    if level == LEVEL_FAR {
        slot = atomicAdd(&draw_args.data[level].index_count, params.far_indices) / params.far_indices;
    } else {
        slot = atomicAdd(&draw_args.data[level].instance_count, 1u);
    }
    visible.data[level * params.agent_count + slot] = agent;
}
