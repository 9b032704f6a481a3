//! The simulation step's layout: `shaders/orca.wgsl` and `shaders/step.wgsl` share one set of
//! bindings (`shaders/include/sim_state.wgsl`) and one pipeline layout; here are those
//! bindings, the entry points with what each reads and writes, and the GPU structs.

use bytemuck::{Pod, Zeroable};

use crate::vk::descriptors::{Binding, EntryUses};

pub const AGENTS: Binding = Binding::new(0, "agents");
pub const VERTICES: Binding = Binding::new(1, "vertices");
pub const STARTS: Binding = Binding::new(2, "starts");
pub const FILL: Binding = Binding::new(3, "fill");
pub const ORDER: Binding = Binding::new(4, "order");
pub const NEW_VELOCITIES: Binding = Binding::new(5, "new_velocities");
pub const PROGRESS: Binding = Binding::new(6, "progress");
pub const GROUPS: Binding = Binding::new(7, "groups");
pub const WAYPOINTS: Binding = Binding::new(8, "waypoints");
pub const CONTACT: Binding = Binding::new(9, "contact");
pub const STATUS: Binding = Binding::new(10, "status");
pub const BODIES: Binding = Binding::new(11, "bodies");
pub const BODY_DESIRED: Binding = Binding::new(12, "body_desired");
pub const DISPATCHES: Binding = Binding::new(13, "dispatches");
/// The obstacle edges in cells (`sim::edge_grid`): the cells' starts, their edges, then
/// each edge's first cell.
pub const EDGE_GRID: Binding = Binding::new(14, "edge_grid");
pub const BINDINGS: [Binding; 15] = [
    AGENTS,
    VERTICES,
    STARTS,
    FILL,
    ORDER,
    NEW_VELOCITIES,
    PROGRESS,
    GROUPS,
    WAYPOINTS,
    CONTACT,
    STATUS,
    BODIES,
    BODY_DESIRED,
    DISPATCHES,
    EDGE_GRID,
];

/// `orca.wgsl`: the grid by counting sort, and ORCA's new velocities.
pub const CLEAR_ENTRY: &std::ffi::CStr = c"clear";
pub const COUNT_ENTRY: &std::ffi::CStr = c"count";
pub const SCAN_ENTRY: &std::ffi::CStr = c"scan";
pub const SCATTER_ENTRY: &std::ffi::CStr = c"scatter";
pub const VELOCITIES_ENTRY: &std::ffi::CStr = c"velocities";
/// `step.wgsl`: the rest of the step.
pub const PREFER_ENTRY: &std::ffi::CStr = c"prefer";
pub const ADVANCE_ENTRY: &std::ffi::CStr = c"advance";
pub const CONTACTS_ENTRY: &std::ffi::CStr = c"contacts";
pub const APPLY_ENTRY: &std::ffi::CStr = c"apply";
/// One thread between contact passes: the next pass's dispatch arguments.
pub const GATE_ENTRY: &std::ffi::CStr = c"gate";
pub const GOALS_ENTRY: &std::ffi::CStr = c"goals";
/// With bodies, in place of `advance` (around the walking crowd's step), and after the
/// contact passes.
pub const LEAD_BODIES_ENTRY: &std::ffi::CStr = c"lead_bodies";
pub const FOLLOW_BODIES_ENTRY: &std::ffi::CStr = c"follow_bodies";
pub const PLACE_BODIES_ENTRY: &std::ffi::CStr = c"place_bodies";
pub const WORKGROUP_SIZE: u32 = 64;
/// The one workgroup of `scan`.
pub const SCAN_THREADS: u32 = 256;
pub const CLEAR_USES: EntryUses = EntryUses {
    entry: CLEAR_ENTRY,
    reads: &[],
    writes: &[STARTS, FILL],
};
pub const COUNT_USES: EntryUses = EntryUses {
    entry: COUNT_ENTRY,
    reads: &[AGENTS],
    writes: &[STARTS],
};
pub const SCAN_USES: EntryUses = EntryUses {
    entry: SCAN_ENTRY,
    reads: &[],
    writes: &[STARTS],
};
pub const SCATTER_USES: EntryUses = EntryUses {
    entry: SCATTER_ENTRY,
    reads: &[AGENTS, STARTS],
    writes: &[FILL, ORDER],
};
pub const VELOCITIES_USES: EntryUses = EntryUses {
    entry: VELOCITIES_ENTRY,
    reads: &[AGENTS, VERTICES, STARTS, ORDER, PROGRESS, GROUPS, EDGE_GRID],
    writes: &[NEW_VELOCITIES],
};
pub const PREFER_USES: EntryUses = EntryUses {
    entry: PREFER_ENTRY,
    reads: &[PROGRESS, STATUS],
    writes: &[AGENTS],
};
pub const ADVANCE_USES: EntryUses = EntryUses {
    entry: ADVANCE_ENTRY,
    reads: &[NEW_VELOCITIES, STATUS],
    writes: &[AGENTS, PROGRESS],
};
pub const CONTACTS_USES: EntryUses = EntryUses {
    entry: CONTACTS_ENTRY,
    reads: &[AGENTS, VERTICES, STARTS, ORDER, EDGE_GRID],
    writes: &[CONTACT, STATUS],
};
pub const APPLY_USES: EntryUses = EntryUses {
    entry: APPLY_ENTRY,
    reads: &[CONTACT, STATUS],
    writes: &[AGENTS],
};
pub const GATE_USES: EntryUses = EntryUses {
    entry: GATE_ENTRY,
    reads: &[],
    writes: &[STATUS, DISPATCHES],
};
pub const GOALS_USES: EntryUses = EntryUses {
    entry: GOALS_ENTRY,
    reads: &[VERTICES, GROUPS, WAYPOINTS, CONTACT, EDGE_GRID],
    writes: &[AGENTS, PROGRESS, STATUS],
};
pub const LEAD_BODIES_USES: EntryUses = EntryUses {
    entry: LEAD_BODIES_ENTRY,
    reads: &[AGENTS, NEW_VELOCITIES, STATUS],
    writes: &[PROGRESS, BODY_DESIRED],
};
pub const FOLLOW_BODIES_USES: EntryUses = EntryUses {
    entry: FOLLOW_BODIES_ENTRY,
    reads: &[STATUS, BODIES],
    writes: &[AGENTS],
};
pub const PLACE_BODIES_USES: EntryUses = EntryUses {
    entry: PLACE_BODIES_ENTRY,
    reads: &[AGENTS, STATUS],
    writes: &[BODIES],
};

/// `GpuGroup::kind`.
pub const FINAL_GOAL: u32 = 0;
pub const WAYPOINTS_GOAL: u32 = 1;
pub const WANDER_GOAL: u32 = 2;
pub const HEADING_GOAL: u32 = 3;
/// `GpuProgress::flags`.
pub const DONE: u32 = 1;
pub const REACHED_ANY: u32 = 2;

/// Push constants of the simulation's passes.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct SimParams {
    pub agent_count: u32,
    pub vertex_count: u32,
    /// Buckets of the grid's table, less one.
    pub table_mask: u32,
    pub max_neighbors: u32,
    /// The grid's cell: the neighbour distance for ORCA, the contact reach for contacts.
    pub cell: f32,
    pub time_horizon: f32,
    pub time_horizon_obst: f32,
    pub dt: f32,
    pub margin: f32,
    pub keep_right_cos: f32,
    pub keep_right_sin: f32,
    /// Seconds simulated: before the step for `prefer`, after it for `goals`.
    pub time: f32,
    pub step: u32,
    /// 1 where the scenario's `CrowdModel` is `Pedestrian`.
    pub pedestrian: u32,
    pub sidestep_cos: f32,
    pub sidestep_sin: f32,
    /// The obstacles' grid (`sim::edge_grid::EdgeGrid`): its corner, cell and size, and where
    /// its edges and their first cells start in the `edge_grid` buffer.
    pub grid_x: f32,
    pub grid_z: f32,
    pub grid_cell: f32,
    pub grid_cols: u32,
    pub grid_rows: u32,
    pub grid_edges_at: u32,
    pub grid_firsts_at: u32,
    /// 1 where agents keep right only when meeting someone (`KeepRight::Oncoming`).
    pub keep_right_oncoming: u32,
    /// A periodic corridor's start and length along x (`sim::neighbors::Period`); length 0
    /// where there is none.
    pub period_start: f32,
    pub period_length: f32,
}

/// An agent's progress (`sim::scenario::Progress`) with its speed, arrival distance and group.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuProgress {
    pub goal: [f32; 2],
    pub leg_start: [f32; 2],
    pub last: [f32; 2],
    pub waypoint: u32,
    pub flags: u32,
    pub standing_until: f32,
    pub sidestep_until: f32,
    pub leg_time: f32,
    pub leg_path: f32,
    pub slow_for: f32,
    pub stuck_for: f32,
    pub speed: f32,
    pub arrive: f32,
    pub group: u32,
    pub key: u32,
    pub draws: u32,
    pub legs: u32,
    pub time_ratio_sum: f32,
    pub path_ratio_sum: f32,
    pub collisions: u32,
    pub deepest: f32,
    pub obstacle_hits: u32,
    pub sidestep_side: f32,
    /// `Simulation::steer`'s velocity, where `is_steered` is 1.
    pub steered: [f32; 2],
    pub is_steered: u32,
    pub pad: u32,
}

/// A group's goals (`sim::scenario::Goals`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuGroup {
    pub kind: u32,
    /// Waypoints: the first in the waypoint buffer (two entries each: its middle, and the way
    /// to one end of a portal), and how many.
    pub first: u32,
    pub count: u32,
    pub pad: u32,
    /// Wandering: the region, and the chance and seconds of standing.
    pub min: [f32; 2],
    pub max: [f32; 2],
    pub stand: f32,
    pub pause: f32,
    pub pad2: [u32; 2],
}

/// Agents at their final goal, the step after which all were (0 while some are not), and
/// whether the contact pass running pushed anyone.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuStatus {
    pub done: u32,
    pub finished_step: u32,
    pub pushed: u32,
    pub pad: u32,
}

/// What a contact pass found for one agent: its push, and the step's measures.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuContact {
    pub push: [f32; 2],
    pub collisions: u32,
    pub deepest: f32,
    pub in_obstacle: u32,
    pub pad: u32,
}

/// The next contact pass's dispatches (`VkDispatchIndirectCommand`s): over the agents, over
/// the grid's table, and one workgroup.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct ContactDispatches {
    pub agents: [u32; 3],
    pub table: [u32; 3],
    pub one: [u32; 3],
}

/// An agent as ORCA sees it on the GPU.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuOrcaAgent {
    pub position: [f32; 2],
    pub velocity: [f32; 2],
    pub preferred: [f32; 2],
    pub radius: f32,
    pub max_speed: f32,
}

/// A vertex of an obstacle (`sim::obstacles::ObstacleVertex`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuObstacleVertex {
    pub point: [f32; 2],
    pub unit_dir: [f32; 2],
    pub convex: u32,
    pub next: u32,
    pub prev: u32,
    pub pad: u32,
}
