// The simulation's state on the GPU, shared by the ORCA passes (orca.wgsl) and the rest of the
// step (step.wgsl): one pipeline layout binds the same buffers for both. Needs
// motion_state.wgsl included before it. Layouts are defined
// once in Rust (src/render/layout); a test checks these against them.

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
    // 1 where the CrowdModel is Pedestrian.
    pedestrian: u32,
    // cos and sin of the sidestep's turn (60 degrees), as the CPU computes them.
    sidestep_cos: f32,
    sidestep_sin: f32,
    // The obstacles' grid (sim::edge_grid): its corner, cell and size, and where its edges
    // and their first cells start in `edge_grid`.
    grid_x: f32,
    grid_z: f32,
    grid_cell: f32,
    grid_cols: u32,
    grid_rows: u32,
    grid_edges_at: u32,
    grid_firsts_at: u32,
    // 1 where agents keep right only when meeting someone (KeepRight::Oncoming).
    keep_right_oncoming: u32,
    // A periodic corridor along x (sim::neighbors::Period): its start and length, 0 if none.
    period_start: f32,
    period_length: f32,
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
    // The velocity it is steered at by hand (the viewer's keys), where `is_steered` is 1.
    steered: vec2<f32>,
    is_steered: u32,
    pad: u32,
}

// A group's goals (sim::scenario::Goals): FINAL_GOAL, WAYPOINTS (first and count, in twos of
// `waypoints`), WANDER (in min..max, standing with probability `stand`) or HEADING (along
// the direction in `min`).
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
const HEADING: u32 = 3u;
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
// The obstacle edges in cells: per cell where its edges start (one more entry than cells),
// the edges (by first vertex), then each edge's first cell (row << 16 | column).
@group(0) @binding(14) var<storage, read> edge_grid: Indices;

// Beyond any scenario coordinate (they lie within 1e5 m): the far end of a ray.
const FAR: f32 = 1e30;

// A walk over the edges in the cells a box overlaps (EdgeGrid::cells_of), each edge once: in
// the first cell of the box that holds it. Begin with walk_edges, then take walk_next until it
// gives -1.
var<private> walk_cells: vec4<i32>;
var<private> walk_cell: vec2<i32>;
var<private> walk_at: u32;
var<private> walk_end: u32;

fn grid_cell_of(v: f32, origin: f32, count: u32) -> f32 {
    // Clamped in floats first: far-off values do not fit an i32.
    return clamp(floor((v - origin) / params.grid_cell), -1.0, f32(count));
}

fn walk_edges(lo: vec2<f32>, hi: vec2<f32>) {
    walk_cells = vec4<i32>(
        i32(max(grid_cell_of(lo.x, params.grid_x, params.grid_cols), 0.0)),
        i32(min(grid_cell_of(hi.x, params.grid_x, params.grid_cols), f32(params.grid_cols) - 1.0)),
        i32(max(grid_cell_of(lo.y, params.grid_z, params.grid_rows), 0.0)),
        i32(min(grid_cell_of(hi.y, params.grid_z, params.grid_rows), f32(params.grid_rows) - 1.0)),
    );
    walk_cell = vec2<i32>(walk_cells.x, walk_cells.z);
    walk_at = 0u;
    walk_end = 0u;
    if walk_cells.x <= walk_cells.y && walk_cells.z <= walk_cells.w {
        walk_enter();
    }
}

fn walk_enter() {
    let c = u32(walk_cell.y) * params.grid_cols + u32(walk_cell.x);
    walk_at = edge_grid.data[c];
    walk_end = edge_grid.data[c + 1u];
}

fn walk_next() -> i32 {
    loop {
        if walk_cells.x > walk_cells.y || walk_cells.z > walk_cells.w {
            return -1;
        }
        while walk_at < walk_end {
            let k = edge_grid.data[params.grid_edges_at + walk_at];
            walk_at += 1u;
            let first = edge_grid.data[params.grid_firsts_at + k];
            let visit_in = vec2<i32>(
                max(i32(first & 0xFFFFu), walk_cells.x),
                max(i32(first >> 16u), walk_cells.z),
            );
            if all(visit_in == walk_cell) {
                return i32(k);
            }
        }
        // The next cell, row by row; past the last, the walk is over.
        walk_cell.x += 1;
        if walk_cell.x > walk_cells.y {
            walk_cell = vec2<i32>(walk_cells.x, walk_cell.y + 1);
        }
        if walk_cell.y > walk_cells.w {
            walk_cells.z = walk_cells.w + 1;
            return -1;
        }
        walk_enter();
    }
    return -1;
}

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

// Period::columns: whole cells across a periodic corridor, at least a cell wide.
fn period_columns() -> i32 {
    return max(i32(floor(params.period_length / params.cell)), 1);
}

// Period::wrap.
fn wrap_x(x: f32) -> f32 {
    let start_to = x - params.period_start;
    var along = start_to - params.period_length * floor(start_to / params.period_length);
    if along >= params.period_length {
        along = 0.0;
    }
    return params.period_start + along;
}

// sim::neighbors::offset: the way from p to q, across a periodic corridor's ends if nearer.
fn way(p: vec2<f32>, q: vec2<f32>) -> vec2<f32> {
    var d = q - p;
    if params.period_length > 0.0 {
        d.x = d.x - params.period_length * floor(d.x / params.period_length + 0.5);
    }
    return d;
}

// NeighborGrid::cell_at.
fn cell_of(p: vec2<f32>) -> vec2<i32> {
    if params.period_length > 0.0 {
        let columns = period_columns();
        let width = params.period_length / f32(columns);
        let c = i32(floor((p.x - params.period_start) / width));
        return vec2<i32>(((c % columns) + columns) % columns, i32(floor(p.y / params.cell)));
    }
    return vec2<i32>(i32(floor(p.x / params.cell)), i32(floor(p.y / params.cell)));
}

// NeighborGrid::beside.
fn beside(c: vec2<i32>, dx: i32, dy: i32) -> vec2<i32> {
    if params.period_length > 0.0 {
        let columns = period_columns();
        return vec2<i32>((((c.x + dx) % columns) + columns) % columns, c.y + dy);
    }
    return c + vec2<i32>(dx, dy);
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
            let b = bucket_of(beside(c, dx, dy));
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

// sim::scenario::mix.
fn mix(x: u32) -> u32 {
    var h = x;
    h ^= h >> 16u;
    h *= 0x7FEB352Du;
    h ^= h >> 15u;
    h *= 0x846CA68Bu;
    return h ^ (h >> 16u);
}
