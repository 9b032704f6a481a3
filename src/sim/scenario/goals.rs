//! Goals: final goals, waypoints and portals passed once the way on is clear, wandering,
//! headings, standing, and stepping aside when slowed for long (`goals` in `shaders/step.wgsl`).

use glam::Vec2;

use crate::sim::obstacles::Obstacles;

use super::draws::perturbation;
use super::metrics::{Progress, SLOW};
use super::placement::random_point;
use super::step::each_agent;
use super::{Goals, Simulation};

/// Seconds slow before an agent steps aside (up to twice that, by agent), and for how long
/// it does.
pub const SIDESTEP_AFTER: f32 = 3.0;
pub const SIDESTEP_FOR: f32 = 1.0;

/// How far ahead a sidestep's way is looked along for an obstacle, metres.
pub const SIDESTEP_PROBE: f32 = 1.0;

/// A waypoint on the way counts as passed within this distance, metres (a doorway is passed,
/// not touched by everyone in turn).
pub const WAYPOINT_REACH: f32 = 1.0;

/// How far ahead of an agent its goal is kept when it walks along a heading, metres.
pub const HEADING_AHEAD: f32 = 100.0;

/// Which way agent `i` at `position` steps aside from the way to `goal`, as a sign of the
/// turn: even agents to the right, odd to the left, so that neighbours stuck together part;
/// but to the other side where an obstacle lies within a metre along this way and not along
/// the other (an agent pinned against a wall steps away from it).
pub fn sidestep_side(
    i: usize,
    position: Vec2,
    goal: Vec2,
    radius: f32,
    obstacles: &Obstacles,
) -> f32 {
    let side = if i % 2 == 0 { -1.0 } else { 1.0 };
    let way = (goal - position).normalize_or_zero();
    let turn = Simulation::sidestep_turn();
    // Points a quarter of the probe apart along the way, so that a thin wall is not stepped
    // over.
    let blocked = |side: f32| {
        let along = Vec2::new(turn.x, side * turn.y).rotate(way);
        (1..=4).any(|k| {
            let at = position + along * (SIDESTEP_PROBE * k as f32 / 4.0);
            obstacles.blocks(at, radius)
        })
    };
    if blocked(side) && !blocked(-side) {
        -side
    } else {
        side
    }
}

/// The fixed goal points of a group, to check against the obstacles.
pub(super) fn goal_points(goals: &Goals) -> Vec<Vec2> {
    match goals {
        Goals::Point(p) => vec![*p],
        Goals::Waypoints(points) => points.iter().map(|w| w.at).collect(),
        _ => Vec::new(),
    }
}

impl Simulation {
    /// The sidestep's turn as a rotation: (cos, sin) of 60 degrees.
    pub fn sidestep_turn() -> Vec2 {
        Vec2::from_angle(std::f32::consts::FRAC_PI_3)
    }

    pub(super) fn update_goals(&mut self) {
        if let Some(period) = self.period {
            for p in &mut self.positions {
                p.x = period.wrap(p.x);
            }
        }
        let mut progress = std::mem::take(&mut self.progress);
        let this = &*self;
        each_agent(self.pool.as_deref(), &mut progress, |i, p| {
            this.update_goal(i, p)
        });
        self.progress = progress;
    }

    /// Agent `i`'s goal, legs and stuck rule after this step's moves (its `progress`, taken
    /// out of the simulation while the agents are updated).
    fn update_goal(&self, i: usize, p: &mut Progress) {
        let dt = self.params.dt;
        let position = self.positions[i];
        let radius = self.radii[i];
        let speed = self.speeds[i];
        let group = self.group_of[i];
        p.leg_time += dt;
        // Pushed back behind a wall after passing a waypoint, an agent heads for that
        // waypoint again.
        if let Goals::Waypoints(points) = &self.goals[group] {
            if p.waypoint > 0 && !self.obstacles.sees(position, p.goal) {
                p.waypoint -= 1;
            }
            // A portal's nearest point moves as the agent does.
            p.goal = points[p.waypoint as usize].aim(position, radius);
        }
        // Waypoints on the way are passed within WAYPOINT_REACH once the way to the next is
        // clear for the agent's body (not past a door's post), the final goal within the
        // group's arrival distance.
        if let Goals::Heading(direction) = self.goals[group] {
            p.goal = position + direction * HEADING_AHEAD;
        }
        let (last, next) = match &self.goals[group] {
            Goals::Waypoints(points) => {
                let k = p.waypoint as usize;
                (
                    k + 1 == points.len(),
                    points.get(k + 1).map(|w| w.aim(position, radius)),
                )
            }
            Goals::Wander { .. } | Goals::Heading(_) => (false, None),
            _ => (true, None),
        };
        let arrive = if last {
            self.arrive[i].max(radius)
        } else {
            WAYPOINT_REACH.max(radius)
        };
        let near = (p.goal - position).length() <= arrive
            && next.is_none_or(|q| self.obstacles.clear_way(position, q, radius));
        if near && !p.done && self.time >= p.standing_until {
            // A leg is complete.
            // The straight line ends where the goal is reached, short of it.
            let straight = (p.goal - p.leg_start).length() - arrive;
            if straight > 2.0 * radius {
                p.legs += 1;
                p.time_ratio_sum += p.leg_time / (straight / speed);
                p.path_ratio_sum += p.leg_path / straight;
            }
            p.reached_any = true;
            match &self.goals[group] {
                Goals::Waypoints(points) if p.waypoint as usize + 1 < points.len() => {
                    p.waypoint += 1;
                    p.goal = points[p.waypoint as usize].aim(position, radius);
                }
                Goals::Wander {
                    min,
                    max,
                    stand,
                    pause,
                } => {
                    if p.draws.unit() < *stand {
                        p.standing_until = self.time + pause * (0.5 + p.draws.unit());
                    }
                    p.goal = random_point(*min, *max, radius, &self.obstacles, &mut p.draws);
                }
                _ => p.done = true,
            }
            p.leg_start = position;
            p.leg_time = 0.0;
            p.leg_path = 0.0;
        }
        // The stuck rule: slow for a while far from the goal, it steps aside.
        let far = (p.goal - position).length() > 2.0 * arrive;
        let waiting = self.time < p.standing_until || p.done;
        let speed_now = self.velocities[i].length();
        if far && !waiting && speed_now < SLOW * speed {
            p.slow_for += dt;
            // Each after its own while, so that a stuck crowd does not step aside as one.
            let after = SIDESTEP_AFTER * (1.0 + perturbation(i, 0).0 / std::f32::consts::TAU);
            if p.slow_for > after {
                p.sidestep_side = sidestep_side(i, position, p.goal, radius, &self.obstacles);
                p.sidestep_until = self.time + SIDESTEP_FOR;
                p.slow_for = 0.0;
            }
        } else {
            p.slow_for = 0.0;
        }
        if far && !waiting && speed_now < 0.05 {
            p.stuck_for += dt;
        } else {
            p.stuck_for = 0.0;
        }
    }
}
