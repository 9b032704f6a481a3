//! The crowd model: agents made from a seed, each playing a clip with its own phase, rate,
//! start, heading and body scale. Locomotion is stateless, so any frame can be computed alone.

use glam::{Mat4, Quat, Vec2, Vec3};

use crate::anim::blending::{BlendLayer, BlendingJob};
use crate::anim::clip::Clip;
pub use crate::anim::player::{ClipBlend, Player};
use crate::anim::sampling::{LocalToModelJob, SamplingJob};
use crate::anim::skeleton::Skeleton;
use crate::anim::transform::Transform;
use crate::error::{Error, Result};

/// One member of the crowd: how it plays its clips, and where it is. Its character faces +Z
/// in model space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Agent {
    pub player: Player,
    /// Root position at time 0 on the ground plane (x, z).
    pub start: Vec2,
    /// Radians about +Y; 0 walks towards +Z.
    pub heading: f32,
    /// Uniform body scale; it scales the stride, and so the ground speed, too.
    pub scale: f32,
}

impl Agent {
    /// Unit walking direction on the ground (x, z).
    pub fn direction(&self) -> Vec2 {
        Vec2::new(self.heading.sin(), self.heading.cos())
    }

    pub fn rotation(&self) -> Quat {
        Quat::from_rotation_y(self.heading)
    }
}

/// A checked crowd: made by [`Crowd::generate`] from a seed or [`Crowd::new`] from agents,
/// both of which check that every clip animates the skeleton and every agent plays a clip of
/// the crowd; changed only by [`Crowd::steer`].
#[derive(Debug, Clone)]
pub struct Crowd {
    skeleton: Skeleton,
    clips: Vec<Clip>,
    agents: Vec<Agent>,
    /// Side of the square ground, centred on the origin, in metres. Agents wrap around it.
    ground_size: f32,
    /// The skeleton's rest pose, for blends.
    rest: Vec<Transform>,
}

/// What to make a crowd of.
#[derive(Debug, Clone)]
pub struct CrowdConfig {
    pub humans: usize,
    pub seed: u64,
    /// Side of the square ground; `None` picks [`default_ground_size`].
    pub ground_size: Option<f32>,
}

impl CrowdConfig {
    /// `humans` agents from `seed` on the default ground.
    pub fn new(humans: usize, seed: u64) -> CrowdConfig {
        CrowdConfig {
            humans,
            seed,
            ground_size: None,
        }
    }

    /// The same crowd on a square ground of this side, in metres.
    pub fn with_ground_size(self, metres: f32) -> CrowdConfig {
        CrowdConfig {
            ground_size: Some(metres),
            ..self
        }
    }
}

impl Default for CrowdConfig {
    /// The demo's crowd: 1000 humans from seed 1 on the default ground.
    fn default() -> CrowdConfig {
        CrowdConfig::new(1000, 1)
    }
}

/// 60 m, or more for large crowds so that each agent keeps about 4 square metres.
pub fn default_ground_size(humans: usize) -> f32 {
    (2.0 * (humans as f32).sqrt()).max(60.0)
}

impl Crowd {
    /// A crowd of `config.humans` agents, each playing one of `clips` (chosen evenly at random),
    /// reproducible from the seed.
    pub fn generate(skeleton: Skeleton, clips: Vec<Clip>, config: &CrowdConfig) -> Result<Crowd> {
        let ground_size = config
            .ground_size
            .unwrap_or_else(|| default_ground_size(config.humans));
        let mut rng = SplitMix64(config.seed);
        let half = ground_size / 2.0;
        let clip_count = clips.len().max(1);
        let agents = (0..config.humans)
            .map(|_| {
                // Drawn in this order, so that a seed names the same crowd as before.
                let (clip, phase, rate) = (rng.below(clip_count), rng.unit(), rng.range(0.9, 1.1));
                Agent {
                    player: Player {
                        clip,
                        phase,
                        rate,
                        blend: None,
                    },
                    start: Vec2::new(rng.range(-half, half), rng.range(-half, half)),
                    heading: rng.range(0.0, std::f32::consts::TAU),
                    scale: rng.range(0.9, 1.1),
                }
            })
            .collect();
        Crowd::new(skeleton, clips, agents, ground_size)
    }

    /// A crowd of the given agents, checked: clips of the skeleton, agents that play them
    /// with finite, positive rates and scales, a positive ground size.
    pub fn new(
        skeleton: Skeleton,
        clips: Vec<Clip>,
        agents: Vec<Agent>,
        ground_size: f32,
    ) -> Result<Crowd> {
        if clips.is_empty() {
            return Err(Error::Invalid("a crowd needs at least one clip".into()));
        }
        if let Some(c) = clips.iter().find(|c| c.joint_count() != skeleton.len()) {
            return Err(Error::Invalid(format!(
                "clip '{}' animates {} joints, skeleton '{}' has {}",
                c.name(),
                c.joint_count(),
                skeleton.name(),
                skeleton.len()
            )));
        }
        if !(ground_size.is_finite() && ground_size > 0.0) {
            return Err(Error::Invalid(format!(
                "ground size {ground_size} must be a positive number of metres"
            )));
        }
        if let Some((i, a)) = agents.iter().enumerate().find(|(_, a)| {
            a.player.clip >= clips.len()
                || !(a.player.rate.is_finite() && a.player.rate > 0.0)
                || !(a.scale.is_finite() && a.scale > 0.0)
                || !(a.start.is_finite() && a.heading.is_finite() && a.player.phase.is_finite())
                || a.player.blend.is_some_and(|b| {
                    b.from_clip >= clips.len() || b.duration.is_nan() || b.duration <= 0.0
                })
        }) {
            return Err(Error::Invalid(format!(
                "agent {i} is not valid: {a:?} (clips 0 to {}, finite positive rate and scale)",
                clips.len() - 1
            )));
        }
        Ok(Crowd {
            rest: skeleton.rest_pose(),
            skeleton,
            clips,
            agents,
            ground_size,
        })
    }

    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    pub fn clips(&self) -> &[Clip] {
        &self.clips
    }

    pub fn agents(&self) -> &[Agent] {
        &self.agents
    }

    /// Side of the square ground, centred on the origin, in metres. Agents wrap around it.
    pub fn ground_size(&self) -> f32 {
        self.ground_size
    }

    /// The clip-local time of agent `i` at crowd time `t`.
    pub fn agent_clip_time(&self, i: usize, t: f32) -> f32 {
        self.agents[i].player.clip_time(&self.clips, t)
    }

    /// While agent `i` crossfades from its previous clip at time `t`: that clip, its clip-local
    /// time, and the weight of the current clip (0 at the start of the blend, 1 at its end).
    pub fn agent_blend(&self, i: usize, t: f32) -> Option<(usize, f32, f32)> {
        self.agents[i].player.blend(&self.clips, t)
    }

    /// The agent's root placement on the ground at time `t`: it walks along its heading at its
    /// clip's ground speed (times rate and scale), wrapping around the square ground.
    pub fn placement(&self, i: usize, t: f32) -> Mat4 {
        let a = &self.agents[i];
        let speed = self.clips[a.player.clip].ground_speed() * a.player.rate * a.scale;
        let p = wrap_square(a.start + a.direction() * (speed * t), self.ground_size);
        Transform {
            translation: Vec3::new(p.x, 0.0, p.y),
            rotation: a.rotation(),
            scale: Vec3::splat(a.scale),
        }
        .to_mat4()
    }

    /// Changes agent `i`'s heading, playback rate and clip at time `t` so that it carries on
    /// from where it is: its position and (for the same clip) its clip time stay continuous,
    /// and locomotion stays a function of time from there on. A new clip starts from its
    /// beginning and crossfades from the old one over [`CROSSFADE_SECONDS`].
    pub fn steer(&mut self, i: usize, t: f32, heading: f32, rate: f32, clip: usize) {
        let here = self.placement(i, t).w_axis;
        let old = self.agents[i];
        let clip_time = self.agent_clip_time(i, t);
        let blending = self.agent_blend(i, t).is_some();
        let a = &mut self.agents[i];
        if clip != old.player.clip {
            a.player.blend = Some(ClipBlend {
                from_clip: old.player.clip,
                from_phase: old.player.phase,
                from_rate: old.player.rate,
                start: t,
                duration: CROSSFADE_SECONDS,
            });
        } else if !blending {
            a.player.blend = None;
        }
        a.heading = heading.rem_euclid(std::f32::consts::TAU);
        a.player.rate = rate;
        let duration = self.clips[clip].duration();
        let resume = if clip == old.player.clip {
            clip_time
        } else {
            0.0
        };
        a.player.clip = clip;
        a.player.phase = (resume - t * rate) / duration;
        let speed = self.clips[clip].ground_speed() * rate * a.scale;
        a.start = Vec2::new(here.x, here.z) - a.direction() * (speed * t);
    }

    /// World matrices of agent `i` at time `t` into `out` (one per joint), using `scratch` for
    /// the sampled local transforms.
    pub fn animate_agent(&self, i: usize, t: f32, scratch: &mut AgentScratch, out: &mut [Mat4]) {
        let clip = &self.clips[self.agents[i].player.clip];
        SamplingJob {
            clip,
            time: self.agent_clip_time(i, t),
            output: &mut scratch.locals,
        }
        .run()
        .expect("scratch space holds every joint");
        if let Some((from, time, weight)) = self.agent_blend(i, t) {
            SamplingJob {
                clip: &self.clips[from],
                time,
                output: &mut scratch.from,
            }
            .run()
            .expect("scratch space holds every joint");
            let layers = [
                BlendLayer {
                    pose: &scratch.from,
                    weight: 1.0 - weight,
                },
                BlendLayer {
                    pose: &scratch.locals,
                    weight,
                },
            ];
            BlendingJob {
                layers: &layers,
                rest: &self.rest,
                output: &mut scratch.blended,
            }
            .run()
            .expect("scratch space holds every joint, weights in 0..1");
            std::mem::swap(&mut scratch.locals, &mut scratch.blended);
        }
        LocalToModelJob {
            skeleton: &self.skeleton,
            input: &scratch.locals,
            root: self.placement(i, t),
            output: out,
        }
        .run()
        .expect("output holds every joint");
    }

    /// World matrices of every joint of every agent at time `t`, agent-major. This is the CPU
    /// reference the GPU is checked against.
    pub fn animate(&self, t: f32) -> Vec<Mat4> {
        let joints = self.skeleton.len();
        let mut out = vec![Mat4::IDENTITY; joints * self.agents.len()];
        let mut scratch = AgentScratch::new(joints);
        for (i, chunk) in out.chunks_exact_mut(joints).enumerate() {
            self.animate_agent(i, t, &mut scratch, chunk);
        }
        out
    }
}

/// How long a switch of clips crossfades, in seconds.
pub const CROSSFADE_SECONDS: f32 = 0.3;

/// Space for sampling one agent: its clip's local transforms and, while it crossfades, the
/// previous clip's.
pub struct AgentScratch {
    locals: Vec<Transform>,
    from: Vec<Transform>,
    blended: Vec<Transform>,
}

impl AgentScratch {
    pub fn new(joints: usize) -> AgentScratch {
        AgentScratch {
            locals: vec![Transform::IDENTITY; joints],
            from: vec![Transform::IDENTITY; joints],
            blended: vec![Transform::IDENTITY; joints],
        }
    }
}

/// Wraps a ground position into the square `[-size/2, size/2)` on both axes.
pub fn wrap_square(p: Vec2, size: f32) -> Vec2 {
    let half = size / 2.0;
    let wrap = |v: f32| {
        let s = v + half;
        s - (s / size).floor() * size - half
    };
    Vec2::new(wrap(p.x), wrap(p.y))
}

/// SplitMix64: a seed names the same crowd on every platform and with every dependency version,
/// which a general-purpose RNG crate does not promise.
#[derive(Debug, Clone)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }

    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    /// A whole number below `n` (0 for `n` of 0).
    pub fn below(&mut self, n: usize) -> usize {
        (((self.next_u64() >> 32) * n as u64) >> 32) as usize
    }
}
