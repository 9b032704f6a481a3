//! Scenarios: groups of agents with places to go among static obstacles, and the simulation
//! that runs them at a fixed step: preferred velocities towards the goals, neighbours from the
//! grid, ORCA's new velocities, then positions (or bodies on a gait that follow the new
//! velocities), goals, and the metrics.

use glam::Vec2;
use rayon::prelude::*;

use crate::anim::clip::Clip;
use crate::anim::crowd::SplitMix64;
use crate::anim::gait::Gait;
use crate::anim::skeleton::Skeleton;
use crate::sim::density;
use crate::sim::motion::{GaitScratch, MotionLimits, MotionState};
use crate::sim::neighbors::{offset, NeighborGrid, Period};
use crate::sim::orca::{self, Obstacles, OrcaAgent, OrcaParams, OrcaScratch};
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

/// One agent's random numbers (wander goals, standing): the n-th is a hash of the agent's key
/// and n, so that any backend that keeps the count draws the same ones.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Draws {
    pub key: u32,
    pub count: u32,
}

impl Draws {
    pub fn new(seed: u64, agent: usize) -> Draws {
        let high = mix((seed >> 32) as u32 ^ (agent as u32).wrapping_mul(0x9E37_79B9));
        Draws {
            key: mix(seed as u32 ^ high),
            count: 0,
        }
    }

    /// The next number, in [0, 1).
    pub fn unit(&mut self) -> f32 {
        let h = mix(self.key ^ self.count.wrapping_mul(0x85EB_CA6B));
        self.count = self.count.wrapping_add(1);
        unit_of(h)
    }
}

/// A 32-bit integer hash (the "lowbias32" mixer), the same in the compute shader.
pub fn mix(mut h: u32) -> u32 {
    h ^= h >> 16;
    h = h.wrapping_mul(0x7FEB_352D);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846C_A68B);
    h ^ (h >> 16)
}

/// The top 24 bits of a hash as a number in [0, 1).
fn unit_of(h: u32) -> f32 {
    (h >> 8) as f32 / (1u32 << 24) as f32
}

/// One agent's scratch space in the avoidance step: its neighbours, its facing obstacle edges
/// (by index and as points), and ORCA's lines.
#[derive(Default)]
struct AgentScratch {
    neighbours: Vec<(f32, u32)>,
    edges: Vec<(f32, usize)>,
    edge_points: Vec<(Vec2, Vec2)>,
    orca: OrcaScratch,
}

/// Fewest agents a thread takes at once: fewer are not worth the hand-over.
const PARALLEL_AGENTS: usize = 64;

/// Calls `f` with each agent's index and its entry of `items`, on `pool`'s threads or, with
/// none, on this one in order.
fn each_agent<T: Send>(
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

/// What a contact pass measured of one agent.
#[derive(Debug, Clone, Copy, Default)]
struct Contact {
    collisions: u32,
    deepest: f32,
    in_obstacle: bool,
}

/// Bodies on a gait and their scratch space.
struct Bodies {
    walkers: Walkers,
    scratch: GaitScratch,
}

/// Seconds slow before an agent steps aside (up to twice that, by agent), and for how long
/// it does.
pub const SIDESTEP_AFTER: f32 = 3.0;
pub const SIDESTEP_FOR: f32 = 1.0;
/// How far ahead a sidestep's way is looked along for an obstacle, metres.
pub const SIDESTEP_PROBE: f32 = 1.0;
/// Slower than this fraction of its preferred speed counts as slow for the stuck rule.
pub const SLOW: f32 = 0.1;
/// Seconds nearly still (under 0.05 m/s) away from the goal after which an agent counts as
/// stuck.
pub const STUCK_AFTER: f32 = 10.0;
/// How far to the right of the way to its goal an agent prefers to walk, radians, when it
/// meets someone.
pub const KEEP_RIGHT: f32 = 0.05;
/// A neighbour ahead coming against an agent's way faster than this (m/s) is met.
pub const ONCOMING: f32 = 0.1;
/// A waypoint on the way counts as passed within this distance, metres (a doorway is passed,
/// not touched by everyone in turn).
pub const WAYPOINT_REACH: f32 = 1.0;
/// Jacobi passes of contact resolution per step.
pub const CONTACT_PASSES: usize = 2;
/// The symmetry-breaking perturbation of preferred velocities, m/s (as RVO2's Blocks example).
pub const PERTURBATION: f32 = 1e-4;

/// How far ahead of an agent its goal is kept when it walks along a heading, metres.
pub const HEADING_AHEAD: f32 = 100.0;

/// The longest step bodies on a gait are stepped at, seconds: a frame at 30 frames a second.
pub const MAX_BODY_STEP: f32 = 1.0 / 30.0;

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

    fn check_overlaps(&mut self) -> Result<(), ScenarioError> {
        let cell = self.avoidance.neighbor_dist.max(2.0 * self.max_radius());
        self.grid.build(&self.positions, cell);
        for i in 0..self.positions.len() {
            let nearest = &mut self.scratch.neighbours;
            self.grid.nearest(&self.positions, i, 1, cell, nearest);
            if let Some(&(d, j)) = nearest.first() {
                let limit = self.radii[i] + self.radii[j as usize];
                if d.sqrt() < limit - 0.01 {
                    let (a, b) = (i.min(j as usize), i.max(j as usize));
                    let within = |k: usize| {
                        let g = self.group_of[k];
                        (
                            g + 1,
                            k - self.group_of.iter().position(|&x| x == g).unwrap_or(0) + 1,
                        )
                    };
                    let ((first_group, first), (second_group, second)) = (within(a), within(b));
                    return Err(ScenarioError::Overlapping {
                        first_group,
                        first,
                        second_group,
                        second,
                        distance: d.sqrt(),
                        radius: self.radii[i],
                    });
                }
            }
        }
        Ok(())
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
        let walkers = Walkers::new(
            skeleton,
            clips,
            gait,
            MotionLimits::default(),
            dt,
            states,
            vec![Vec2::ZERO; self.len()],
            vec![Steering::Held; self.len()],
            2.0 * extent + 4.0,
        )?;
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

    /// The reach of the contact passes: twice the largest radius.
    pub fn contact_reach(&self) -> f32 {
        (2.0 * self.max_radius()).max(1e-3)
    }

    /// The sidestep's turn as a rotation: (cos, sin) of 60 degrees.
    pub fn sidestep_turn() -> Vec2 {
        Vec2::from_angle(std::f32::consts::FRAC_PI_3)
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
        let neighbours = scratch
            .neighbours
            .iter()
            .map(|&(d, j)| (d, at + offset(self.period, at, self.positions[j as usize])));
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

    /// The group agent `i` queues in: its own, where it is a pedestrian following waypoints.
    fn queue(&self, i: usize) -> Option<usize> {
        let group = self.group_of[i];
        let queues = self.avoidance.model == CrowdModel::Pedestrian
            && matches!(self.goals[group], Goals::Waypoints(_));
        queues.then_some(group)
    }

    /// Of agent `i`, queueing in `group`, and its neighbour `j` (`to` from `i`), whose turn it
    /// is by [`goes_first`] where `j` is in the same queue and walks the same way (`way`: `i`'s
    /// unit preferred direction); `None` where it is not.
    fn turn(&self, i: usize, j: usize, group: usize, to: Vec2, way: Vec2) -> Option<Turn> {
        let theirs = self.preferred[j].normalize_or_zero();
        let same = self.group_of[j] == group && way.dot(theirs) > 0.0;
        same.then(|| {
            let stages = (self.progress[i].waypoint, self.progress[j].waypoint);
            goes_first(i, j, stages, to, way, theirs)
        })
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

    /// Where agents overlap after a step (ORCA's linear program had no room, or the 3-D
    /// fallback let some constraint go), they push each other apart, each by half the
    /// overlap averaged over its contacts, and out of obstacles: up to [`CONTACT_PASSES`]
    /// Jacobi passes (every correction from the same positions, then all applied), the same on
    /// every backend. The pass that finds nothing to push (or the one after the last push)
    /// measures the step.
    fn resolve_contacts(&mut self) {
        let n = self.len();
        let reach = self.contact_reach();
        self.push.resize(n, Vec2::ZERO);
        self.contact.resize(n, Contact::default());
        for pass in 0..=CONTACT_PASSES {
            self.grid.build(&self.positions, reach);
            let (mut push, mut contact) = (
                std::mem::take(&mut self.push),
                std::mem::take(&mut self.contact),
            );
            let this = &*self;
            let measure = |(i, (correction, contact)): (usize, (&mut Vec2, &mut Contact))| {
                (*correction, *contact) = this.contact_of(i, reach);
            };
            match &self.pool {
                Some(pool) => pool.install(|| {
                    push.par_iter_mut()
                        .zip(contact.par_iter_mut())
                        .enumerate()
                        .with_min_len(PARALLEL_AGENTS)
                        .for_each(measure)
                }),
                None => push
                    .iter_mut()
                    .zip(contact.iter_mut())
                    .enumerate()
                    .for_each(measure),
            }
            (self.push, self.contact) = (push, contact);
            let pushed = self.push.iter().any(|c| *c != Vec2::ZERO);
            if !pushed || pass == CONTACT_PASSES {
                for (p, c) in self.progress.iter_mut().zip(&self.contact) {
                    p.collisions += c.collisions;
                    p.deepest = p.deepest.max(c.deepest);
                    p.obstacle_hits += u32::from(c.in_obstacle);
                }
                return;
            }
            for (p, c) in self.positions.iter_mut().zip(&self.push) {
                *p += *c;
            }
        }
    }

    /// Agent `i`'s push in a contact pass on this pass's grid (of cells `reach`), and what
    /// it measured.
    fn contact_of(&self, i: usize, reach: f32) -> (Vec2, Contact) {
        let (positions, radii, period) = (&self.positions, &self.radii, self.period);
        let mut correction = Vec2::ZERO;
        let mut contact = Contact::default();
        let mut contacts = 0;
        self.grid.within(positions[i], i, reach, |j, d| {
            let overlap = radii[i] + radii[j] - d.sqrt();
            if overlap > 0.0 && d > 0.0 {
                let away = -offset(period, positions[i], positions[j]) / d.sqrt();
                correction += away * (0.5 * overlap);
                contacts += 1;
                if j > i {
                    contact.collisions += u32::from(overlap > 0.01);
                    contact.deepest = contact.deepest.max(overlap);
                }
            }
        });
        if contacts > 1 {
            correction /= contacts as f32;
        }
        let out = self.obstacles.push_out(positions[i], radii[i]);
        contact.in_obstacle = out.length() > 0.01;
        (correction + out, contact)
    }

    fn update_goals(&mut self) {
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

/// The distance two pedestrians of radii `a` and `b`, `distance` apart, keep for ORCA: their
/// radii and a `margin` each; but where a crowd walking together (`relative` velocity under
/// [`TOGETHER`]) has pressed them closer than that, [`PERSONAL_SPACE_GIVE`] less than they
/// are apart, down to their radii. Personal space gives way in a dense crowd (people stand at
/// 4-5 per square metre), bodies do not; ORCA pushing pressed neighbours back out to the full
/// margin within a step only makes a dense crowd tremble and spread. Those who meet keep the
/// whole margin.
pub fn personal_space(a: f32, b: f32, margin: f32, distance: f32, relative: Vec2) -> f32 {
    let full = a + b + 2.0 * margin;
    if relative.length_squared() >= TOGETHER * TOGETHER {
        return full;
    }
    (distance - PERSONAL_SPACE_GIVE).clamp(a + b, full)
}

/// Of two pedestrians in a queue, whose turn it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Turn {
    Mine,
    Theirs,
}

/// Of agents `i` and `j` on the same route, at waypoints `stages` of it (`to`: from `i` to
/// `j`; `mine` and `theirs`: their unit preferred directions), who goes first: the one
/// further along the route, or at the same waypoint the one ahead along the way they share
/// (the mean of their directions), or where neither is ahead by more than [`QUEUE_TIE`], the
/// one whose index hashes higher. Reciprocal avoidance between people pressing for a door
/// leaves each waiting for the other (an arch that lasts as long as they press); people take
/// turns, those behind making way.
pub fn goes_first(
    i: usize,
    j: usize,
    stages: (u32, u32),
    to: Vec2,
    mine: Vec2,
    theirs: Vec2,
) -> Turn {
    let ahead = to.dot(mine + theirs) * 0.5;
    let first = if stages.0 != stages.1 {
        stages.0 > stages.1
    } else if ahead.abs() > QUEUE_TIE {
        ahead < 0.0
    } else {
        mix(i as u32) > mix(j as u32)
    };
    if first {
        Turn::Mine
    } else {
        Turn::Theirs
    }
}

/// The velocity of neighbour `velocity` (`to`: the way to it) that an agent walking along
/// `way` avoids when it is the neighbour's turn: the neighbour ahead stepping back towards it
/// counts as standing, so that a step back does not ripple down the queue (the contacts push
/// instead).
pub fn held_to_its_way(velocity: Vec2, to: Vec2, way: Vec2) -> Vec2 {
    if to.dot(way) <= 0.0 {
        return velocity;
    }
    velocity - to * (velocity.dot(to) / to.length_squared()).min(0.0)
}

/// Metres one of two in a queue must be ahead of the other to go first.
pub const QUEUE_TIE: f32 = 0.03;

/// How much closer than they are ORCA lets two pressed neighbours come, metres.
pub const PERSONAL_SPACE_GIVE: f32 = 0.03;
/// Neighbours whose velocities differ by less than this (m/s) walk together.
pub const TOGETHER: f32 = 1.0;

/// The perturbation of agent `i`'s preferred velocity at step `step`: an angle and a size up
/// to [`PERTURBATION`], from a hash of both (the same on every backend).
pub fn perturbation(i: usize, step: usize) -> (f32, f32) {
    let angle = mix((i as u32).wrapping_mul(0x9E37_79B9) ^ (step as u32).wrapping_mul(0x85EB_CA6B));
    let size = mix(angle);
    (
        unit_of(angle) * std::f32::consts::TAU,
        unit_of(size) * PERTURBATION,
    )
}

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

fn place(
    group: &Group,
    gi: usize,
    obstacles: &Obstacles,
    rng: &mut SplitMix64,
) -> Result<Vec<Vec2>, ScenarioError> {
    let n = group.count;
    Ok(match group.placement {
        Placement::Circle { center, radius } => (0..n)
            .map(|k| {
                let a = std::f32::consts::TAU * k as f32 / n as f32;
                center + radius * Vec2::new(a.cos(), a.sin())
            })
            .collect(),
        Placement::Rectangle { min, max } => {
            let size = max - min;
            let cols = ((n as f32 * size.x / size.y.max(1e-3)).sqrt().ceil() as usize).max(1);
            let rows = n.div_ceil(cols);
            (0..n)
                .map(|k| {
                    let (c, r) = (k % cols, k / cols);
                    min + size
                        * Vec2::new(
                            (c as f32 + 0.5) / cols as f32,
                            (r as f32 + 0.5) / rows as f32,
                        )
                })
                .collect()
        }
        Placement::Hexagonal { min, max } => {
            let size = max - min;
            let density = n as f32 / (size.x * size.y);
            // The hexagonal packing's spacing at this density, and its rows' height.
            let spacing = (2.0 / (3f32.sqrt() * density)).sqrt();
            let rows = ((size.y / (spacing * 3f32.sqrt() / 2.0)).round() as usize).clamp(1, n);
            let cols = n.div_ceil(rows);
            (0..n)
                .map(|k| {
                    let (c, r) = (k % cols, k / cols);
                    let shift = if r % 2 == 1 { 0.5 } else { 0.0 };
                    min + size
                        * Vec2::new(
                            (c as f32 + 0.25 + shift) / cols as f32,
                            (r as f32 + 0.5) / rows as f32,
                        )
                })
                .collect()
        }
        Placement::Rings { center, spacing } => {
            let mut out = vec![center];
            let mut ring = 1;
            while out.len() < n {
                let r = ring as f32 * spacing;
                let count = (std::f32::consts::TAU * ring as f32).floor() as usize;
                for k in 0..count.min(n - out.len()) {
                    let a = std::f32::consts::TAU * k as f32 / count as f32;
                    out.push(center + r * Vec2::new(a.cos(), a.sin()));
                }
                ring += 1;
            }
            out.truncate(n);
            out
        }
        Placement::Random { min, max } => {
            // Accepted points in cells one gap wide: a candidate is checked against the 3 x 3
            // cells about it, not against every point placed.
            let gap = 2.0 * group.radius + 0.05;
            let mut cells: std::collections::HashMap<(i64, i64), Vec<Vec2>> =
                std::collections::HashMap::new();
            let cell_of = |p: Vec2| ((p.x / gap).floor() as i64, (p.y / gap).floor() as i64);
            let mut out: Vec<Vec2> = Vec::with_capacity(n);
            let mut tries = 0;
            while out.len() < n {
                tries += 1;
                if tries > 200 * n + 1000 {
                    return Err(ScenarioError::NoRoom {
                        group: gi + 1,
                        count: n,
                    });
                }
                let p = min + (max - min) * Vec2::new(rng.unit(), rng.unit());
                let (cx, cz) = cell_of(p);
                let crowded = (-1..=1).any(|dx| {
                    (-1..=1).any(|dz| {
                        cells
                            .get(&(cx + dx, cz + dz))
                            .is_some_and(|c| c.iter().any(|q| (*q - p).length() < gap))
                    })
                });
                if crowded || obstacles.blocks(p, group.radius + 0.05) {
                    continue;
                }
                cells.entry((cx, cz)).or_default().push(p);
                out.push(p);
            }
            out
        }
    })
}

fn first_goal(group: &Group, start: Vec2, obstacles: &Obstacles, draws: &mut Draws) -> Vec2 {
    match &group.goals {
        Goals::Antipode { center } => 2.0 * *center - start,
        Goals::Point(p) => *p,
        Goals::Shift(by) => start + *by,
        Goals::Heading(direction) => start + *direction * HEADING_AHEAD,
        Goals::Waypoints(points) => points[0].aim(start, group.radius),
        Goals::Wander { min, max, .. } => random_point(*min, *max, group.radius, obstacles, draws),
    }
}

/// The fixed goal points of a group, to check against the obstacles.
fn goal_points(goals: &Goals) -> Vec<Vec2> {
    match goals {
        Goals::Point(p) => vec![*p],
        Goals::Waypoints(points) => points.iter().map(|w| w.at).collect(),
        _ => Vec::new(),
    }
}

fn random_point(
    min: Vec2,
    max: Vec2,
    radius: f32,
    obstacles: &Obstacles,
    draws: &mut Draws,
) -> Vec2 {
    for _ in 0..64 {
        let p = min + (max - min) * Vec2::new(draws.unit(), draws.unit());
        if !obstacles.blocks(p, radius + 0.1) {
            return p;
        }
    }
    (min + max) / 2.0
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
