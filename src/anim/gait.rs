//! A gait: the clips a character moves with (idle, walk, run, ...), each at the ground speed it
//! covers, and how a speed becomes their weights and rates, in the manner of ozz-animation's
//! blend sample. Cyclic clips carry sync points (the times their feet come down), so that the
//! clips of a blend are sampled at one gait phase and their footfalls line up although their
//! cycles last different times.

use crate::anim::clip::Clip;
use crate::anim::skeleton::Skeleton;

/// The last part of a stance, as a fraction of the cycle, over which a planted foot's hold
/// eases off before it lifts.
pub const RELEASE: f32 = 0.08;

/// When each foot comes down in a cyclic clip, in clip-local seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyncPoints {
    pub left_down: f32,
    pub right_down: f32,
}

/// A clip of a gait.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitClip {
    /// Index into the clips the gait was made with.
    pub clip: usize,
    /// Metres per second the clip covers at rate 1.
    pub speed: f32,
    /// Sync points: every moving clip has them; a clip in place (idle) has none.
    pub sync: Option<SyncPoints>,
    /// The clip's cycle, seconds.
    pub duration: f32,
    /// The fraction of a cycle each foot spends on the ground, from its footfall (0 for a clip
    /// in place, whose feet never lift).
    pub stance: f32,
}

/// Why clips do not make a gait.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GaitError {
    #[error("the gait has no clip")]
    Empty,
    #[error("clip '{clip}' covers {speed} m/s; a clip in place covers 0, a moving one at least 0.05 m/s")]
    BadSpeed { clip: String, speed: f32 },
    #[error("clips '{first}' and '{second}' both cover {speed} m/s; give each clip its own speed")]
    SameSpeed {
        first: String,
        second: String,
        speed: f32,
    },
    #[error("clip '{clip}' moves ({speed} m/s) but does not loop: the clips of a moving gait are cycles")]
    NotCyclic { clip: String, speed: f32 },
    #[error("no sync point found in clip '{clip}': {why}; declare them in the clip file with <sync left-foot-down=\"S\" right-foot-down=\"S\"/>")]
    NoSync { clip: String, why: String },
    #[error(
        "the gait's rates must satisfy 0.05 <= min-rate <= 1 <= max-rate <= 4, not {min} and {max}"
    )]
    Rates { min: f32, max: f32 },
    #[error("the gait needs a moving clip (a speed above 0)")]
    NoMovingClip,
}

/// The slowest rate a gait may play a moving clip at: slower, its cycle would last minutes.
pub const MIN_RATE: f32 = 0.05;
/// The slowest speed a moving clip may cover, m/s: a twentieth of a stroll.
pub const MIN_MOVING_SPEED: f32 = 0.05;

/// The clips of a gait, slowest first, and the rates a clip may be played at.
#[derive(Debug, Clone, PartialEq)]
pub struct Gait {
    clips: Vec<GaitClip>,
    /// The slowest moving clip plays down to this rate before the gait blends into standing.
    min_rate: f32,
    /// The fastest clip plays up to this rate; faster speeds are clamped.
    max_rate: f32,
}

/// One clip's part in a blend at some speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitLayer {
    /// Index into the gait's clips.
    pub gait_clip: usize,
    pub weight: f32,
    /// Playback rate: clip seconds per second.
    pub rate: f32,
}

/// The blend a speed asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitBlend {
    /// One or two layers; the weights add up to 1.
    pub layers: [Option<GaitLayer>; 2],
    /// The speed the blend covers (the asked speed, clamped to the gait's range).
    pub speed: f32,
    /// Seconds of one blended gait cycle (0 when standing still).
    pub cycle: f32,
}

impl Gait {
    /// A gait of `(clip index, speed, sync points, stance fraction)` for `clips`, with the
    /// rates' limits.
    pub fn new(
        clips: &[Clip],
        members: Vec<(usize, f32, Option<SyncPoints>, f32)>,
        min_rate: f32,
        max_rate: f32,
    ) -> Result<Gait, GaitError> {
        if !((MIN_RATE..=1.0).contains(&min_rate) && (1.0..=4.0).contains(&max_rate)) {
            return Err(GaitError::Rates {
                min: min_rate,
                max: max_rate,
            });
        }
        let mut gait: Vec<GaitClip> = Vec::with_capacity(members.len());
        for (clip, speed, sync, stance) in members {
            let c = &clips[clip];
            if !(speed.is_finite() && (speed == 0.0 || speed >= MIN_MOVING_SPEED)) {
                return Err(GaitError::BadSpeed {
                    clip: c.name().to_string(),
                    speed,
                });
            }
            if speed > 0.0 && !c.looping() {
                return Err(GaitError::NotCyclic {
                    clip: c.name().to_string(),
                    speed,
                });
            }
            if speed > 0.0 && sync.is_none() {
                return Err(GaitError::NoSync {
                    clip: c.name().to_string(),
                    why: "a moving clip needs them".into(),
                });
            }
            if let Some(other) = gait.iter().find(|g| g.speed == speed) {
                return Err(GaitError::SameSpeed {
                    first: clips[other.clip].name().to_string(),
                    second: c.name().to_string(),
                    speed,
                });
            }
            gait.push(GaitClip {
                clip,
                speed,
                sync,
                duration: c.duration(),
                stance: stance.clamp(0.0, 1.0),
            });
        }
        if gait.is_empty() {
            return Err(GaitError::Empty);
        }
        if gait.iter().all(|g| g.speed == 0.0) {
            return Err(GaitError::NoMovingClip);
        }
        gait.sort_by(|a, b| a.speed.total_cmp(&b.speed));
        Ok(Gait {
            clips: gait,
            min_rate,
            max_rate,
        })
    }

    pub fn clips(&self) -> &[GaitClip] {
        &self.clips
    }

    /// The slowest rate of the slowest moving clip, before the gait blends into standing.
    pub fn min_rate(&self) -> f32 {
        self.min_rate
    }

    /// The fastest rate of the fastest clip.
    pub fn max_rate(&self) -> f32 {
        self.max_rate
    }

    /// The fastest speed the gait covers.
    pub fn max_speed(&self) -> f32 {
        self.clips.last().map_or(0.0, |c| c.speed * self.max_rate)
    }

    /// Weights and rates for `speed` (m/s): between two moving clips, the weights for which
    /// the blended stride covers the speed, each clip stretched to the blended cycle; below
    /// the slowest moving clip, that clip slows down to the minimum rate and then blends into
    /// the clip in place (if the gait has one) by weight; above the fastest, it speeds up to the
    /// maximum rate, beyond which the speed is clamped.
    pub fn blend_at(&self, speed: f32) -> GaitBlend {
        let speed = if speed.is_finite() {
            speed.clamp(0.0, self.max_speed())
        } else {
            0.0
        };
        // Clips are sorted by speed, no two alike and none below 0: the one in place, if
        // any, comes first.
        let standing = (self.clips[0].speed == 0.0).then_some(0);
        let slowest = standing.map_or(0, |s| s + 1);
        let fastest = self.clips.len() - 1;
        let alone = |i: usize, rate: f32| {
            let c = &self.clips[i];
            GaitBlend {
                layers: [
                    Some(GaitLayer {
                        gait_clip: i,
                        weight: 1.0,
                        rate,
                    }),
                    None,
                ],
                speed: c.speed * rate,
                cycle: c.duration / rate,
            }
        };
        let slow = &self.clips[slowest];
        if speed < slow.speed * self.min_rate {
            // Standing blends in by weight; the moving clip keeps its slowest rate and cycle.
            let weight = speed / (slow.speed * self.min_rate);
            let walking = GaitLayer {
                gait_clip: slowest,
                weight,
                rate: self.min_rate,
            };
            return match standing {
                Some(s) => GaitBlend {
                    layers: [
                        Some(GaitLayer {
                            gait_clip: s,
                            weight: 1.0 - weight,
                            rate: 1.0,
                        }),
                        Some(walking),
                    ],
                    speed,
                    cycle: slow.duration / self.min_rate,
                },
                None => GaitBlend {
                    speed: slow.speed * self.min_rate,
                    ..alone(slowest, self.min_rate)
                },
            };
        }
        if speed <= slow.speed {
            return alone(slowest, speed / slow.speed);
        }
        let fast = &self.clips[fastest];
        if speed >= fast.speed {
            return alone(fastest, speed / fast.speed);
        }
        let upper = (slowest + 1..=fastest)
            .find(|&i| speed <= self.clips[i].speed)
            .expect("between the slowest and fastest");
        let pair = [upper - 1, upper];
        let (a, b) = (&self.clips[pair[0]], &self.clips[pair[1]]);
        // Weight of b such that (1-w) a.speed a.d + w b.speed b.d = speed ((1-w) a.d + w b.d).
        let w = a.duration * (speed - a.speed)
            / (b.duration * (b.speed - speed) + a.duration * (speed - a.speed));
        let cycle = (1.0 - w) * a.duration + w * b.duration;
        GaitBlend {
            layers: [
                Some(GaitLayer {
                    gait_clip: pair[0],
                    weight: 1.0 - w,
                    rate: a.duration / cycle,
                }),
                Some(GaitLayer {
                    gait_clip: pair[1],
                    weight: w,
                    rate: b.duration / cycle,
                }),
            ],
            speed,
            cycle,
        }
    }

    /// For each foot (left, right) at gait phase `phase` in `blend`: the weight with which it
    /// is held on the ground, or `None` in the air. A foot is down for the blended stance
    /// fraction of the cycle from its footfall, held fully until the last [`RELEASE`] of it,
    /// where the hold eases off to lift-off. Standing (the clip in place blended in, below the
    /// slowest moving clip's slowest rate), both feet are down: blended with standing, a
    /// moving clip's swing foot glides along the ground rather than lifting, so a standing
    /// body's feet step on their own (`sim::motion::STEP_AFTER`).
    pub fn contact(&self, blend: &GaitBlend, phase: f32) -> [Option<f32>; 2] {
        if self.stands(blend) {
            return [Some(1.0), Some(1.0)];
        }
        let moving = || {
            blend
                .layers
                .iter()
                .flatten()
                .filter(|l| self.clips[l.gait_clip].sync.is_some() && l.weight > 0.0)
        };
        let weight: f32 = moving().map(|l| l.weight).sum();
        let stance = moving()
            .map(|l| l.weight * self.clips[l.gait_clip].stance)
            .sum::<f32>()
            / weight;
        // Where the right foot comes down in the cycle, from the heaviest moving clip.
        let heaviest = moving()
            .max_by(|a, b| a.weight.total_cmp(&b.weight))
            .expect("a moving layer");
        let c = &self.clips[heaviest.gait_clip];
        let sync = c.sync.expect("moving layers have sync points");
        let right_offset = (sync.right_down - sync.left_down).rem_euclid(c.duration) / c.duration;
        let foot = |foot_phase: f32| {
            let p = foot_phase.rem_euclid(1.0);
            (p < stance).then(|| ((stance - p) / RELEASE).min(1.0))
        };
        [foot(phase), foot(phase - right_offset)]
    }

    /// Whether `blend` stands: a clip in place has weight in it (or it has no moving clip).
    pub fn stands(&self, blend: &GaitBlend) -> bool {
        let layers = || blend.layers.iter().flatten().filter(|l| l.weight > 0.0);
        layers().any(|l| self.clips[l.gait_clip].sync.is_none())
            || !layers().any(|l| self.clips[l.gait_clip].sync.is_some())
    }

    /// Clip-local time of gait clip `i` at gait phase `phase` (0..1 from its left foot down).
    pub fn clip_time(&self, i: usize, phase: f32) -> f32 {
        let c = &self.clips[i];
        let start = c.sync.map_or(0.0, |s| s.left_down);
        let t = start + phase.rem_euclid(1.0) * c.duration;
        t - (t / c.duration).floor() * c.duration
    }
}

/// Finds the sync points of a cyclic clip from its feet: a foot comes down at the end of its
/// swing, when it is farthest forward of the root (+Z, the way characters face and clips travel
/// once in place). A foot that moves less than 5 cm forward and back does not step.
pub fn find_sync_points(skeleton: &Skeleton, clip: &Clip) -> Result<SyncPoints, String> {
    let (left, right) = skeleton.feet().ok_or(
        "the skeleton has no left and right foot joints (names with left/right or l_/r_ and ankle, foot or toe)",
    )?;
    let (times, frames) = sample_cycle(skeleton, clip);
    let samples = times.len();
    let down = |j: usize| -> Option<f32> {
        let forward: Vec<f32> = frames
            .iter()
            .map(|f| f[j].w_axis.z - f[0].w_axis.z)
            .collect();
        let (lo, hi) = forward
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &z| {
                (lo.min(z), hi.max(z))
            });
        let farthest = (0..samples).max_by(|&a, &b| forward[a].total_cmp(&forward[b]))?;
        (hi - lo >= 0.05).then_some(times[farthest])
    };
    match (down(left), down(right)) {
        (Some(left_down), Some(right_down)) => Ok(SyncPoints {
            left_down,
            right_down,
        }),
        _ => Err("a foot does not step (it moves less than 5 cm forward and back)".into()),
    }
}

/// The fraction of a cycle a foot stays on the ground: from its footfall to the moment it is
/// farthest behind the root, where it lifts off (averaged over both feet).
pub fn find_stance(skeleton: &Skeleton, clip: &Clip, sync: &SyncPoints) -> f32 {
    let Some((left, right)) = skeleton.feet() else {
        return 0.0;
    };
    let (times, frames) = sample_cycle(skeleton, clip);
    let samples = times.len();
    let lift = |j: usize| {
        let back = (0..samples)
            .min_by(|&a, &b| {
                let z = |i: usize| frames[i][j].w_axis.z - frames[i][0].w_axis.z;
                z(a).total_cmp(&z(b))
            })
            .unwrap_or(0);
        times[back]
    };
    let span = clip.duration() - clip.key_times()[0];
    let fraction = |down: f32, up: f32| (up - down).rem_euclid(span) / span;
    (fraction(sync.left_down, lift(left)) + fraction(sync.right_down, lift(right))) / 2.0
}

/// The clip's model-space poses at 480 even times over its cycle, and the times.
fn sample_cycle(skeleton: &Skeleton, clip: &Clip) -> (Vec<f32>, Vec<Vec<glam::Mat4>>) {
    let samples = 480;
    let t0 = clip.key_times()[0];
    let span = clip.duration() - t0;
    let times: Vec<f32> = (0..samples)
        .map(|i| t0 + span * i as f32 / samples as f32)
        .collect();
    let frames = crate::anim::poses::model_poses(skeleton, clip, &times);
    (times, frames)
}
