//! Bodies that follow a desired velocity: each agent has a state (position, heading, speed,
//! gait phase) integrated at a fixed time step, the speed moving towards the desired one at a
//! bounded acceleration and the heading turning towards it at a bounded rate, as a person's
//! do. The pose is a pure function of the state: the gait's blend at the state's speed,
//! sampled at its phase.

use glam::{Mat4, Quat, Vec2, Vec3};

use crate::anim::blending::{blend_joint, BlendLayer, BlendingJob};
use crate::anim::clip::Clip;
use crate::anim::gait::{Gait, GaitBlend};
use crate::anim::ik::TwoBoneIkJob;
use crate::anim::sampling::{
    clip_local_time, key_interval, sample_joint, LocalToModelJob, SamplingJob,
};
use crate::anim::skeleton::Skeleton;
use crate::anim::transform::Transform;

/// How fast a body may change its motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionLimits {
    /// m/s^2, speeding up and slowing down alike.
    pub acceleration: f32,
    /// Radians a second.
    pub turn_rate: f32,
}

impl Default for MotionLimits {
    /// A person's: 2.5 m/s^2 and 270 degrees a second.
    fn default() -> MotionLimits {
        MotionLimits {
            acceleration: 2.5,
            turn_rate: 270f32.to_radians(),
        }
    }
}

/// A body turns towards a desired velocity at its full rate from this speed up (m/s), and in
/// proportion below it: a standing body is not spun round by the perturbation that breaks
/// ORCA's symmetries or by a jam's creeping (its planted feet slid at up to 1 m/s as it
/// turned 9 degrees a step, back and forth).
pub const TURN_FULL_SPEED: f32 = 0.05;

/// An agent's motion at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionState {
    /// On the ground (x, z), metres.
    pub position: Vec2,
    /// Radians about +Y; 0 faces +Z.
    pub heading: f32,
    /// m/s along the heading.
    pub speed: f32,
    /// Gait phase in [0, 1): 0 at the left foot coming down.
    pub phase: f32,
    /// Seconds since the start, for clips in place (standing), which keep their own time.
    pub time: f32,
    /// Where each foot (left, right) is held, from when it came down until it lifts; `None`
    /// in the air, or when feet are not locked.
    pub locks: [Option<Vec3>; 2],
    /// Each foot's (left, right) step ([`MotionState::lock_feet`]): standing, how far through a
    /// step it is, in (0, 1), 0 when not stepping; walking, what is left (1 down to 0) of a
    /// hold carried over from standing, fading as the gait lifts the foot.
    pub steps: [f32; 2],
}

impl MotionState {
    pub fn at(position: Vec2, heading: f32) -> MotionState {
        MotionState {
            position,
            heading,
            speed: 0.0,
            phase: 0.0,
            time: 0.0,
            locks: [None, None],
            steps: [0.0; 2],
        }
    }

    /// Unit direction of the heading on the ground (x, z).
    pub fn direction(&self) -> Vec2 {
        Vec2::new(self.heading.sin(), self.heading.cos())
    }

    /// One step of `dt` seconds towards the `desired` velocity (x, z), in this order: speed,
    /// heading, position (at the new speed and heading), phase (at the new speed's cycle).
    pub fn step(&self, desired: Vec2, gait: &Gait, limits: &MotionLimits, dt: f32) -> MotionState {
        let wanted = desired.length().min(gait.max_speed());
        let dv = (wanted - self.speed).clamp(-limits.acceleration * dt, limits.acceleration * dt);
        let speed = (self.speed + dv).max(0.0);
        let mut heading = self.heading;
        if desired.length() > 1e-6 {
            let target = desired.x.atan2(desired.y);
            let turn = wrap_angle(target - heading);
            // Slower than TURN_FULL_SPEED, in proportion.
            let rate = limits.turn_rate * (desired.length() / TURN_FULL_SPEED).min(1.0);
            let max_turn = rate * dt;
            heading = wrap_angle(heading + turn.clamp(-max_turn, max_turn));
        }
        let direction = Vec2::new(heading.sin(), heading.cos());
        let blend = gait.blend_at(speed);
        let phase = if blend.cycle > 0.0 {
            (self.phase + dt / blend.cycle).rem_euclid(1.0)
        } else {
            self.phase
        };
        MotionState {
            position: self.position + direction * (speed * dt),
            heading,
            speed,
            phase,
            time: self.time + dt,
            locks: self.locks,
            steps: self.steps,
        }
    }

    /// The locks after this step of `dt` seconds: a foot that has come down is held where the
    /// clips put it (its ankle in the pose of this state without locks), a foot that is held
    /// stays held, a foot in the air is free. A standing body (its gait blending in the clip
    /// in place, below the slowest walk) holds both feet and steps them ([`STEP_AFTER`]), looking
    /// for a foot to step only where `looks` ([`looks_for_steps`]); one that sets off (`before`
    /// this step it stood) lets go of a foot the gait has in the air over [`HOLD_FADE`], not
    /// at once.
    #[allow(clippy::too_many_arguments)]
    pub fn lock_feet(
        &self,
        before: &MotionState,
        skeleton: &Skeleton,
        clips: &[Clip],
        gait: &Gait,
        dt: f32,
        looks: bool,
        scratch: &mut GaitScratch,
    ) -> MotionState {
        let stood = gait.stands(&before.blend(gait));
        self.lock_feet_with(skeleton, gait, stood, looks, dt, |ankle| {
            unlocked_ankle(skeleton, clips, gait, self, scratch, ankle)
        })
    }

    /// The locks after this step, with `ankle(j)` the unlocked world position of ankle `j`:
    /// made when a foot comes down (twice a cycle) and, standing, where it looks for a step
    /// and while a foot steps.
    fn lock_feet_with(
        &self,
        skeleton: &Skeleton,
        gait: &Gait,
        stood: bool,
        looks: bool,
        dt: f32,
        mut ankle: impl FnMut(usize) -> Vec3,
    ) -> MotionState {
        let Some(feet) = skeleton.feet() else {
            return *self;
        };
        let feet = [feet.0, feet.1];
        let blend = self.blend(gait);
        let contact = gait.contact(&blend, self.phase);
        let mut locks = self.locks;
        for (k, joint) in feet.into_iter().enumerate() {
            locks[k] = match (contact[k], locks[k]) {
                (None, _) => None,
                (Some(_), Some(held)) => Some(held),
                (Some(_), None) => Some(ankle(joint)),
            };
        }
        let mut state = MotionState { locks, ..*self };
        if gait.stands(&blend) {
            state.step_feet(looks, dt, |k| ankle(feet[k]));
            return state;
        }
        for (k, hold) in contact.into_iter().enumerate() {
            // Walking, `steps` is what is left of a hold carried over from standing.
            let left = if stood { 1.0 } else { self.steps[k] } - dt / HOLD_FADE;
            let carried = hold.is_none() && self.locks[k].is_some() && left > 0.0;
            if carried {
                state.locks[k] = self.locks[k];
            }
            state.steps[k] = if carried { left } else { 0.0 };
        }
        state
    }

    /// A standing body's steps: a held foot that the clips' foot (`spot(k)` for foot `k`,
    /// world) has left more than [`STEP_AFTER`] behind steps to it, one foot at a time, the
    /// farther first, over [`STEP_TIME`]; a step begins only where the body `looks`. Its hold
    /// moves towards the spot as [`step_travel`] has it, and holds still while it lowers.
    /// (Landing ahead of the spot, where a creeping body is going, leaves the foot out of the
    /// standing leg's reach.)
    fn step_feet(&mut self, looks: bool, dt: f32, mut spot: impl FnMut(usize) -> Vec3) {
        let away = |lock: Option<Vec3>, spot: Vec3| {
            lock.map_or(0.0, |p| Vec2::new(spot.x - p.x, spot.z - p.z).length())
        };
        let mut stepping = self.steps.map(|t| t > 0.0);
        let mut spots = [None; 2];
        if stepping == [false; 2] {
            if !looks {
                return;
            }
            let both = [spot(0), spot(1)];
            let far = [away(self.locks[0], both[0]), away(self.locks[1], both[1])];
            let k = if far[1] > far[0] { 1 } else { 0 };
            if far[k] <= STEP_AFTER {
                return;
            }
            stepping[k] = true;
            spots = both.map(Some);
        }
        for k in 0..2 {
            let (Some(held), true) = (self.locks[k], stepping[k]) else {
                continue;
            };
            let goal = spots[k].unwrap_or_else(|| spot(k));
            let from = self.steps[k];
            let to = (from + dt / STEP_TIME).min(1.0);
            // The share of the way left that this stretch covers: with a spot that holds
            // still, the foot is at the ease of the step's progress from where it lifted.
            let (was, now) = (step_travel(from), step_travel(to));
            let share = if was >= 1.0 {
                0.0
            } else if now >= 1.0 {
                1.0
            } else {
                (now - was) / (1.0 - was)
            };
            self.locks[k] = Some(held + (goal - held) * share);
            self.steps[k] = if to >= 1.0 { 0.0 } else { to };
        }
    }

    /// The gait's blend at this state's speed.
    pub fn blend(&self, gait: &Gait) -> GaitBlend {
        gait.blend_at(self.speed)
    }

    /// World to model space: the position to subtract, then the rotation (the inverse of
    /// [`MotionState::placement`]).
    pub fn to_model(&self) -> (Vec3, Quat) {
        (
            Vec3::new(self.position.x, 0.0, self.position.y),
            Quat::from_rotation_y(-self.heading),
        )
    }

    /// The root placement: on the ground at the position, turned to the heading.
    pub fn placement(&self) -> Mat4 {
        Mat4::from_rotation_translation(
            Quat::from_rotation_y(self.heading),
            Vec3::new(self.position.x, 0.0, self.position.y),
        )
    }
}

/// How far along the ground a standing body's step has carried the foot at `progress` (0..1
/// of [`STEP_TIME`]): none while it lifts, eased (smoothstep) over the middle of the step
/// ([`STEP_MOVES`]), all of it while it lowers, so that a foot moves only well clear of the
/// ground.
pub fn step_travel(progress: f32) -> f32 {
    let (start, end) = STEP_MOVES;
    let t = ((progress - start) / (end - start)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// `a` in (-pi, pi].
fn wrap_angle(a: f32) -> f32 {
    let tau = std::f32::consts::TAU;
    let a = a.rem_euclid(tau);
    if a > std::f32::consts::PI {
        a - tau
    } else {
        a
    }
}

/// The farthest a held foot stays from where the clips put it, metres.
pub const MAX_HOLD: f32 = 0.2;

/// A standing body steps a held foot once the clips' foot is this far from it, metres: people
/// in a queue or a jam shuffle, or stand, their feet planted, and step when their body has
/// moved on from a foot (or turned on it), not slide it.
pub const STEP_AFTER: f32 = 0.12;

/// Seconds over which a body setting off lets go of a held foot that its gait has in the air:
/// let go at once, the foot would jump to the clips' (up to [`STEP_AFTER`] and more).
pub const HOLD_FADE: f32 = 0.15;

/// A standing body looks for a foot to step one step in this many: the look samples both legs'
/// chains, dearer than the rest of the step.
pub const STEP_LOOK_EVERY: u64 = 4;

/// Members look in turns by groups of this many (consecutive indices): the GPU's workgroups,
/// so that a group of lanes samples the legs' chains together rather than on every step where
/// any of its members stands.
pub const STEP_LOOK_GROUP: usize = 64;

/// Whether member `member` of a crowd, at step `step` (0 the first), looks for a foot to step
/// if it stands ([`MotionState::lock_feet`]).
pub fn looks_for_steps(member: usize, step: u64) -> bool {
    ((member / STEP_LOOK_GROUP) as u64 + step) % STEP_LOOK_EVERY == 0
}

/// Seconds a standing body's step lasts.
pub const STEP_TIME: f32 = 0.3;

/// How high a standing body's step lifts the foot at its middle, metres.
pub const STEP_LIFT: f32 = 0.05;

/// The part of a standing body's step (0..1) over which the foot moves along the ground:
/// lifted at least 2.9 cm from start to end ([`STEP_LIFT`] x sin(pi t)).
pub const STEP_MOVES: (f32, f32) = (0.2, 0.75);

/// Scratch space for [`pose`]: one local pose per layer and one blended, and a leg's chain
/// of joints for [`MotionState::lock_feet`].
pub struct GaitScratch {
    layers: [Vec<Transform>; 2],
    blended: Vec<Transform>,
    rest: Vec<Transform>,
    chain: Vec<usize>,
    /// `false` samples each clip at its own time instead of the gait phase (the state's time,
    /// each clip at its own rate 1): the plain weight blend of unsynchronised clips, the
    /// baseline that phase sync is measured against.
    pub phase_sync: bool,
}

impl GaitScratch {
    pub fn new(skeleton: &Skeleton) -> GaitScratch {
        let n = skeleton.len();
        GaitScratch {
            layers: [vec![Transform::IDENTITY; n], vec![Transform::IDENTITY; n]],
            blended: vec![Transform::IDENTITY; n],
            rest: skeleton.rest_pose(),
            chain: Vec::with_capacity(n),
            phase_sync: true,
        }
    }
}

/// Reaches each held foot of a body in `state` by two-bone IK on its leg (hip, knee, ankle),
/// with the weight its contact gives, in `model`: the body's model-space matrices (as
/// [`pose_model`] makes them). IK runs in model space, where positions are small, so that its
/// rounding does not grow with the distance from the origin. Feet that are not held are left
/// as the clips put them.
fn hold_feet(skeleton: &Skeleton, gait: &Gait, state: &MotionState, model: &mut [Mat4]) {
    if state.locks == [None, None] {
        return;
    }
    let Some((left, right)) = skeleton.feet() else {
        return;
    };
    let blend = state.blend(gait);
    let stands = gait.stands(&blend);
    let contact = gait.contact(&blend, state.phase);
    let to_model = state.to_model();
    for (k, ankle) in [left, right].into_iter().enumerate() {
        let Some(target) = state.locks[k] else {
            continue;
        };
        // Standing, a step lifts the foot; setting off, a hold carried over fades.
        let (weight, lift) = match contact[k] {
            Some(weight) if stands => (
                weight,
                STEP_LIFT * (std::f32::consts::PI * state.steps[k]).sin(),
            ),
            Some(weight) => (weight, 0.0),
            None if state.steps[k] > 0.0 => (state.steps[k], 0.0),
            None => continue,
        };
        let joints = skeleton.joints();
        let Some(knee) = joints[ankle].parent else {
            continue;
        };
        let Some(hip) = joints[knee].parent else {
            continue;
        };
        // Held on the ground where it came down; its height still follows the clips (heel to
        // toe), lifted while a standing body steps it.
        let on_ground = to_model.1 * (Vec3::new(target.x, 0.0, target.z) - to_model.0);
        let height = model[ankle].w_axis.y + lift;
        // A body that turns on a held foot carries the clips' foot away from it; past
        // MAX_HOLD the held foot is dragged along (it pivots), so that letting it go at
        // lift-off does not snap it across.
        let clips_foot = Vec3::new(model[ankle].w_axis.x, 0.0, model[ankle].w_axis.z);
        let on_ground = clips_foot + (on_ground - clips_foot).clamp_length_max(MAX_HOLD);
        TwoBoneIkJob {
            skeleton,
            start: hip,
            mid: knee,
            end: ankle,
            target: Vec3::new(on_ground.x, height, on_ground.z),
            weight,
            world: model,
        }
        .run();
    }
}

/// Each layer of the gait's blend at `state`: its clip, the clip-local time it is sampled at
/// (the gait phase's, or with `phase_sync` off and for clips in place the state's own time)
/// and its weight.
fn layer_samples<'a>(
    clips: &'a [Clip],
    gait: &Gait,
    state: &MotionState,
    phase_sync: bool,
) -> [Option<(&'a Clip, f32, f32)>; 2] {
    state.blend(gait).layers.map(|layer| {
        let layer = layer?;
        let member = &gait.clips()[layer.gait_clip];
        let clip = &clips[member.clip];
        let time = match member.sync {
            Some(_) if phase_sync => gait.clip_time(layer.gait_clip, state.phase),
            _ => clip_local_time(clip, state.time),
        };
        Some((clip, time, layer.weight))
    })
}

/// The world position of joint `ankle` in [`pose`] of `state` with its feet free, by the same
/// arithmetic down the chain from the root to it alone (sampled, blended and multiplied out
/// in the same order, so the same bits): what [`MotionState::lock_feet`] holds a foot at, and,
/// standing, steps it to every step.
fn unlocked_ankle(
    skeleton: &Skeleton,
    clips: &[Clip],
    gait: &Gait,
    state: &MotionState,
    scratch: &mut GaitScratch,
    ankle: usize,
) -> Vec3 {
    let spans = layer_samples(clips, gait, state, scratch.phase_sync).map(|layer| {
        layer.map(|(clip, time, weight)| (clip, key_interval(clip.key_times(), time), weight))
    });
    scratch.chain.clear();
    let mut joint = Some(ankle);
    while let Some(j) = joint {
        scratch.chain.push(j);
        joint = skeleton.joints()[j].parent;
    }
    // Root first, each joint's parent the one before it.
    let mut model = Mat4::IDENTITY;
    for &j in scratch.chain.iter().rev() {
        let samples = spans.each_ref().map(|span| {
            span.as_ref()
                .map(|(clip, span, weight)| (sample_joint(clip, span, j), *weight))
        });
        let local = blend_joint(
            samples.iter().flatten().map(|(t, w)| (t, *w)),
            &scratch.rest[j],
        );
        model *= local.to_mat4();
    }
    (state.placement() * model).w_axis.truncate()
}

/// Model-space matrices of a body in `state`, the feet not held: each layer of the gait's
/// blend sampled at the state's phase (clips in place at the state's time), blended.
pub fn pose_model(
    skeleton: &Skeleton,
    clips: &[Clip],
    gait: &Gait,
    state: &MotionState,
    scratch: &mut GaitScratch,
    out: &mut [Mat4],
) {
    let mut weights = [0.0f32; 2];
    for (k, layer) in layer_samples(clips, gait, state, scratch.phase_sync)
        .into_iter()
        .enumerate()
    {
        let Some((clip, time, weight)) = layer else {
            continue;
        };
        SamplingJob {
            clip,
            time,
            output: &mut scratch.layers[k],
        }
        .run()
        .expect("scratch space holds every joint");
        weights[k] = weight;
    }
    let layers = [
        BlendLayer {
            pose: &scratch.layers[0],
            weight: weights[0],
        },
        BlendLayer {
            pose: &scratch.layers[1],
            weight: weights[1],
        },
    ];
    BlendingJob {
        layers: &layers,
        rest: &scratch.rest,
        output: &mut scratch.blended,
    }
    .run()
    .expect("scratch space holds every joint, weights in 0..1");
    LocalToModelJob {
        skeleton,
        input: &scratch.blended,
        root: Mat4::IDENTITY,
        output: out,
    }
    .run()
    .expect("output holds every joint");
}

/// Model-space matrices to world space at the state's placement.
pub fn place(state: &MotionState, matrices: &mut [Mat4]) {
    let placement = state.placement();
    for m in matrices {
        *m = placement * *m;
    }
}

/// Whether a pose reaches the feet a state holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feet {
    /// Its held feet reached by [`hold_feet`].
    Held,
    /// As the clips put them; [`MotionState::lock_feet`] finds the feet to hold from this.
    Free,
}

/// World matrices of a body in `state`: [`pose_model`], with `feet` held or free, placed.
pub fn pose(
    skeleton: &Skeleton,
    clips: &[Clip],
    gait: &Gait,
    state: &MotionState,
    feet: Feet,
    scratch: &mut GaitScratch,
    out: &mut [Mat4],
) {
    pose_model(skeleton, clips, gait, state, scratch, out);
    if feet == Feet::Held {
        hold_feet(skeleton, gait, state, out);
    }
    place(state, out);
}
