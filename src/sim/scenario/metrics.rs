//! Each agent's progress towards its goals and its share of the measures, and what a run
//! measured: arrivals, the stuck rule, collisions, time and path ratios.

use glam::Vec2;

use super::draws::Draws;
use super::{Goals, Simulation};

/// What a run measured.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Metrics {
    pub agents: usize,
    pub steps: usize,
    pub dt: f32,
    /// The largest agent radius.
    pub radius: f32,
    /// Fraction of agents at their final goal (wandering agents: that reached a goal).
    pub reached: f32,
    /// Whether every agent wanders, so that `reached` counts those that reached a goal.
    pub wandering: bool,
    /// Agents slower than 0.05 m/s for more than 10 s away from their goal.
    pub stuck: usize,
    /// Pairs closer than the sum of their radii by more than 1 cm, per agent per step.
    pub collisions_per_agent_step: f64,
    pub max_penetration_m: f32,
    /// Agent steps with an agent overlapping an obstacle by more than 1 cm.
    pub obstacle_penetrations: usize,
    /// Over completed legs: time taken over the time at preferred speed in a straight line;
    /// `None` until a leg is complete.
    pub time_ratio: Option<f32>,
    /// Over completed legs: path length over the straight-line length; `None` until a leg is
    /// complete.
    pub path_ratio: Option<f32>,
}

/// An agent's progress towards its goals, and its share of the metrics (kept per agent, so
/// that a backend that steps agents in parallel sums them the same way).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Progress {
    pub goal: Vec2,
    /// Index of the next waypoint, for waypoint goals.
    pub waypoint: u32,
    pub done: bool,
    pub reached_any: bool,
    pub standing_until: f32,
    pub leg_start: Vec2,
    pub leg_time: f32,
    pub leg_path: f32,
    /// Seconds spent slow away from the goal (the stuck rule and metric).
    pub slow_for: f32,
    /// Seconds spent nearly still away from the goal; over [`STUCK_AFTER`], stuck.
    pub stuck_for: f32,
    pub sidestep_until: f32,
    /// Which way the agent steps aside: -1 right, +1 left (`sidestep_side`).
    pub sidestep_side: f32,
    pub draws: Draws,
    /// Completed legs, and their time and path ratios summed.
    pub legs: u32,
    pub time_ratio_sum: f32,
    pub path_ratio_sum: f32,
    /// Contacts deeper than 1 cm with higher-numbered agents, over the steps.
    pub collisions: u32,
    /// The deepest overlap with another agent.
    pub deepest: f32,
    /// Steps ending more than 1 cm into an obstacle.
    pub obstacle_hits: u32,
}

impl Progress {
    /// Nearly still away from its goal for over [`STUCK_AFTER`].
    pub fn is_stuck(&self) -> bool {
        self.stuck_for > STUCK_AFTER
    }
}

/// Slower than this fraction of its preferred speed counts as slow for the stuck rule.
pub const SLOW: f32 = 0.1;

/// Seconds nearly still (under 0.05 m/s) away from the goal after which an agent counts as
/// stuck.
pub const STUCK_AFTER: f32 = 10.0;

impl Simulation {
    /// The metrics so far.
    pub fn metrics(&self) -> Metrics {
        let n = self.len().max(1);
        let reached = self
            .progress
            .iter()
            .zip(&self.group_of)
            .filter(|(p, &g)| match self.goals[g] {
                Goals::Wander { .. } => p.reached_any,
                _ => p.done,
            })
            .count();
        let sum = |f: fn(&Progress) -> f64| self.progress.iter().map(f).sum::<f64>();
        let legs = sum(|p| f64::from(p.legs));
        let over_legs = |total: f64| (legs > 0.0).then(|| (total / legs) as f32);
        Metrics {
            agents: self.len(),
            steps: self.steps,
            dt: self.params.dt,
            radius: self.max_radius(),
            reached: reached as f32 / n as f32,
            wandering: self
                .group_of
                .iter()
                .all(|&g| matches!(self.goals[g], Goals::Wander { .. })),
            stuck: self.progress.iter().filter(|p| p.is_stuck()).count(),
            collisions_per_agent_step: sum(|p| f64::from(p.collisions))
                / (n as f64 * self.steps.max(1) as f64),
            max_penetration_m: self.progress.iter().map(|p| p.deepest).fold(0.0, f32::max),
            obstacle_penetrations: self.progress.iter().map(|p| p.obstacle_hits as usize).sum(),
            time_ratio: over_legs(sum(|p| f64::from(p.time_ratio_sum))),
            path_ratio: over_legs(sum(|p| f64::from(p.path_ratio_sum))),
        }
    }

    /// Whether every agent with a final goal is there (wanderers never are).
    pub fn finished(&self) -> bool {
        self.progress.iter().all(|p| p.done)
    }
}
