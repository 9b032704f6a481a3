//! A crowd that walks: every member a body whose motion state follows a desired velocity on
//! one gait ([`crate::sim::motion`]), stepped at a fixed time step, its feet locked. Each
//! member's desired velocity comes from its steering: held (set from outside: the viewer's
//! keys) or the speed wave (speeds that rise and fall over time, on a ring around the centre).
//! The GPU runs the same steps in the same order (`render::motion`).

use glam::{Mat4, Vec2};

use crate::anim::clip::Clip;
use crate::anim::crowd::{default_ground_size, SplitMix64};
use crate::anim::gait::Gait;
use crate::anim::skeleton::Skeleton;
use crate::sim::motion::{looks_for_steps, pose, Feet, GaitScratch, MotionLimits, MotionState};

/// Seconds from one crest of the speed wave to the next.
pub const WAVE_PERIOD: f32 = 16.0;

/// Where a member's desired velocity comes from, each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Steering {
    /// The velocity last set with [`Walkers::set_desired`].
    Held,
    Wave(Wave),
}

/// A desired speed that rises from standing to `peak` and falls back, once a
/// [`WAVE_PERIOD`], along a ring around the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wave {
    /// m/s at the crest.
    pub peak: f32,
    /// Where in the wave the member starts, 0..1.
    pub phase: f32,
    /// The ring the member keeps to, metres from the origin.
    pub radius: f32,
    /// +1 anticlockwise seen from above, -1 clockwise.
    pub sense: f32,
}

impl Wave {
    /// The desired velocity at `position` and `time`: along the ring, turned towards it when
    /// off it, at a speed that stands still through the wave's trough and holds its peak
    /// through the crest. The compute shader (`shaders/motion.wgsl`, `wave_velocity`) does
    /// the same.
    pub fn velocity(&self, position: Vec2, time: f32) -> Vec2 {
        let tau = std::f32::consts::TAU;
        let swell = 0.5 - 0.5 * (tau * (time / WAVE_PERIOD + self.phase)).cos();
        let level = (1.3 * swell - 0.15).clamp(0.0, 1.0);
        let r = position.length();
        let out = if r > 1e-3 { position / r } else { Vec2::X };
        let along = Vec2::new(-out.y, out.x) * self.sense;
        let direction = (along + out * (0.5 * (self.radius - r)).clamp(-1.0, 1.0)).normalize();
        direction * (self.peak * level)
    }
}

/// Why members cannot walk together.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WalkersError {
    #[error("{states} states and {steering} steerings: give one of each per member")]
    Lengths { states: usize, steering: usize },
    #[error("the time step is {0} s; give one above 0 and at most 0.1 s")]
    TimeStep(f32),
    #[error("bodies cannot walk a periodic corridor yet (their held feet would stay at the end they left by); simulate it without bodies")]
    Periodic,
}

/// A crowd of bodies on one gait.
#[derive(Clone)]
pub struct Walkers {
    skeleton: Skeleton,
    clips: Vec<Clip>,
    gait: Gait,
    limits: MotionLimits,
    dt: f32,
    states: Vec<MotionState>,
    desired: Vec<Vec2>,
    steering: Vec<Steering>,
    ground_size: f32,
    /// Steps taken so far: which members look for a foot to step ([`looks_for_steps`]).
    steps: u64,
}

impl Walkers {
    /// Members in `states`, each steered by its `steering`, standing still until the first
    /// step gives them a desired velocity, within the default motion limits.
    pub fn new(
        skeleton: Skeleton,
        clips: Vec<Clip>,
        gait: Gait,
        dt: f32,
        states: Vec<MotionState>,
        steering: Vec<Steering>,
        ground_size: f32,
    ) -> Result<Walkers, WalkersError> {
        if states.len() != steering.len() {
            return Err(WalkersError::Lengths {
                states: states.len(),
                steering: steering.len(),
            });
        }
        if !(dt > 0.0 && dt <= 0.1) {
            return Err(WalkersError::TimeStep(dt));
        }
        Ok(Walkers {
            skeleton,
            clips,
            gait,
            limits: MotionLimits::default(),
            dt,
            desired: vec![Vec2::ZERO; states.len()],
            states,
            steering,
            ground_size,
            steps: 0,
        })
    }

    /// `humans` members from `seed` on the speed wave, on rings over the default ground, all
    /// going the same way round; a fifth stroll (peaks of 0.8 to 1.4 m/s), half walk briskly
    /// or jog (up to 2.8 m/s), the rest run (up to 4.2 m/s). They start at random points of
    /// the wave, at its speed there, and of their gait.
    pub fn wave(
        skeleton: Skeleton,
        clips: Vec<Clip>,
        gait: Gait,
        humans: usize,
        seed: u64,
        dt: f32,
    ) -> Result<Walkers, WalkersError> {
        let ground_size = default_ground_size(humans);
        let (inner, outer) = (3.0f32, ground_size / 2.0 - 2.0);
        let mut rng = SplitMix64(seed);
        let mut states = Vec::with_capacity(humans);
        let mut steering = Vec::with_capacity(humans);
        for _ in 0..humans {
            let radius = (inner * inner + rng.unit() * (outer * outer - inner * inner)).sqrt();
            let angle = rng.range(0.0, std::f32::consts::TAU);
            let position = Vec2::new(angle.cos(), angle.sin()) * radius;
            let kind = rng.unit();
            let peak = if kind < 0.2 {
                rng.range(0.8, 1.4)
            } else if kind < 0.7 {
                rng.range(1.4, 2.8)
            } else {
                rng.range(2.8, 4.2)
            };
            let wave = Wave {
                peak,
                phase: rng.unit(),
                radius,
                sense: 1.0,
            };
            let along = wave.velocity(position, 0.0);
            let heading = if along.length() > 0.0 {
                along.x.atan2(along.y)
            } else {
                // Standing at the trough: face along the ring all the same.
                (-position.y).atan2(position.x)
            };
            // Already at the wave's speed, so that the first frame shows the crowd in motion.
            let mut state = MotionState::at(position, heading);
            state.speed = along.length().min(gait.max_speed());
            state.phase = rng.unit();
            states.push(state);
            steering.push(Steering::Wave(wave));
        }
        Walkers::new(skeleton, clips, gait, dt, states, steering, ground_size)
    }

    /// One step of every member: its desired velocity from its steering, then the motion
    /// step, then its feet locked ([`MotionState::lock_feet`]).
    pub fn step(&mut self, scratch: &mut GaitScratch) {
        for (i, ((state, desired), steering)) in self
            .states
            .iter_mut()
            .zip(&mut self.desired)
            .zip(&self.steering)
            .enumerate()
        {
            if let Steering::Wave(wave) = steering {
                *desired = wave.velocity(state.position, state.time);
            }
            let moved = state.step(*desired, &self.gait, &self.limits, self.dt);
            *state = moved.lock_feet(
                state,
                &self.skeleton,
                &self.clips,
                &self.gait,
                self.dt,
                looks_for_steps(i, self.steps),
                scratch,
            );
        }
        self.steps += 1;
    }

    /// Puts every member in the given states (one per member, as recorded or read back from
    /// the GPU): posing is a pure function of them.
    pub fn set_states(&mut self, states: Vec<MotionState>) {
        assert_eq!(states.len(), self.states.len(), "one state per member");
        self.states = states;
    }

    /// Member `i`'s state, to move it (a simulation pushing bodies apart).
    pub fn state_mut(&mut self, i: usize) -> &mut MotionState {
        &mut self.states[i]
    }

    /// Holds member `i` to `velocity` from the next step on.
    pub fn set_desired(&mut self, i: usize, velocity: Vec2) {
        self.steering[i] = Steering::Held;
        self.desired[i] = velocity;
    }

    /// World matrices of member `i`, its held feet reached.
    pub fn pose(&self, i: usize, scratch: &mut GaitScratch, out: &mut [Mat4]) {
        pose(
            &self.skeleton,
            &self.clips,
            &self.gait,
            &self.states[i],
            Feet::Held,
            scratch,
            out,
        );
    }

    /// Every member's world matrices, member-major, as the GPU writes them.
    pub fn poses(&self) -> Vec<Mat4> {
        let joints = self.skeleton.len();
        let mut out = vec![Mat4::IDENTITY; self.len() * joints];
        let mut scratch = GaitScratch::new(&self.skeleton);
        for (i, pose) in out.chunks_mut(joints).enumerate() {
            self.pose(i, &mut scratch, pose);
        }
        out
    }

    pub fn len(&self) -> usize {
        self.states.len()
    }

    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    pub fn clips(&self) -> &[Clip] {
        &self.clips
    }

    pub fn gait(&self) -> &Gait {
        &self.gait
    }

    pub fn limits(&self) -> &MotionLimits {
        &self.limits
    }

    /// Seconds a step lasts.
    pub fn dt(&self) -> f32 {
        self.dt
    }

    pub fn states(&self) -> &[MotionState] {
        &self.states
    }

    pub fn desired(&self) -> &[Vec2] {
        &self.desired
    }

    pub fn steering(&self) -> &[Steering] {
        &self.steering
    }

    /// Side of the square ground the members walk on, centred on the origin, metres.
    pub fn ground_size(&self) -> f32 {
        self.ground_size
    }
}
