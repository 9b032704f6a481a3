// The simulation's state on the GPU, shared by the ORCA passes (orca.wgsl) and the rest of the
// step (step.wgsl): one pipeline layout binds the same buffers for both. Needs
// motion_state.wgsl included before it. Layouts are defined
// once in Rust (src/render/layout.rs); a test checks these against them.

struct SimParams {
    agent_count: u32,
    vertex_count: u32,
    // Buckets of the grid's table, less one (a power of two, less one).
    table_mask: u32,
    max_neighbors: u32,
    // The grid's cell: the neighbour distance for ORCA, twice the largest radius for contacts.
    cell: f32,
    time_horizon: f32,
    time_horizon_obst: f32,
    dt: f32,
    margin: f32,
    // cos and sin of the keep-right turn, as the CPU computes them.
    keep_right_cos: f32,
    keep_right_sin: f32,
    // Seconds simulated: before this step for `prefer`, after it for `goals`.
    time: f32,
    // The step's number from the start.
    step: u32,
    pad: u32,
    // cos and sin of the sidestep's turn (60 degrees), as the CPU computes them.
    sidestep_cos: f32,
    sidestep_sin: f32,
}

struct GpuOrcaAgent {
    position: vec2<f32>,
    velocity: vec2<f32>,
    preferred: vec2<f32>,
    radius: f32,
    max_speed: f32,
}

struct GpuObstacleVertex {
    point: vec2<f32>,
    unit_dir: vec2<f32>,
    convex: u32,
    next: u32,
    prev: u32,
    pad: u32,
}

// sim::scenario::Progress, with the agent's speed, arrival distance and group.
struct GpuProgress {
    goal: vec2<f32>,
    leg_start: vec2<f32>,
    // Where the agent was before this step.
    last: vec2<f32>,
    waypoint: u32,
    // DONE, REACHED_ANY.
    flags: u32,
    standing_until: f32,
    sidestep_until: f32,
    leg_time: f32,
    leg_path: f32,
    slow_for: f32,
    stuck_for: f32,
    speed: f32,
    arrive: f32,
    group: u32,
    key: u32,
    draws: u32,
    legs: u32,
    time_ratio_sum: f32,
    path_ratio_sum: f32,
    collisions: u32,
    deepest: f32,
    obstacle_hits: u32,
    sidestep_side: f32,
}

// A group's goals (sim::scenario::Goals): FINAL_GOAL, WAYPOINTS (first and count in
// `waypoints`) or WANDER (in min..max, standing with probability `stand`).
struct GpuGroup {
    kind: u32,
    first: u32,
    count: u32,
    pad: u32,
    min: vec2<f32>,
    max: vec2<f32>,
    stand: f32,
    pause: f32,
    pad2: vec2<u32>,
}

// Agents at their final goal, the step after which all were (0 while some are not), and
// whether the contact pass running pushed anyone.
struct GpuStatus {
    done: atomic<u32>,
    finished_step: atomic<u32>,
    pushed: atomic<u32>,
    pad: u32,
}

// What a contact pass found for one agent: its push, and the measures of the step (kept from
// the last pass that ran).
struct GpuContact {
    push: vec2<f32>,
    collisions: u32,
    deepest: f32,
    in_obstacle: u32,
    pad: u32,
}

// VkDispatchIndirectCommand.
struct DispatchArgs {
    x: u32,
    y: u32,
    z: u32,
}

struct OrcaAgents { data: array<GpuOrcaAgent> }
struct ObstacleVertices { data: array<GpuObstacleVertex> }
struct Counters { data: array<atomic<u32>> }
struct Indices { data: array<u32> }
struct Vectors { data: array<vec2<f32>> }
struct Progresses { data: array<GpuProgress> }
struct Groups { data: array<GpuGroup> }
struct Bodies { data: array<GpuMotionState> }
struct Contacts { data: array<GpuContact> }
// The dispatches of the next contact pass: over the agents, over the grid's table, and one
// workgroup; each zero when the pass before pushed nobody.
struct ContactDispatches {
    agents: DispatchArgs,
    table: DispatchArgs,
    one: DispatchArgs,
}

const FINAL_GOAL: u32 = 0u;
const WAYPOINTS: u32 = 1u;
const WANDER: u32 = 2u;
const DONE: u32 = 1u;
const REACHED_ANY: u32 = 2u;

var<immediate> params: SimParams;
@group(0) @binding(0) var<storage, read_write> agents: OrcaAgents;
@group(0) @binding(1) var<storage, read> vertices: ObstacleVertices;
// Per bucket, its agents' count, then (after `scan`) where they start in `order`; one more
// entry than buckets.
@group(0) @binding(2) var<storage, read_write> starts: Counters;
// Per bucket, how many of its agents `scatter` has placed.
@group(0) @binding(3) var<storage, read_write> fill: Counters;
@group(0) @binding(4) var<storage, read_write> order: Indices;
@group(0) @binding(5) var<storage, read_write> new_velocities: Vectors;
@group(0) @binding(6) var<storage, read_write> progress: Progresses;
@group(0) @binding(7) var<storage, read> groups: Groups;
@group(0) @binding(8) var<storage, read> waypoints: Vectors;
@group(0) @binding(9) var<storage, read_write> contact: Contacts;
@group(0) @binding(10) var<storage, read_write> status: GpuStatus;
// With bodies: the walking crowd's states (motion.wgsl's), and the desired velocities it
// steps towards. Without, one unused entry each.
@group(0) @binding(11) var<storage, read_write> bodies: Bodies;
@group(0) @binding(12) var<storage, read_write> body_desired: Vectors;
@group(0) @binding(13) var<storage, read_write> dispatches: ContactDispatches;

fn det(a: vec2<f32>, b: vec2<f32>) -> f32 {
    return a.x * b.y - a.y * b.x;
}

fn left_of(a: vec2<f32>, b: vec2<f32>, c: vec2<f32>) -> f32 {
    return det(a - c, b - a);
}

fn dist_sq_point_segment(a: vec2<f32>, b: vec2<f32>, c: vec2<f32>) -> f32 {
    let r = dot(c - a, b - a) / dot(b - a, b - a);
    if r < 0.0 {
        return dot(c - a, c - a);
    }
    if r > 1.0 {
        return dot(c - b, c - b);
    }
    let q = c - (a + r * (b - a));
    return dot(q, q);
}

fn cell_of(p: vec2<f32>) -> vec2<i32> {
    return vec2<i32>(i32(floor(p.x / params.cell)), i32(floor(p.y / params.cell)));
}

// bucket_of in src/sim/neighbors.rs.
fn bucket_of(c: vec2<i32>) -> u32 {
    return ((u32(c.x) * 73856093u) ^ (u32(c.y) * 19349663u)) & params.table_mask;
}

// The non-empty buckets of the 3 x 3 cells around a position, each once (two cells may share
// one): NeighborGrid::around.
struct Around {
    buckets: array<u32, 9>,
    count: u32,
}

fn around(p: vec2<f32>) -> Around {
    var out: Around;
    out.count = 0u;
    let c = cell_of(p);
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            let b = bucket_of(c + vec2<i32>(dx, dy));
            var seen = false;
            for (var s = 0u; s < out.count; s++) {
                seen = seen || out.buckets[s] == b;
            }
            if !seen && atomicLoad(&starts.data[b]) < atomicLoad(&starts.data[b + 1u]) {
                out.buckets[out.count] = b;
                out.count += 1u;
            }
        }
    }
    return out;
}
