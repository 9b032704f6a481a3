//! The simulation step on the GPU (`shaders/orca.wgsl`, `shaders/step.wgsl`), in the CPU
//! reference's order (`sim::scenario::Simulation::step`): preferred velocities; the hashed grid
//! by counting sort (clear, count, prefix sum, scatter) and ORCA's new velocities, one thread
//! per agent; positions (or, with bodies, the walking crowd's step towards ORCA's
//! velocities); up to three contact passes, each on a grid of its own; goals, the stuck rule
//! and the metrics. The state stays on the GPU between steps: the host uploads it once,
//! records steps, and reads it back only when asked (metrics, traces, whether all have
//! arrived).
//!
//! One file of about 670 lines: the pass's buffers, the one set they are bound in and the order
//! the step records its dispatches are one thing; the state converted to and from the GPU's
//! structs is in `state.rs`.

use std::cell::Cell;

use ash::vk;
use glam::Vec2;

mod state;

use state::{cpu_progress, gpu_group, gpu_progress, orca_agents, Mirrored, SteeredProgress};

use super::animate::Animation;
use super::layout::simulation::{self as slots, WORKGROUP_SIZE};
use super::layout::{
    ContactDispatches, GpuContact, GpuGroup, GpuObstacleVertex, GpuOrcaAgent, GpuProgress,
    GpuStatus, SimParams,
};
use super::motion::MotionPass;
use super::shaders;
use super::RenderError;
use crate::sim::edge_grid::EdgeGrid;
use crate::sim::neighbors::table_size;
use crate::sim::obstacles;
use crate::sim::scenario::{CrowdModel, KeepRight, Simulation, CONTACT_PASSES, KEEP_RIGHT};
use crate::vk::barrier::Scope;
use crate::vk::buffer::{Buffer, Location};
use crate::vk::descriptors::{EntryUses, StorageSet};
use crate::vk::frame::Idle;
use crate::vk::recorder::{Recorder, Use};
use crate::vk::shader::ComputeEntry;
use crate::vk::{shader, GpuContext, Owned};

/// Steps recorded into one submission by [`SimulationPass::run`].
const STEPS_PER_SUBMIT: usize = 64;

/// Whether a simulation of `agents` agents fits this device: its largest buffer (the
/// agents' progress) within `maxStorageBufferRange`, and the dispatch over the grid's table
/// (the largest) within `maxComputeWorkGroupCount[0]`.
pub fn check_simulation_fits(ctx: &GpuContext, agents: usize) -> Result<(), RenderError> {
    let limits = &ctx.properties.limits;
    let range = u64::from(limits.max_storage_buffer_range);
    let per_agent = std::mem::size_of::<GpuProgress>() as u64;
    let groups = u64::from(limits.max_compute_work_group_count[0]);
    let table_groups = |buckets: u64| (buckets + 1).div_ceil(u64::from(WORKGROUP_SIZE));
    // The largest table whose dispatch fits serves half as many agents.
    let mut table = 64u64;
    while table_groups(2 * table) <= groups {
        table *= 2;
    }
    let max_agents = (range / per_agent).min(table / 2);
    let bytes = agents as u64 * per_agent;
    if bytes > range {
        return Err(RenderError::SimulationTooLarge {
            agents,
            what: "bytes of agent progress",
            needed: bytes,
            limit_name: "maxStorageBufferRange",
            limit: range,
            max_agents,
        });
    }
    let needed = table_groups(table_size(agents) as u64);
    if needed > groups {
        return Err(RenderError::SimulationTooLarge {
            agents,
            what: "workgroups over the grid's buckets (twice the agents, to a power of two)",
            needed,
            limit_name: "maxComputeWorkGroupCount[0]",
            limit: groups,
            max_agents,
        });
    }
    Ok(())
}

pub struct SimulationPass {
    /// clear, count, scan, scatter (orca.wgsl).
    grid: [ComputeEntry; 4],
    velocities: ComputeEntry,
    /// prefer, advance, contacts, apply, goals, lead_bodies, follow_bodies, place_bodies,
    /// gate (step.wgsl).
    step: [ComputeEntry; 9],
    pipeline_layout: Owned<vk::PipelineLayout>,
    descriptors: StorageSet,
    agents: Mirrored,
    progress: Mirrored,
    status: Mirrored,
    new_velocities: Mirrored,
    _fixed: [Buffer; 4],
    _scratch: [Buffer; 4],
    /// The gated contact passes' dispatch arguments.
    dispatches: Buffer,
    /// Unused entries for the bodies' bindings when there are no bodies.
    _no_bodies: Option<[Buffer; 2]>,
    params: SimParams,
    /// The contact passes' grid cell (`Simulation::contact_reach`).
    contact_cell: f32,
    /// Seconds and steps simulated, kept as the CPU keeps them (f32 sums of dt), and as they
    /// were at the upload.
    time: Cell<f32>,
    steps: Cell<usize>,
    uploaded: Cell<(f32, usize)>,
}

/// Which of the step's passes (`SimulationPass::step`).
#[derive(Clone, Copy)]
enum Step {
    Prefer = 0,
    Advance = 1,
    Contacts = 2,
    Apply = 3,
    Goals = 4,
    LeadBodies = 5,
    FollowBodies = 6,
    PlaceBodies = 7,
    Gate = 8,
}

/// What a dispatch runs over.
#[derive(Clone, Copy)]
enum Size {
    Agents,
    /// The grid's table of buckets (and one more).
    Table,
    /// One workgroup.
    One,
}

impl SimulationPass {
    /// Buffers for `sim`'s agents, goals and obstacles, the pipelines, and `sim`'s state
    /// uploaded. With `bodies` (the walking crowd of `sim`'s bodies), every step steps them
    /// too: give the same pass to [`SimulationPass::run`].
    pub fn new(
        ctx: &GpuContext,
        sim: &Simulation,
        bodies: Option<&MotionPass>,
    ) -> Result<SimulationPass, RenderError> {
        let n = sim.len();
        check_simulation_fits(ctx, n)?;
        let table = table_size(n);
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let vertices: Vec<GpuObstacleVertex> = sim
            .obstacles
            .vertices
            .iter()
            .map(|v| GpuObstacleVertex {
                point: v.point.to_array(),
                unit_dir: v.unit_dir.to_array(),
                convex: v.convex as u32,
                next: v.next as u32,
                prev: v.prev as u32,
                pad: 0,
            })
            .collect();
        // The CPU's grid where it has one; otherwise one cell holding every edge, which walks
        // them all in order as the CPU's scan does.
        let edges = sim.obstacles.edges();
        let edge_grid = if edges.len() > obstacles::SCAN_EDGES {
            EdgeGrid::build(&edges)
        } else {
            EdgeGrid::with_side(&edges, 1)
        };
        let grid_edges_at = edge_grid.starts.len();
        let grid_firsts_at = grid_edges_at + edge_grid.edges.len();
        let grid_table: Vec<u32> = [&edge_grid.starts, &edge_grid.edges, &edge_grid.firsts]
            .into_iter()
            .flatten()
            .copied()
            .collect();
        let (goals, _) = sim.goals();
        let mut waypoints: Vec<[f32; 2]> = Vec::new();
        let groups: Vec<GpuGroup> = goals.iter().map(|g| gpu_group(g, &mut waypoints)).collect();
        // A storage buffer holds something: one unused entry where there is nothing.
        let fixed = [
            with_data_or_one(ctx, "obstacle vertices", &vertices)?,
            with_data_or_one(ctx, "scenario groups", &groups)?,
            with_data_or_one(ctx, "scenario waypoints", &waypoints)?,
            with_data_or_one(ctx, "obstacle edge grid", &grid_table)?,
        ];
        let scratch_buffer = |label: &str, bytes: usize| {
            Buffer::new(ctx, label, bytes as u64, storage, Location::Device)
        };
        let scratch = [
            scratch_buffer("grid starts", 4 * (table + 1))?,
            scratch_buffer("grid fill", 4 * table)?,
            scratch_buffer("grid order", 4 * n)?,
            scratch_buffer("contact passes", n * std::mem::size_of::<GpuContact>())?,
        ];
        let dispatches = Buffer::new(
            ctx,
            "contact pass dispatches",
            std::mem::size_of::<ContactDispatches>() as u64,
            storage | vk::BufferUsageFlags::INDIRECT_BUFFER,
            Location::Device,
        )?;
        let agents = Mirrored::new(ctx, "orca agents", n * std::mem::size_of::<GpuOrcaAgent>())?;
        let progress = Mirrored::new(
            ctx,
            "agent progress",
            n * std::mem::size_of::<GpuProgress>(),
        )?;
        let status = Mirrored::new(ctx, "simulation status", std::mem::size_of::<GpuStatus>())?;
        let new_velocities = Mirrored::new(ctx, "new velocities", 8 * n)?;
        let no_bodies = match bodies {
            Some(_) => None,
            None => Some([
                scratch_buffer("no motion states", 64)?,
                scratch_buffer("no desired velocities", 8)?,
            ]),
        };
        let (states, desired) = match (bodies, &no_bodies) {
            (Some(b), _) => b.states_and_desired(),
            (None, Some([s, d])) => (s, d),
            (None, None) => unreachable!("placeholders are made where there are no bodies"),
        };
        let [vertex_buffer, group_buffer, waypoint_buffer, grid_buffer] = &fixed;
        let [starts, fill, order, contacts] = &scratch;
        let bound = [
            (slots::AGENTS, &agents.device),
            (slots::VERTICES, vertex_buffer),
            (slots::STARTS, starts),
            (slots::FILL, fill),
            (slots::ORDER, order),
            (slots::NEW_VELOCITIES, &new_velocities.device),
            (slots::PROGRESS, &progress.device),
            (slots::GROUPS, group_buffer),
            (slots::WAYPOINTS, waypoint_buffer),
            (slots::CONTACT, contacts),
            (slots::STATUS, &status.device),
            (slots::BODIES, states),
            (slots::BODY_DESIRED, desired),
            (slots::DISPATCHES, &dispatches),
            (slots::EDGE_GRID, grid_buffer),
        ];
        let descriptors =
            StorageSet::new(ctx, "simulation", vk::ShaderStageFlags::COMPUTE, &bound)?;
        let pipeline_layout = descriptors.pipeline_layout(
            ctx,
            "simulation",
            vk::ShaderStageFlags::COMPUTE,
            std::mem::size_of::<SimParams>(),
        )?;
        let orca = shader::create_module(ctx, "orca.wgsl", shaders::ORCA_SPV)?;
        let step = shader::create_module(ctx, "step.wgsl", shaders::STEP_SPV)?;
        let pipeline = |module: vk::ShaderModule, uses: &EntryUses| {
            let label = format!("simulation {} pipeline", uses.entry.to_string_lossy());
            ComputeEntry::new(ctx, module, *pipeline_layout, &descriptors, uses, &label)
        };
        let grid = [
            pipeline(*orca, &slots::CLEAR_USES)?,
            pipeline(*orca, &slots::COUNT_USES)?,
            pipeline(*orca, &slots::SCAN_USES)?,
            pipeline(*orca, &slots::SCATTER_USES)?,
        ];
        let velocities = pipeline(*orca, &slots::VELOCITIES_USES)?;
        let step = [
            pipeline(*step, &slots::PREFER_USES)?,
            pipeline(*step, &slots::ADVANCE_USES)?,
            pipeline(*step, &slots::CONTACTS_USES)?,
            pipeline(*step, &slots::APPLY_USES)?,
            pipeline(*step, &slots::GOALS_USES)?,
            pipeline(*step, &slots::LEAD_BODIES_USES)?,
            pipeline(*step, &slots::FOLLOW_BODIES_USES)?,
            pipeline(*step, &slots::PLACE_BODIES_USES)?,
            pipeline(*step, &slots::GATE_USES)?,
        ];
        let avoidance = sim.avoidance();
        // The turns as the CPU applies them: Vec2::from_angle(-KEEP_RIGHT) and the sidestep's.
        let keep_right = Vec2::from_angle(-KEEP_RIGHT);
        let sidestep = Simulation::sidestep_turn();
        let pass = SimulationPass {
            grid,
            velocities,
            step,
            pipeline_layout,
            descriptors,
            agents,
            progress,
            status,
            new_velocities,
            _fixed: fixed,
            _scratch: scratch,
            dispatches,
            _no_bodies: no_bodies,
            params: SimParams {
                agent_count: n as u32,
                vertex_count: vertices.len() as u32,
                table_mask: table as u32 - 1,
                max_neighbors: avoidance.max_neighbors as u32,
                cell: avoidance.neighbor_dist,
                time_horizon: avoidance.time_horizon,
                time_horizon_obst: avoidance.time_horizon_obst,
                dt: sim.dt(),
                margin: avoidance.margin,
                keep_right_cos: keep_right.x,
                keep_right_sin: -keep_right.y,
                time: 0.0,
                step: 0,
                pedestrian: u32::from(avoidance.model == CrowdModel::Pedestrian),
                sidestep_cos: sidestep.x,
                sidestep_sin: sidestep.y,
                grid_x: edge_grid.origin.x,
                grid_z: edge_grid.origin.y,
                grid_cell: edge_grid.cell,
                grid_cols: edge_grid.cols as u32,
                grid_rows: edge_grid.rows as u32,
                grid_edges_at: grid_edges_at as u32,
                grid_firsts_at: grid_firsts_at as u32,
                keep_right_oncoming: u32::from(avoidance.keep_right == KeepRight::Oncoming),
                period_start: sim.period().map_or(0.0, |p| p.start),
                period_length: sim.period().map_or(0.0, |p| p.length),
            },
            contact_cell: sim.contact_reach(),
            time: Cell::new(sim.time),
            steps: Cell::new(sim.steps),
            uploaded: Cell::new((sim.time, sim.steps)),
        };
        pass.upload(ctx, sim)?;
        Ok(pass)
    }

    /// Replaces the GPU's state with `sim`'s: agents, progress, time and steps.
    fn upload(&self, ctx: &GpuContext, sim: &Simulation) -> Result<(), RenderError> {
        self.time.set(sim.time);
        self.steps.set(sim.steps);
        self.uploaded.set((sim.time, sim.steps));
        let agents = orca_agents(sim);
        self.agents.host.write(0, bytemuck::cast_slice(&agents));
        let (_, group_of) = sim.goals();
        let progress: Vec<GpuProgress> = (0..sim.len())
            .map(|i| {
                gpu_progress(
                    &sim.progress()[i],
                    sim.speeds[i],
                    sim.arrive()[i],
                    group_of[i],
                    sim.steered(i),
                )
            })
            .collect();
        self.progress.host.write(0, bytemuck::cast_slice(&progress));
        let done = sim.progress().iter().filter(|p| p.done).count() as u32;
        let status = GpuStatus {
            done,
            finished_step: if sim.finished() {
                sim.steps as u32 + 1
            } else {
                0
            },
            pushed: 0,
            pad: 0,
        };
        self.status.host.write(0, bytemuck::bytes_of(&status));
        Ok(ctx.submit_and_wait(|cmd| {
            let mut rec = Recorder::new(ctx, cmd);
            self.agents.record_upload(&mut rec);
            self.progress.record_upload(&mut rec);
            self.status.record_upload(&mut rec);
        })?)
    }

    /// Records a dispatch of `entry` over `size`, the number of workgroups given now or,
    /// `gated`, by the last `gate` (none when the contact pass before pushed nobody).
    fn dispatch(
        &self,
        rec: &mut Recorder,
        entry: &ComputeEntry,
        params: &SimParams,
        size: Size,
        gated: bool,
    ) {
        let dispatch = shader::Dispatch {
            pipeline: *entry.pipeline,
            layout: *self.pipeline_layout,
            set: self.descriptors.set,
            push: bytemuck::bytes_of(params),
        };
        if gated {
            let offset = match size {
                Size::Agents => std::mem::offset_of!(ContactDispatches, agents),
                Size::Table => std::mem::offset_of!(ContactDispatches, table),
                Size::One => std::mem::offset_of!(ContactDispatches, one),
            };
            let args = *self.dispatches.buffer;
            rec.dispatch_indirect(&entry.uses, &dispatch, args, offset as u64);
        } else {
            let groups = match size {
                Size::Agents => params.agent_count.div_ceil(WORKGROUP_SIZE),
                Size::Table => (params.table_mask + 2).div_ceil(WORKGROUP_SIZE),
                Size::One => 1,
            };
            rec.dispatch(&entry.uses, &dispatch, groups);
        }
    }

    /// Records the grid over the agents' current positions with cells of `params.cell`.
    fn record_grid(&self, rec: &mut Recorder, params: &SimParams, gated: bool) {
        let [clear, count, scan, scatter] = &self.grid;
        self.dispatch(rec, clear, params, Size::Table, gated);
        self.dispatch(rec, count, params, Size::Agents, gated);
        self.dispatch(rec, scan, params, Size::One, gated);
        self.dispatch(rec, scatter, params, Size::Agents, gated);
    }

    fn record_orca(&self, rec: &mut Recorder, params: &SimParams) {
        self.record_grid(rec, params, false);
        self.dispatch(rec, &self.velocities, params, Size::Agents, false);
    }

    /// Records one whole step from `time` (seconds) at step number `step`.
    fn record_step(&self, rec: &mut Recorder, step: usize, time: f32, bodies: Option<&MotionPass>) {
        let params = SimParams {
            time,
            step: step as u32,
            ..self.params
        };
        let pass = |rec: &mut Recorder, which: Step, params: &SimParams, gated: bool| {
            let size = match which {
                Step::Gate => Size::One,
                _ => Size::Agents,
            };
            self.dispatch(rec, &self.step[which as usize], params, size, gated);
        };
        pass(rec, Step::Prefer, &params, false);
        self.record_orca(rec, &params);
        match bodies {
            Some(walking) => {
                pass(rec, Step::LeadBodies, &params, false);
                walking.record_step(rec);
                pass(rec, Step::FollowBodies, &params, false);
            }
            None => pass(rec, Step::Advance, &params, false),
        }
        // Contact passes as the CPU's: the first always; each further one, after the push of
        // the one before, only if that one pushed someone (`gate`), so that the last to run
        // measured a state that needs no more pushing, or the last allowed.
        let contact = SimParams {
            cell: self.contact_cell,
            ..params
        };
        self.record_grid(rec, &contact, false);
        pass(rec, Step::Contacts, &contact, false);
        for _ in 0..CONTACT_PASSES {
            pass(rec, Step::Gate, &contact, false);
            pass(rec, Step::Apply, &contact, true);
            self.record_grid(rec, &contact, true);
            pass(rec, Step::Contacts, &contact, true);
        }
        if bodies.is_some() {
            pass(rec, Step::PlaceBodies, &params, false);
        }
        let after = SimParams {
            time: time + self.params.dt,
            ..params
        };
        pass(rec, Step::Goals, &after, false);
    }

    /// Records `count` steps from where the last recorded left off (with the walking crowd
    /// of `bodies`, as given to [`SimulationPass::new`]).
    fn record_steps(&self, rec: &mut Recorder, count: usize, bodies: Option<&MotionPass>) {
        let (start, mut time) = (self.steps.get(), self.time.get());
        for k in 0..count {
            self.record_step(rec, start + k, time, bodies);
            time += self.params.dt;
        }
        self.steps.set(start + count);
        self.time.set(time);
    }

    /// Runs `steps` steps on the GPU, a submission per [`STEPS_PER_SUBMIT`], and waits. Once
    /// every agent has arrived, further steps change nothing and are not counted.
    pub fn run(
        &self,
        ctx: &GpuContext,
        steps: usize,
        bodies: Option<&MotionPass>,
    ) -> Result<(), RenderError> {
        let mut left = steps;
        while left > 0 {
            let count = left.min(STEPS_PER_SUBMIT);
            ctx.submit_and_wait(|cmd| {
                self.record_steps(&mut Recorder::new(ctx, cmd), count, bodies)
            })?;
            left -= count;
        }
        Ok(())
    }

    /// Steps recorded so far (ending where every agent arrived, once
    /// [`SimulationPass::finished`] has seen it).
    pub fn steps(&self) -> usize {
        self.steps.get()
    }

    /// Agent `i` prefers `velocity` from the next step on, whatever its goals (`None`: its
    /// goals again), as `Simulation::steer` on the CPU; waits. No step may be in flight.
    pub fn steer(
        &self,
        ctx: &GpuContext,
        _idle: &Idle,
        i: usize,
        velocity: Option<Vec2>,
    ) -> Result<(), RenderError> {
        let steering = SteeredProgress {
            steered: velocity.unwrap_or_default().to_array(),
            is_steered: u32::from(velocity.is_some()),
        };
        let offset =
            i * std::mem::size_of::<GpuProgress>() + std::mem::offset_of!(GpuProgress, steered);
        let progress = *self.progress.device.buffer;
        Ok(ctx.submit_and_wait(|cmd| {
            let mut rec = Recorder::new(ctx, cmd);
            rec.pass(&[Use::write(progress, Scope::TRANSFER_WRITE)], |cmd| {
                // SAFETY: `cmd` is recording outside rendering; the buffer has TRANSFER_DST
                // usage and the 12 bytes lie inside agent `i`'s progress, at a multiple of 4.
                unsafe {
                    ctx.device.cmd_update_buffer(
                        cmd,
                        progress,
                        offset as u64,
                        bytemuck::bytes_of(&steering),
                    )
                };
            });
        })?)
    }

    /// Whether every agent is at its final goal (a read of eight bytes); the steps counted
    /// then end where they arrived.
    pub fn finished(&self, ctx: &GpuContext) -> Result<bool, RenderError> {
        let status: GpuStatus = ctx
            .submit_and_wait(|cmd| self.status.record_read_back(&mut Recorder::new(ctx, cmd)))
            .map(|()| bytemuck::pod_read_unaligned(self.status.host.read()))?;
        if status.finished_step == 0 {
            return Ok(false);
        }
        let steps = status.finished_step as usize - 1;
        if steps < self.steps.get() {
            // The time summed as the CPU sums it, from the upload to that step.
            let (time, from) = self.uploaded.get();
            let dt = self.params.dt;
            self.time.set((from..steps).fold(time, |t, _| t + dt));
            self.steps.set(steps);
        }
        Ok(true)
    }

    /// Reads the GPU's state back into `sim`: positions, velocities, progress, time and steps,
    /// and with `bodies` the bodies' motion states.
    pub fn download(
        &self,
        ctx: &GpuContext,
        sim: &mut Simulation,
        bodies: Option<&MotionPass>,
    ) -> Result<(), RenderError> {
        ctx.submit_and_wait(|cmd| {
            let mut rec = Recorder::new(ctx, cmd);
            self.agents.record_read_back(&mut rec);
            self.progress.record_read_back(&mut rec);
        })?;
        let agents: &[GpuOrcaAgent] = bytemuck::cast_slice(self.agents.host.read());
        for (i, a) in agents.iter().enumerate() {
            sim.positions[i] = Vec2::from(a.position);
            sim.velocities[i] = Vec2::from(a.velocity);
            sim.preferred[i] = Vec2::from(a.preferred);
        }
        let progress: &[GpuProgress] = bytemuck::cast_slice(self.progress.host.read());
        for (p, g) in sim.progress_mut().iter_mut().zip(progress) {
            *p = cpu_progress(g);
        }
        sim.time = self.time.get();
        sim.steps = self.steps.get();
        if let (Some(walking), Some(walkers)) = (bodies, sim.bodies_mut()) {
            for (i, s) in walking.read_states(ctx)?.iter().enumerate() {
                *walkers.state_mut(i) = s.to_state();
            }
        }
        Ok(())
    }

    /// ORCA's new velocity of every agent of `sim` in its current state (positions,
    /// velocities, preferred velocities: call `Simulation::prefer` first), and waits. The
    /// agents uploaded replace the GPU's.
    pub fn new_velocities(
        &self,
        ctx: &GpuContext,
        sim: &Simulation,
    ) -> Result<Vec<Vec2>, RenderError> {
        let agents = orca_agents(sim);
        self.agents.host.write(0, bytemuck::cast_slice(&agents));
        ctx.submit_and_wait(|cmd| {
            let mut rec = Recorder::new(ctx, cmd);
            self.agents.record_upload(&mut rec);
            self.record_orca(&mut rec, &self.params);
            self.new_velocities.record_read_back(&mut rec);
        })?;
        let raw: &[[f32; 2]] = bytemuck::cast_slice(self.new_velocities.host.read());
        Ok(raw.iter().map(|v| Vec2::from(*v)).collect())
    }
}

/// A scenario with bodies stepped and posed on the GPU, frame by frame: the steps up to the
/// frame's time, then the bodies' poses.
pub struct SimulatedCrowd {
    pub simulation: SimulationPass,
    pub bodies: MotionPass,
}

impl SimulatedCrowd {
    pub fn new(ctx: &GpuContext, sim: &Simulation) -> Result<SimulatedCrowd, RenderError> {
        let walkers = sim
            .bodies()
            .expect("a simulated crowd is given bodies (Simulation::with_bodies) first");
        let bodies = MotionPass::new(ctx, walkers, false)?;
        let simulation = SimulationPass::new(ctx, sim, Some(&bodies))?;
        Ok(SimulatedCrowd { simulation, bodies })
    }
}

impl Animation for SimulatedCrowd {
    fn output(&self) -> &Buffer {
        self.bodies.output()
    }

    /// The steps that bring the scenario up to time `t` (none when paused), then the poses.
    fn record(&self, rec: &mut Recorder, t: f32, slot: usize) {
        let dt = self.simulation.params.dt;
        let target = (f64::from(t.max(0.0)) / f64::from(dt)).round() as usize;
        let due = target.saturating_sub(self.simulation.steps());
        self.bodies.record_frame(rec, slot, |rec| {
            self.simulation.record_steps(rec, due, Some(&self.bodies))
        });
    }

    fn compute_ns(&self, ctx: &GpuContext, slot: usize) -> Result<Option<f64>, RenderError> {
        self.bodies.compute_ns(ctx, slot)
    }
}

fn with_data_or_one<T: bytemuck::Pod>(
    ctx: &GpuContext,
    label: &str,
    data: &[T],
) -> Result<Buffer, RenderError> {
    let placeholder = [T::zeroed()];
    let data = if data.is_empty() {
        &placeholder[..]
    } else {
        data
    };
    Ok(Buffer::with_data(
        ctx,
        label,
        vk::BufferUsageFlags::STORAGE_BUFFER,
        data,
    )?)
}
