// Chooses what is drawn of each agent: its bounding sphere (about joint 0, from the animation
// pass's matrices) against the view frustum, then a level of detail from the sphere's height
// on screen, with hysteresis against the agent's level last frame (`cull`, one thread an
// agent). Then `compact` (one workgroup) finds where each block of agents starts in each
// level's list and sets each level's indirect draw (near and middle: an instance a body; far:
// its indices in one instance, as far bodies are only 8 vertices) and the skin pass's
// workgroups for the meshes drawn, and `scatter` (one thread a block) lists the block's drawn
// agents there. The CPU never sees the crowd.
// Each list is in agent order, not in the order threads finish, so that where two bodies meet
// at one depth the same one wins every run and frames are the same bytes. This mirrors
// src/render/lod.rs step for step; layouts are defined once in Rust (src/render/layout) and
// a test checks these against them.

// include: cull_params.wgsl

struct Matrices { data: array<JointMatrix> }
struct AgentList { data: array<u32> }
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
// This frame's level of each agent, LEVEL_HIDDEN where it is not drawn.
@group(0) @binding(12) var<storage, read_write> drawn: Levels;
// Per block of BLOCK_AGENTS agents: where its agents start in each level's list.
struct Blocks { data: array<vec4<u32>> }
@group(0) @binding(13) var<storage, read_write> blocks: Blocks;
// The skin pass's workgroups (VkDispatchIndirectCommand): the joints of the near and middle
// lists, SKIN_WORKGROUP_SIZE a group, so that only drawn meshes are skinned.
struct DispatchArgs { x: u32, y: u32, z: u32 }
@group(0) @binding(14) var<storage, read_write> skin_groups: DispatchArgs;
const SKIN_WORKGROUP_SIZE: u32 = 64u;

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

// Agents a block of the lists is made of: `compact` counts them, `scatter` lists them.
const BLOCK_AGENTS: u32 = 64u;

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
        drawn.data[agent] = LEVEL_HIDDEN;
    } else {
        drawn.data[agent] = level;
    }
}

// The agents of block `block` drawn at each level.
fn block_count(block: u32) -> vec4<u32> {
    var count = vec4<u32>(0u);
    let end = min((block + 1u) * BLOCK_AGENTS, params.agent_count);
    for (var agent = block * BLOCK_AGENTS; agent < end; agent++) {
        let level = drawn.data[agent];
        if level < LEVEL_HIDDEN {
            count[level] += 1u;
        }
    }
    return count;
}

const COMPACT_THREADS: u32 = 256u;
// Each thread's count of the agents drawn at each level in its run of blocks.
var<workgroup> run_counts: array<vec4<u32>, COMPACT_THREADS>;

// One workgroup: where each block's agents start in each level's list (each thread counts a
// run of blocks, then starts from the counts of the runs before it), and each level's draw
// from the totals.
@compute @workgroup_size(256)
fn compact(@builtin(local_invocation_index) lane: u32) {
    let blocks_in_all = (params.agent_count + BLOCK_AGENTS - 1u) / BLOCK_AGENTS;
    let run = (blocks_in_all + COMPACT_THREADS - 1u) / COMPACT_THREADS;
    let begin = min(lane * run, blocks_in_all);
    let end = min(begin + run, blocks_in_all);
    var mine = vec4<u32>(0u);
    for (var block = begin; block < end; block++) {
        let count = block_count(block);
        blocks.data[block] = count;
        mine += count;
    }
    run_counts[lane] = mine;
    workgroupBarrier();
    var at = vec4<u32>(0u);
    for (var before = 0u; before < lane; before++) {
        at += run_counts[before];
    }
    for (var block = begin; block < end; block++) {
        let count = blocks.data[block];
        blocks.data[block] = at;
        at += count;
    }
    // The last run ends each list: its end is the lists' lengths.
    if lane == COMPACT_THREADS - 1u {
        draw_args.data[LEVEL_NEAR].instance_count = at[LEVEL_NEAR];
        draw_args.data[LEVEL_MIDDLE].instance_count = at[LEVEL_MIDDLE];
        draw_args.data[LEVEL_FAR].index_count = at[LEVEL_FAR] * params.far_indices;
        let skinned = (at[LEVEL_NEAR] + at[LEVEL_MIDDLE]) * params.joint_count;
        skin_groups.x = (skinned + SKIN_WORKGROUP_SIZE - 1u) / SKIN_WORKGROUP_SIZE;
        skin_groups.y = 1u;
        skin_groups.z = 1u;
    }
}

// One thread a block: lists the block's drawn agents, in order, from where `compact` says the
// block starts in each level's list.
@compute @workgroup_size(64)
fn scatter(@builtin(global_invocation_id) id: vec3<u32>) {
    let block = id.x;
    if block * BLOCK_AGENTS >= params.agent_count {
        return;
    }
    var at = blocks.data[block];
    let end = min((block + 1u) * BLOCK_AGENTS, params.agent_count);
    for (var agent = block * BLOCK_AGENTS; agent < end; agent++) {
        let level = drawn.data[agent];
        if level < LEVEL_HIDDEN {
            visible.data[level * params.agent_count + at[level]] = agent;
            at[level] += 1u;
        }
    }
}
