//! Scenarios: groups of agents with places to go among static obstacles, and the simulation
//! that runs them at a fixed step. The model and the `Simulation` are here; the step's parts
//! are one file each, as RVO2 keeps its concerns apart and in the order the step runs them (the
//! GPU's `shaders/step.wgsl` and `orca.wgsl` have the same sections):
//!
//! - `placement`: where the groups start, checked against the obstacles and each other;
//! - `draws`: each agent's random numbers, the same on every backend;
//! - `step`: the step itself (preferred velocities, new velocities, positions or bodies,
//!   contacts, goals) and its threads;
//! - `velocities`: ORCA's new velocities with keep-right and the density ahead;
//! - `turns`: who goes first through a door, and the personal space that gives way;
//! - `contacts`: the Jacobi passes that keep bodies out of each other and the walls;
//! - `goals`: waypoints, wandering, headings and stepping aside;
//! - `metrics`: each agent's progress and what a run measured.

mod contacts;
mod draws;
mod goals;
mod metrics;
mod placement;
mod step;
mod turns;
mod velocities;

pub use contacts::CONTACT_PASSES;
pub use draws::{mix, perturbation, Draws, PERTURBATION};
pub use goals::{
    sidestep_side, HEADING_AHEAD, SIDESTEP_AFTER, SIDESTEP_FOR, SIDESTEP_PROBE, WAYPOINT_REACH,
};
pub use metrics::{Metrics, Progress, SLOW, STUCK_AFTER};
pub use step::MAX_BODY_STEP;
pub use turns::{
    goes_first, held_to_its_way, personal_space, Turn, PERSONAL_SPACE_GIVE, QUEUE_TIE, TOGETHER,
};
pub use velocities::{KEEP_RIGHT, ONCOMING};

use contacts::Contact;
use goals::goal_points;
use placement::{first_goal, place};
use velocities::AgentScratch;

use glam::Vec2;

use crate::anim::clip::Clip;
use crate::anim::crowd::SplitMix64;
use crate::anim::gait::Gait;
use crate::anim::skeleton::Skeleton;
use crate::sim::motion::{GaitScratch, MotionState};
use crate::sim::neighbors::{NeighborGrid, Period};
use crate::sim::obstacles::Obstacles;
use crate::sim::orca::OrcaParams;
use crate::sim::walkers::{Steering, Walkers, WalkersError};

/// Where a group starts.
#[derive(Debug, Clone, PartialEq)]
pub enum Placement {
    /// Evenly round a circle.
    Circle { center: Vec2, radius: f32 },
    /// Rows and columns filling a rectangle.
    Rectangle { min: Vec2, max: Vec2 },
    /// Rows of a hexagonal packing filling a rectangle at an even density (as close as the
    /// count allows), each row offset by half a place from the last: a crowd at a given
    /// density, its neighbours as far apart as that density allows.
    Hexagonal { min: Vec2, max: Vec2 },
    /// A disk of rings `spacing` apart (and agents `spacing` apart along each ring).
    Rings { center: Vec2, spacing: f32 },
    /// At random in a rectangle, apart from each other and from the obstacles.
    Random { min: Vec2, max: Vec2 },
}

/// Where a group goes.
#[derive(Debug, Clone, PartialEq)]
pub enum Goals {
    /// The point opposite its start about `center`.
    Antipode {
        center: Vec2,
    },
    Point(Vec2),
    /// Its start moved by this much.
    Shift(Vec2),
    /// These in order.
    Waypoints(Vec<Waypoint>),
    /// Along this direction (a unit vector) for ever: a periodic corridor's agents.
    Heading(Vec2),
    /// A new random point in a rectangle on each arrival; with probability `stand`, standing
    /// `pause` seconds first.
    Wander {
        min: Vec2,
        max: Vec2,
        stand: f32,
        pause: f32,
    },
}

/// A place on the way: a point, or a portal (a door's opening) that each agent aims through
/// at its point nearest the agent, not at its middle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// The middle.
    pub at: Vec2,
    /// From the middle to one end; zero for a point.
    pub across: Vec2,
}

impl Waypoint {
    pub fn point(at: Vec2) -> Waypoint {
        Waypoint {
            at,
            across: Vec2::ZERO,
        }
    }

    /// The portal from `a` to `b`.
    pub fn portal(a: Vec2, b: Vec2) -> Waypoint {
        Waypoint {
            at: (a + b) / 2.0,
            across: (b - a) / 2.0,
        }
    }

    /// Where an agent of `radius` at `position` aims: the portal's point nearest it, `radius`
    /// inside its ends (its middle, where the portal is narrower than the agent).
    pub fn aim(&self, position: Vec2, radius: f32) -> Vec2 {
        let half = self.across.length();
        if half <= radius {
            return self.at;
        }
        let along = self.across / half;
        let reach = half - radius;
        self.at + along * (position - self.at).dot(along).clamp(-reach, reach)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    pub count: usize,
    pub placement: Placement,
    pub goals: Goals,
    /// Preferred speed, m/s, and the spread of it (each agent's is within +-spread).
    pub speed: f32,
    pub speed_spread: f32,
    /// The fastest ORCA may choose, as a multiple of the agent's preferred speed.
    pub max_speed_factor: f32,
    pub radius: f32,
    /// An agent within this distance of its final goal has arrived (and stands there).
    pub arrive: f32,
}

/// How agents look ahead (RVO2's parameters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Avoidance {
    pub neighbor_dist: f32,
    pub max_neighbors: usize,
    pub time_horizon: f32,
    pub time_horizon_obst: f32,
    /// Metres added to every radius when avoiding (personal space), so that where the linear
    /// program has no room and lets a constraint go, the bodies themselves still do not touch.
    pub margin: f32,
    /// RVO2's agents, or pedestrians.
    pub model: CrowdModel,
    pub keep_right: KeepRight,
}

/// How agents walk among others.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum CrowdModel {
    /// RVO2's agents: each at its preferred speed whatever the crowd, keeping its margin.
    #[default]
    Orca,
    /// People: slowed by the density ahead (Weidmann's fundamental diagram, `sim::density`),
    /// their personal space giving way in a dense crowd that walks together
    /// ([`personal_space`]).
    Pedestrian,
}

/// When agents keep a little to the right ([`KEEP_RIGHT`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum KeepRight {
    /// Whenever they have neighbours: lanes form early in a counter-flow and a symmetric swap
    /// turns into a roundabout, but a crowd walking one way drifts to its right.
    #[default]
    Always,
    /// Only when a neighbour ahead comes towards them ([`ONCOMING`]): a crowd walking one way
    /// keeps to no side.
    Oncoming,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub dt: f32,
    pub seconds: f32,
    pub avoidance: Avoidance,
    pub groups: Vec<Group>,
    /// Polygons, anticlockwise; two points make a wall.
    pub obstacles: Vec<Vec<Vec2>>,
    /// A corridor periodic along x: agents leaving one end enter the other (the obstacles
    /// are not repeated: walls along it should span it).
    pub period: Option<Period>,
}

/// Why a scenario cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    #[error("group {group}: agent {agent} starts at ({x:.2}, {z:.2}), inside or against an obstacle; move the group or the obstacle")]
    StartBlocked {
        group: usize,
        agent: usize,
        x: f32,
        z: f32,
    },
    #[error("agent {first} of group {first_group} and agent {second} of group {second_group} start {distance:.2} m apart and overlap (radius {radius} m); give the groups more room or fewer agents")]
    Overlapping {
        first_group: usize,
        first: usize,
        second_group: usize,
        second: usize,
        distance: f32,
        radius: f32,
    },
    #[error(
        "group {group}: a goal at ({x:.2}, {z:.2}) lies inside or against an obstacle; move it"
    )]
    GoalBlocked { group: usize, x: f32, z: f32 },
    #[error("group {group}: cannot place {count} agents at random in the region without overlaps; make the region larger or the group smaller")]
    NoRoom { group: usize, count: usize },
}

impl Scenario {
    /// The same scenario with `agents` agents in all, each group scaled in proportion (at least
    /// one agent): circles grow with their count so that neighbours keep their spacing, and
    /// rectangles and random regions grow in area, keeping their density (a random region
    /// never shrinks: fewer agents are placed in it further apart, clear of what it holds).
    /// The run lasts longer by as much as the farthest start moved out, so that the agents
    /// still have the time to arrive.
    pub fn with_agents(&self, agents: usize) -> Scenario {
        let total: usize = self.groups.iter().map(|g| g.count).sum();
        let factor = agents as f32 / total.max(1) as f32;
        let mut s = self.clone();
        let mut stretch = 1.0f32;
        for g in &mut s.groups {
            let count = ((g.count as f32 * factor).round() as usize).max(1);
            let ratio = count as f32 / g.count as f32;
            let grow = ratio.sqrt();
            let spread = |min: Vec2, max: Vec2, grow: f32| {
                let c = (min + max) / 2.0;
                (c + (min - c) * grow, c + (max - c) * grow)
            };
            match &mut g.placement {
                Placement::Circle { radius, .. } => {
                    *radius *= ratio;
                    stretch = stretch.max(ratio);
                }
                Placement::Rectangle { min, max } | Placement::Hexagonal { min, max } => {
                    (*min, *max) = spread(*min, *max, grow);
                    stretch = stretch.max(grow);
                }
                Placement::Random { min, max } => {
                    (*min, *max) = spread(*min, *max, grow.max(1.0));
                    stretch = stretch.max(grow);
                }
                // Rings are added at the same spacing: the disk's radius grows as the root.
                Placement::Rings { .. } => stretch = stretch.max(grow),
            }
            g.count = count;
        }
        s.seconds = (s.seconds * stretch).min(MAX_SECONDS);
        s
    }
}

/// The longest run a scenario may ask for, seconds (11.6 days).
pub const MAX_SECONDS: f32 = 1e6;

/// The most steps a run may take: at a microsecond an agent step, a long run of a small
/// crowd, and a bound that keeps a tiny time step from running for ever.
pub const MAX_STEPS: usize = 50_000_000;

/// Bodies on a gait and their scratch space.
struct Bodies {
    walkers: Walkers,
    scratch: GaitScratch,
}

/// A scenario running.
pub struct Simulation {
    pub positions: Vec<Vec2>,
    pub velocities: Vec<Vec2>,
    pub preferred: Vec<Vec2>,
    pub radii: Vec<f32>,
    arrive: Vec<f32>,
    pub speeds: Vec<f32>,
    pub max_speeds: Vec<f32>,
    group_of: Vec<usize>,
    goals: Vec<Goals>,
    progress: Vec<Progress>,
    pub obstacles: Obstacles,
    polygons: Vec<Vec<Vec2>>,
    params: OrcaParams,
    avoidance: Avoidance,
    grid: NeighborGrid,
    period: Option<Period>,
    scratch: AgentScratch,
    /// The threads a step's agents are spread over, if more than this one.
    pool: Option<std::sync::Arc<rayon::ThreadPool>>,
    /// Scratch of a step: positions before it, and the contact passes' pushes and measures.
    before: Vec<Vec2>,
    push: Vec<Vec2>,
    contact: Vec<Contact>,
    bodies: Option<Bodies>,
    /// Preferred velocities set from outside (the viewer's keys), over the goals.
    steered: Vec<Option<Vec2>>,
    pub time: f32,
    pub steps: usize,
}

impl Simulation {
    /// Places every group's agents (reproducibly from `seed`) and checks that none starts in
    /// an obstacle or on another, and that no goal lies in an obstacle.
    pub fn new(scenario: &Scenario, seed: u64) -> Result<Simulation, ScenarioError> {
        let mut obstacles = Obstacles::default();
        for polygon in &scenario.obstacles {
            obstacles.add(polygon);
        }
        let mut rng = SplitMix64(seed);
        let mut sim = Simulation {
            positions: Vec::new(),
            velocities: Vec::new(),
            preferred: Vec::new(),
            radii: Vec::new(),
            arrive: Vec::new(),
            speeds: Vec::new(),
            max_speeds: Vec::new(),
            group_of: Vec::new(),
            goals: scenario.groups.iter().map(|g| g.goals.clone()).collect(),
            progress: Vec::new(),
            obstacles,
            polygons: scenario.obstacles.clone(),
            params: OrcaParams {
                time_horizon: scenario.avoidance.time_horizon,
                time_horizon_obst: scenario.avoidance.time_horizon_obst,
                dt: scenario.dt,
            },
            avoidance: scenario.avoidance,
            grid: NeighborGrid::default(),
            period: scenario.period,
            scratch: AgentScratch::default(),
            pool: None,
            before: Vec::new(),
            push: Vec::new(),
            contact: Vec::new(),
            bodies: None,
            steered: Vec::new(),
            time: 0.0,
            steps: 0,
        };
        sim.grid.set_period(scenario.period);
        for (gi, group) in scenario.groups.iter().enumerate() {
            let first = sim.positions.len();
            let starts = place(group, gi, &sim.obstacles, &mut rng)?;
            for (k, mut p) in starts.into_iter().enumerate() {
                if let Some(period) = scenario.period {
                    p.x = period.wrap(p.x);
                }
                if sim.obstacles.blocks(p, group.radius) {
                    return Err(ScenarioError::StartBlocked {
                        group: gi + 1,
                        agent: k + 1,
                        x: p.x,
                        z: p.y,
                    });
                }
                let speed = group.speed + group.speed_spread * (2.0 * rng.unit() - 1.0);
                let mut draws = Draws::new(seed, first + k);
                let goal = first_goal(group, p, &sim.obstacles, &mut draws);
                let wanders = matches!(group.goals, Goals::Wander { .. });
                if !wanders && sim.obstacles.blocks(goal, group.radius) {
                    return Err(ScenarioError::GoalBlocked {
                        group: gi + 1,
                        x: goal.x,
                        z: goal.y,
                    });
                }
                sim.positions.push(p);
                sim.velocities.push(Vec2::ZERO);
                sim.preferred.push(Vec2::ZERO);
                sim.radii.push(group.radius);
                sim.arrive.push(group.arrive);
                sim.speeds.push(speed);
                sim.max_speeds.push(speed * group.max_speed_factor);
                sim.group_of.push(gi);
                sim.progress.push(Progress {
                    goal,
                    leg_start: p,
                    draws,
                    ..Progress::default()
                });
            }
            for goal in goal_points(&group.goals) {
                if sim.obstacles.blocks(goal, group.radius) {
                    return Err(ScenarioError::GoalBlocked {
                        group: gi + 1,
                        x: goal.x,
                        z: goal.y,
                    });
                }
            }
        }
        sim.check_overlaps()?;
        sim.steered = vec![None; sim.len()];
        Ok(sim)
    }

    /// The corridor agents wrap along, if the scenario is periodic.
    pub fn period(&self) -> Option<Period> {
        self.period
    }

    /// Gives every agent a body on `gait`, facing its first goal: from now on ORCA's new
    /// velocity is the body's desired velocity, and the agent is where its body is and moves
    /// as it does (speeding up and turning within a person's limits, its gait following).
    /// ORCA then plans with the velocities the bodies have, not the ones it chose.
    pub fn with_bodies(
        &mut self,
        skeleton: Skeleton,
        clips: Vec<Clip>,
        gait: Gait,
    ) -> Result<(), WalkersError> {
        if self.period.is_some() {
            return Err(WalkersError::Periodic);
        }
        // A step coarser than a body can follow (RVO2's quarter second) is split: the whole
        // simulation then runs at the finer step.
        let dt = self.params.dt / (self.params.dt / MAX_BODY_STEP).ceil().max(1.0);
        let fastest = gait.max_speed();
        for m in &mut self.max_speeds {
            *m = m.min(fastest);
        }
        let states: Vec<MotionState> = (0..self.len())
            .map(|i| {
                let to = self.progress[i].goal - self.positions[i];
                MotionState::at(self.positions[i], to.x.atan2(to.y))
            })
            .collect();
        let extent = self
            .positions
            .iter()
            .map(|p| p.abs().max_element())
            .fold(10.0f32, f32::max);
        let steering = vec![Steering::Held; self.len()];
        let ground_size = 2.0 * extent + 4.0;
        let walkers = Walkers::new(skeleton, clips, gait, dt, states, steering, ground_size)?;
        let scratch = GaitScratch::new(walkers.skeleton());
        self.bodies = Some(Bodies { walkers, scratch });
        self.params.dt = dt;
        Ok(())
    }

    /// Agent `i` prefers `velocity` from now on, whatever its goals (`None`: its goals again);
    /// the others still avoid it, and it them.
    pub fn steer(&mut self, i: usize, velocity: Option<Vec2>) {
        self.steered[i] = velocity;
    }

    /// The velocity agent `i` is steered at, if [`Simulation::steer`] set one.
    pub fn steered(&self, i: usize) -> Option<Vec2> {
        self.steered[i]
    }

    /// Seconds a step lasts.
    pub fn dt(&self) -> f32 {
        self.params.dt
    }

    /// How agents look ahead.
    pub fn avoidance(&self) -> &Avoidance {
        &self.avoidance
    }

    /// The obstacles as the scenario gave them: polygons, and two-point walls.
    pub fn obstacle_polygons(&self) -> &[Vec<Vec2>] {
        &self.polygons
    }

    /// The bodies, once [`Simulation::with_bodies`] gave them.
    pub fn bodies(&self) -> Option<&Walkers> {
        self.bodies.as_ref().map(|b| &b.walkers)
    }

    /// For another backend to hand back the bodies' states its steps reached.
    pub fn bodies_mut(&mut self) -> Option<&mut Walkers> {
        self.bodies.as_mut().map(|b| &mut b.walkers)
    }

    /// Each group's goals, and each agent's group.
    pub fn goals(&self) -> (&[Goals], &[usize]) {
        (&self.goals, &self.group_of)
    }

    /// Each agent's arrival distance at its final goal.
    pub fn arrive(&self) -> &[f32] {
        &self.arrive
    }

    /// Each agent's progress and metric sums.
    pub fn progress(&self) -> &[Progress] {
        &self.progress
    }

    /// For another backend to hand back the state its steps reached (with `positions`,
    /// `velocities`, `time` and `steps`).
    pub fn progress_mut(&mut self) -> &mut [Progress] {
        &mut self.progress
    }

    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    pub fn max_radius(&self) -> f32 {
        self.radii.iter().copied().fold(0.0, f32::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_portal_is_aimed_at_its_point_nearest_the_agent_inside_its_ends() {
        let door = Waypoint::portal(Vec2::new(0.0, -1.0), Vec2::new(0.0, 1.0));
        // In front of the door: straight across.
        assert_eq!(door.aim(Vec2::new(-3.0, 0.4), 0.25), Vec2::new(0.0, 0.4));
        // Off to a side: the end, a radius in.
        assert_eq!(door.aim(Vec2::new(-3.0, -4.0), 0.25), Vec2::new(0.0, -0.75));
        // Narrower than the agent: its middle.
        let slit = Waypoint::portal(Vec2::new(0.0, -0.2), Vec2::new(0.0, 0.2));
        assert_eq!(slit.aim(Vec2::new(-3.0, 2.0), 0.25), Vec2::ZERO);
        // A point is a point.
        let point = Waypoint::point(Vec2::new(5.0, 5.0));
        assert_eq!(point.aim(Vec2::new(-3.0, 2.0), 0.25), Vec2::new(5.0, 5.0));
    }
}
