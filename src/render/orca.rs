//! ORCA's new velocities on the GPU (`shaders/orca.wgsl`): the hashed grid built by counting
//! sort (clear, count, prefix sum, scatter), then one thread per agent for its neighbours,
//! half-planes and linear programs, from the same state the CPU reference
//! (`Simulation::new_velocities`) starts from.

use ash::vk;
use bytemuck::Zeroable;
use glam::Vec2;

use super::layout::orca::{self as slots, WORKGROUP_SIZE};
use super::layout::{GpuObstacleVertex, GpuOrcaAgent, OrcaParams};
use super::shaders;
use crate::sim::scenario::{Simulation, KEEP_RIGHT};
use crate::vk::barrier::{self, Scope};
use crate::vk::buffer::{Buffer, Location};
use crate::vk::descriptors::StorageSet;
use crate::vk::{shader, GpuContext, GpuError, Owned};

pub struct OrcaPass {
    pipelines: [Owned<vk::Pipeline>; 5],
    pipeline_layout: Owned<vk::PipelineLayout>,
    descriptors: StorageSet,
    agents: Buffer,
    _vertices: Buffer,
    _grid: [Buffer; 3],
    velocities: Buffer,
    readback: Buffer,
    params: OrcaParams,
}

impl OrcaPass {
    /// Buffers for `sim`'s agents and obstacles, and the pipelines.
    pub fn new(ctx: &GpuContext, sim: &Simulation) -> Result<OrcaPass, GpuError> {
        let n = sim.len();
        let table = (2 * n).next_power_of_two().max(64);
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
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let agents = Buffer::new(
            ctx,
            "orca agents",
            (n * std::mem::size_of::<GpuOrcaAgent>()) as u64,
            storage,
            Location::Host,
        )?;
        // A storage buffer holds something: one unused vertex when there are no obstacles.
        let placeholder = [GpuObstacleVertex::zeroed()];
        let vertex_data = if vertices.is_empty() {
            &placeholder[..]
        } else {
            &vertices
        };
        let vertex_buffer = Buffer::with_data(ctx, "obstacle vertices", storage, vertex_data)?;
        let device_buffer = |label: &str, bytes: usize, usage: vk::BufferUsageFlags| {
            Buffer::new(ctx, label, bytes as u64, storage | usage, Location::Device)
        };
        let grid = [
            device_buffer(
                "grid starts",
                4 * (table + 1),
                vk::BufferUsageFlags::empty(),
            )?,
            device_buffer("grid fill", 4 * table, vk::BufferUsageFlags::empty())?,
            device_buffer("grid order", 4 * n, vk::BufferUsageFlags::empty())?,
        ];
        let velocities =
            device_buffer("new velocities", 8 * n, vk::BufferUsageFlags::TRANSFER_SRC)?;
        let readback = Buffer::new(
            ctx,
            "new velocities readback",
            (8 * n) as u64,
            vk::BufferUsageFlags::TRANSFER_DST,
            Location::Host,
        )?;
        let [starts, fill, order] = &grid;
        let bound = [
            (slots::AGENTS, &agents),
            (slots::VERTICES, &vertex_buffer),
            (slots::STARTS, starts),
            (slots::FILL, fill),
            (slots::ORDER, order),
            (slots::NEW_VELOCITIES, &velocities),
        ];
        let descriptors = StorageSet::new(ctx, "orca", vk::ShaderStageFlags::COMPUTE, &bound)?;
        let pipeline_layout = descriptors.pipeline_layout(
            ctx,
            "orca",
            vk::ShaderStageFlags::COMPUTE,
            std::mem::size_of::<OrcaParams>(),
        )?;
        let module = shader::create_module(ctx, "orca.wgsl", shaders::ORCA_SPV)?;
        let pipeline = |entry: &std::ffi::CStr| {
            let label = format!("orca {} pipeline", entry.to_string_lossy());
            shader::compute_pipeline(ctx, *module, *pipeline_layout, entry, &label)
        };
        let pipelines = [
            pipeline(slots::CLEAR_ENTRY)?,
            pipeline(slots::COUNT_ENTRY)?,
            pipeline(slots::SCAN_ENTRY)?,
            pipeline(slots::SCATTER_ENTRY)?,
            pipeline(slots::VELOCITIES_ENTRY)?,
        ];
        let avoidance = sim.avoidance();
        // The keep-right turn as the CPU applies it: Vec2::from_angle(-KEEP_RIGHT).
        let turn = Vec2::from_angle(-KEEP_RIGHT);
        Ok(OrcaPass {
            pipelines,
            pipeline_layout,
            descriptors,
            agents,
            _vertices: vertex_buffer,
            _grid: grid,
            velocities,
            readback,
            params: OrcaParams {
                agent_count: n as u32,
                vertex_count: vertices.len() as u32,
                table_mask: table as u32 - 1,
                max_neighbors: avoidance.max_neighbors as u32,
                cell: avoidance.neighbor_dist,
                time_horizon: avoidance.time_horizon,
                time_horizon_obst: avoidance.time_horizon_obst,
                dt: sim.dt(),
                margin: avoidance.margin,
                keep_right_cos: turn.x,
                keep_right_sin: -turn.y,
                pad: 0,
            },
        })
    }

    fn dispatch(&self, ctx: &GpuContext, cmd: vk::CommandBuffer, pass: usize, groups: u32) {
        shader::Dispatch {
            pipeline: *self.pipelines[pass],
            layout: *self.pipeline_layout,
            set: self.descriptors.set,
            push: bytemuck::bytes_of(&self.params),
        }
        .record(ctx, cmd, groups);
    }

    /// ORCA's new velocity of every agent of `sim` in its current state (positions,
    /// velocities, preferred velocities: call `Simulation::prefer` first), and waits. No
    /// earlier call may be in flight (each waits).
    pub fn new_velocities(
        &self,
        ctx: &GpuContext,
        sim: &Simulation,
    ) -> Result<Vec<Vec2>, GpuError> {
        let agents: Vec<GpuOrcaAgent> = (0..sim.len())
            .map(|i| GpuOrcaAgent {
                position: sim.positions[i].to_array(),
                velocity: sim.velocities[i].to_array(),
                preferred: sim.preferred[i].to_array(),
                radius: sim.radii[i],
                max_speed: sim.max_speeds[i],
            })
            .collect();
        self.agents.write(0, bytemuck::cast_slice(&agents));
        let agent_groups = self.params.agent_count.div_ceil(WORKGROUP_SIZE);
        let table_groups = (self.params.table_mask + 2).div_ceil(WORKGROUP_SIZE);
        ctx.submit_and_wait(|cmd| {
            let between = |cmd| {
                barrier::memory(
                    ctx,
                    cmd,
                    Scope::COMPUTE_READ_WRITE,
                    Scope::COMPUTE_READ_WRITE,
                )
            };
            self.dispatch(ctx, cmd, 0, table_groups);
            between(cmd);
            self.dispatch(ctx, cmd, 1, agent_groups);
            between(cmd);
            self.dispatch(ctx, cmd, 2, 1);
            between(cmd);
            self.dispatch(ctx, cmd, 3, agent_groups);
            between(cmd);
            self.dispatch(ctx, cmd, 4, agent_groups);
            self.velocities.record_read_back(ctx, cmd, &self.readback);
        })?;
        let raw: &[[f32; 2]] = bytemuck::cast_slice(self.readback.read());
        Ok(raw.iter().map(|v| Vec2::from(*v)).collect())
    }
}
