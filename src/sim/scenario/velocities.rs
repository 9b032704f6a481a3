//! ORCA's new velocity of each agent, with the rules around it: keep right against oncoming
//! neighbours, pedestrians slowed by the density ahead, and queueing at doors (`velocities` in
//! `shaders/orca.wgsl`).

use glam::Vec2;
use rayon::prelude::*;

use crate::sim::neighbors::offset;
use crate::sim::orca::{OrcaAgent, OrcaScratch};
use crate::sim::{density, orca};

use super::step::PARALLEL_AGENTS;
use super::turns::{held_to_its_way, personal_space, Turn};
use super::{CrowdModel, KeepRight, Simulation};

/// One agent's scratch space in the avoidance step: its neighbours, its facing obstacle edges
/// (by index and as points), and ORCA's lines.
#[derive(Default)]
pub(super) struct AgentScratch {
    pub(super) neighbours: Vec<(f32, u32)>,
    pub(super) edges: Vec<(f32, usize)>,
    pub(super) edge_points: Vec<(Vec2, Vec2)>,
    pub(super) orca: OrcaScratch,
}

/// How far to the right of the way to its goal an agent prefers to walk, radians, when it
/// meets someone.
pub const KEEP_RIGHT: f32 = 0.05;

/// A neighbour ahead coming against an agent's way faster than this (m/s) is met.
pub const ONCOMING: f32 = 0.1;

impl Simulation {
    /// ORCA's new velocity for every agent from the current positions and velocities, on
    /// [`Simulation::set_threads`] threads (the same velocities on any number).
    pub fn new_velocities(&mut self) -> Vec<Vec2> {
        self.grid
            .build(&self.positions, self.avoidance.neighbor_dist);
        let n = self.len();
        let Some(pool) = self.pool.clone() else {
            let mut scratch = std::mem::take(&mut self.scratch);
            let out = (0..n).map(|i| self.new_velocity(i, &mut scratch)).collect();
            self.scratch = scratch;
            return out;
        };
        let this = &*self;
        pool.install(|| {
            (0..n)
                .into_par_iter()
                .with_min_len(PARALLEL_AGENTS)
                .map_init(AgentScratch::default, |scratch, i| {
                    this.new_velocity(i, scratch)
                })
                .collect()
        })
    }

    /// Agent `i`'s new velocity, with this step's grid.
    fn new_velocity(&self, i: usize, scratch: &mut AgentScratch) -> Vec2 {
        self.grid.nearest(
            &self.positions,
            i,
            self.avoidance.max_neighbors,
            self.avoidance.neighbor_dist,
            &mut scratch.neighbours,
        );
        let margin = self.avoidance.margin;
        let me = OrcaAgent {
            position: self.positions[i],
            velocity: self.velocities[i],
            radius: self.radii[i] + margin,
        };
        let range = self.params.time_horizon_obst * self.max_speeds[i] + self.radii[i];
        self.obstacles.near(me.position, range, &mut scratch.edges);
        let mut preferred = self.preferred[i];
        let pedestrian = self.avoidance.model == CrowdModel::Pedestrian;
        if pedestrian {
            preferred = self.slowed_by_density(i, preferred, scratch);
        }
        // Among others, people keep a little to the right, which sorts counter-flows into
        // lanes and turns a symmetric jam into a roundabout (`KeepRight`).
        let meets = match self.avoidance.keep_right {
            KeepRight::Always => !scratch.neighbours.is_empty(),
            KeepRight::Oncoming => self.oncoming(i, preferred, &scratch.neighbours),
        };
        if meets {
            preferred = Vec2::from_angle(-KEEP_RIGHT).rotate(preferred);
        }
        let (positions, velocities, radii) = (&self.positions, &self.velocities, &self.radii);
        let period = self.period;
        let body = radii[i];
        let way = self.preferred[i].normalize_or_zero();
        let queue = self.queue(i);
        let neighbours = scratch.neighbours.iter().filter_map(move |&(d, j)| {
            let j = j as usize;
            let to = offset(period, me.position, positions[j]);
            let turn = queue.and_then(|group| self.turn(i, j, group, to, way));
            let velocity = match turn {
                None => velocities[j],
                // Those behind make way for it.
                Some(Turn::Mine) => return None,
                Some(Turn::Theirs) => held_to_its_way(velocities[j], to, way),
            };
            Some(OrcaAgent {
                position: me.position + to,
                velocity,
                radius: if pedestrian {
                    personal_space(
                        body,
                        radii[j],
                        margin,
                        d.sqrt(),
                        me.velocity - velocities[j],
                    ) - me.radius
                } else {
                    radii[j] + margin
                },
            })
        });
        orca::new_velocity(
            &me,
            preferred,
            self.max_speeds[i],
            neighbours,
            &self.obstacles,
            &scratch.edges,
            &self.params,
            &mut scratch.orca,
        )
    }

    /// Whether one of agent `i`'s `neighbours` ahead comes towards it (faster than
    /// [`ONCOMING`] against its preferred velocity).
    fn oncoming(&self, i: usize, preferred: Vec2, neighbours: &[(f32, u32)]) -> bool {
        let at = self.positions[i];
        neighbours.iter().any(|&(_, j)| {
            let j = j as usize;
            offset(self.period, at, self.positions[j]).dot(preferred) > 0.0
                && self.velocities[j].dot(preferred) < -ONCOMING * preferred.length()
        })
    }

    /// Agent `i`'s preferred velocity slowed to Weidmann's speed at the density ahead of it,
    /// from the neighbours and facing edges of this step's queries.
    fn slowed_by_density(&self, i: usize, preferred: Vec2, scratch: &mut AgentScratch) -> Vec2 {
        let speed = preferred.length();
        if speed < density::MOVING {
            return preferred;
        }
        scratch.edge_points.clear();
        let obstacles = &self.obstacles;
        scratch
            .edge_points
            .extend(scratch.edges.iter().map(|&(_, e)| obstacles.edge(e)));
        let at = self.positions[i];
        let neighbours = scratch.neighbours.iter().map(|&(d, j)| {
            let j = j as usize;
            let q = at + offset(self.period, at, self.positions[j]);
            (d, q, self.velocities[j])
        });
        let rho = density::density_ahead(
            self.positions[i],
            preferred / speed,
            neighbours,
            scratch.neighbours.len() == self.avoidance.max_neighbors,
            self.avoidance.neighbor_dist,
            &scratch.edge_points,
        );
        preferred.clamp_length_max(self.speeds[i] * density::weidmann(rho))
    }
}
