//! The scenario's state as the GPU holds it: the agents, groups and progress converted to
//! and from their GPU structs, and the buffers the host fills and reads back.

use ash::vk;
use bytemuck::Zeroable;
use glam::Vec2;

use crate::render::layout::simulation as slots;
use crate::render::layout::{GpuGroup, GpuOrcaAgent, GpuProgress};
use crate::render::RenderError;
use crate::sim::scenario::{Draws, Goals, Progress, Simulation};
use crate::vk::buffer::{Buffer, Location};
use crate::vk::recorder::Recorder;
use crate::vk::GpuContext;

/// The part of [`GpuProgress`] that steering by hand writes.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct SteeredProgress {
    pub(super) steered: [f32; 2],
    pub(super) is_steered: u32,
}

/// A buffer on the GPU and the host buffer that fills it and reads it back.
pub(super) struct Mirrored {
    pub(super) device: Buffer,
    pub(super) host: Buffer,
}

impl Mirrored {
    pub(super) fn new(
        ctx: &GpuContext,
        label: &str,
        bytes: usize,
    ) -> Result<Mirrored, RenderError> {
        let usage = vk::BufferUsageFlags::TRANSFER_SRC | vk::BufferUsageFlags::TRANSFER_DST;
        Ok(Mirrored {
            device: Buffer::new(
                ctx,
                label,
                bytes as u64,
                vk::BufferUsageFlags::STORAGE_BUFFER | usage,
                Location::Device,
            )?,
            host: Buffer::new(
                ctx,
                &format!("{label} transfer"),
                bytes as u64,
                usage,
                Location::Host,
            )?,
        })
    }

    /// Records the copy of the host buffer (already written) to the GPU's, after the uses of
    /// it recorded before.
    pub(super) fn record_upload(&self, rec: &mut Recorder) {
        let region = vk::BufferCopy::default().size(self.device.size);
        rec.copy(&self.host, &self.device, region);
    }

    /// Records the copy of the GPU's buffer to the host's, readable once the submission is
    /// done.
    pub(super) fn record_read_back(&self, rec: &mut Recorder) {
        rec.read_back(&self.device, &self.host);
    }
}

pub(super) fn orca_agents(sim: &Simulation) -> Vec<GpuOrcaAgent> {
    (0..sim.len())
        .map(|i| GpuOrcaAgent {
            position: sim.positions[i].to_array(),
            velocity: sim.velocities[i].to_array(),
            preferred: sim.preferred[i].to_array(),
            radius: sim.radii[i],
            max_speed: sim.max_speeds[i],
        })
        .collect()
}

pub(super) fn gpu_group(goals: &Goals, waypoints: &mut Vec<[f32; 2]>) -> GpuGroup {
    let mut group = GpuGroup::zeroed();
    match goals {
        Goals::Antipode { .. } | Goals::Point(_) | Goals::Shift(_) => {
            group.kind = slots::FINAL_GOAL;
        }
        Goals::Waypoints(points) => {
            group.kind = slots::WAYPOINTS_GOAL;
            group.first = (waypoints.len() / 2) as u32;
            group.count = points.len() as u32;
            // Each as its middle and the way from there to one end.
            for w in points {
                waypoints.extend([w.at.to_array(), w.across.to_array()]);
            }
        }
        Goals::Heading(direction) => {
            group.kind = slots::HEADING_GOAL;
            group.min = direction.to_array();
        }
        Goals::Wander {
            min,
            max,
            stand,
            pause,
        } => {
            group.kind = slots::WANDER_GOAL;
            group.min = min.to_array();
            group.max = max.to_array();
            group.stand = *stand;
            group.pause = *pause;
        }
    }
    group
}

pub(super) fn gpu_progress(
    p: &Progress,
    speed: f32,
    arrive: f32,
    group: usize,
    steered: Option<Vec2>,
) -> GpuProgress {
    GpuProgress {
        goal: p.goal.to_array(),
        leg_start: p.leg_start.to_array(),
        last: [0.0; 2],
        waypoint: p.waypoint,
        flags: (u32::from(p.done) * slots::DONE) | (u32::from(p.reached_any) * slots::REACHED_ANY),
        standing_until: p.standing_until,
        sidestep_until: p.sidestep_until,
        leg_time: p.leg_time,
        leg_path: p.leg_path,
        slow_for: p.slow_for,
        stuck_for: p.stuck_for,
        speed,
        arrive,
        group: group as u32,
        key: p.draws.key,
        draws: p.draws.count,
        legs: p.legs,
        time_ratio_sum: p.time_ratio_sum,
        path_ratio_sum: p.path_ratio_sum,
        collisions: p.collisions,
        deepest: p.deepest,
        obstacle_hits: p.obstacle_hits,
        sidestep_side: p.sidestep_side,
        steered: steered.unwrap_or_default().to_array(),
        is_steered: u32::from(steered.is_some()),
        pad: 0,
    }
}

pub(super) fn cpu_progress(g: &GpuProgress) -> Progress {
    Progress {
        goal: Vec2::from(g.goal),
        waypoint: g.waypoint,
        done: g.flags & slots::DONE != 0,
        reached_any: g.flags & slots::REACHED_ANY != 0,
        standing_until: g.standing_until,
        leg_start: Vec2::from(g.leg_start),
        leg_time: g.leg_time,
        leg_path: g.leg_path,
        slow_for: g.slow_for,
        stuck_for: g.stuck_for,
        sidestep_until: g.sidestep_until,
        sidestep_side: g.sidestep_side,
        draws: Draws {
            key: g.key,
            count: g.draws,
        },
        legs: g.legs,
        time_ratio_sum: g.time_ratio_sum,
        path_ratio_sum: g.path_ratio_sum,
        collisions: g.collisions,
        deepest: g.deepest,
        obstacle_hits: g.obstacle_hits,
    }
}
