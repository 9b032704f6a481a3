//! The step, in order: preferred velocities, ORCA's new velocities, positions (or bodies on a
//! gait that follow them), the contact passes, goals; and the threads its agents are spread
//! over (`prefer` and `advance` in `shaders/step.wgsl`).

use glam::Vec2;
use rayon::prelude::*;

use super::draws::perturbation;
use super::Simulation;

/// Fewest agents a thread takes at once: fewer are not worth the hand-over.
pub(super) const PARALLEL_AGENTS: usize = 64;

/// Calls `f` with each agent's index and its entry of `items`, on `pool`'s threads or, with
/// none, on this one in order.
pub(super) fn each_agent<T: Send>(
    pool: Option<&rayon::ThreadPool>,
    items: &mut [T],
    f: impl Fn(usize, &mut T) + Sync + Send,
) {
    match pool {
        Some(pool) => pool.install(|| {
            items
                .par_iter_mut()
                .enumerate()
                .with_min_len(PARALLEL_AGENTS)
                .for_each(|(i, item)| f(i, item))
        }),
        None => items
            .iter_mut()
            .enumerate()
            .for_each(|(i, item)| f(i, item)),
    }
}

/// The longest step bodies on a gait are stepped at, seconds: a frame at 30 frames a second.
pub const MAX_BODY_STEP: f32 = 1.0 / 30.0;

impl Simulation {
    /// The preferred velocities of this step: towards each agent's goal at its preferred
    /// speed, slowing within a second of it; standing still where it stands; turned aside
    /// while it steps aside; and a tiny deterministic perturbation that breaks symmetric
    /// deadlocks.
    pub fn prefer(&mut self) {
        let mut preferred = std::mem::take(&mut self.preferred);
        let this = &*self;
        each_agent(self.pool.as_deref(), &mut preferred, |i, out| {
            let p = &this.progress[i];
            let to_goal = p.goal - this.positions[i];
            let mut v = if this.time < p.standing_until || p.done {
                Vec2::ZERO
            } else {
                to_goal.clamp_length_max(this.speeds[i])
            };
            if let Some(steered) = this.steered[i] {
                v = steered;
            } else if this.time < p.sidestep_until {
                // Stepping aside, 60 degrees off the way to the goal, to the side chosen
                // when it began.
                let turn = Simulation::sidestep_turn();
                v = Vec2::new(turn.x, p.sidestep_side * turn.y).rotate(v);
            }
            let (angle, size) = perturbation(i, this.steps);
            *out = v + Vec2::from_angle(angle) * size;
        });
        self.preferred = preferred;
    }

    /// One step: preferred velocities, neighbours, ORCA's new velocities, positions, goals.
    pub fn step(&mut self) {
        self.prefer();
        let new = self.new_velocities();
        self.advance(&new);
    }

    /// Steps on `threads` threads from now on (1: this one, the reference; the results are
    /// the same on any number).
    pub fn set_threads(&mut self, threads: usize) -> Result<(), rayon::ThreadPoolBuildError> {
        self.pool = if threads > 1 {
            Some(std::sync::Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()?,
            ))
        } else {
            None
        };
        Ok(())
    }

    /// Threads a step runs on.
    pub fn threads(&self) -> usize {
        self.pool.as_ref().map_or(1, |p| p.current_num_threads())
    }

    /// Takes the agents' velocities (at once: point agents) and moves them a step, then
    /// updates their goals and the metrics.
    pub fn advance(&mut self, velocities: &[Vec2]) {
        let dt = self.params.dt;
        self.before.clone_from(&self.positions);
        match &mut self.bodies {
            Some(b) => {
                for (i, v) in velocities.iter().enumerate() {
                    b.walkers.set_desired(i, *v);
                }
                b.walkers.step(&mut b.scratch);
                for (i, s) in b.walkers.states().iter().enumerate() {
                    self.positions[i] = s.position;
                    self.velocities[i] = s.direction() * s.speed;
                }
            }
            None => {
                self.velocities.copy_from_slice(velocities);
                for (p, v) in self.positions.iter_mut().zip(velocities) {
                    *p += *v * dt;
                }
            }
        }
        self.resolve_contacts();
        if let Some(b) = &mut self.bodies {
            for (i, p) in self.positions.iter().enumerate() {
                b.walkers.state_mut(i).position = *p;
            }
        }
        for ((progress, p), b) in self
            .progress
            .iter_mut()
            .zip(&self.positions)
            .zip(&self.before)
        {
            progress.leg_path += (*p - *b).length();
        }
        self.time += dt;
        self.steps += 1;
        self.update_goals();
    }
}
