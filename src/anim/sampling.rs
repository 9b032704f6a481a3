//! Sampling a clip and forward kinematics, as jobs in the manner of ozz-animation: a plain struct
//! of inputs and an output slice, validated, then run, with no allocation inside.

use glam::Mat4;

use crate::anim::clip::Clip;
use crate::anim::interp::{lerp, nlerp, slerp, step, Interpolation};
use crate::anim::skeleton::Skeleton;
use crate::anim::transform::Transform;

/// Why a job's inputs do not fit together.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum JobError {
    #[error("output holds {got} joints, {needed} are needed")]
    OutputSize { needed: usize, got: usize },
    #[error("input holds {got} joints, the skeleton has {needed}")]
    InputSize { needed: usize, got: usize },
}

/// Clip-local time of a clip played from `time` seconds: looping clips wrap into
/// `[0, duration)`; other clips are left as they are and the sampler holds their end keys.
pub fn clip_local_time(clip: &Clip, time: f32) -> f32 {
    if clip.looping() {
        let d = clip.duration();
        time - (time / d).floor() * d
    } else {
        time
    }
}

/// The two keys around a clip-local time and how far along between them it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyInterval {
    pub first: usize,
    pub second: usize,
    /// 0 at `first`, 1 at `second`.
    pub alpha: f32,
}

/// Finds the key interval holding `time`. Before the first key the first key holds, after the
/// last key the last key holds.
pub fn key_interval(key_times: &[f32], time: f32) -> KeyInterval {
    let last = key_times.len() - 1;
    // Number of keys at or before `time`; the shader runs the same binary search.
    let at_or_before = key_times.partition_point(|&k| k <= time);
    if at_or_before == 0 {
        return KeyInterval {
            first: 0,
            second: 0,
            alpha: 0.0,
        };
    }
    let first = at_or_before - 1;
    if first == last {
        return KeyInterval {
            first: last,
            second: last,
            alpha: 0.0,
        };
    }
    let (t0, t1) = (key_times[first], key_times[first + 1]);
    KeyInterval {
        first,
        second: first + 1,
        alpha: (time - t0) / (t1 - t0),
    }
}

/// Interpolates one joint between two keys with the joint's mode.
pub fn interpolate(a: &Transform, b: &Transform, alpha: f32, mode: Interpolation) -> Transform {
    match mode {
        Interpolation::Step => step(*a, *b, alpha),
        Interpolation::Slerp | Interpolation::Nlerp => Transform {
            translation: lerp(a.translation, b.translation, alpha),
            rotation: if mode == Interpolation::Slerp {
                slerp(a.rotation, b.rotation, alpha)
            } else {
                nlerp(a.rotation, b.rotation, alpha)
            },
            scale: lerp(a.scale, b.scale, alpha),
        },
    }
}

/// Samples a clip at a clip-local time (see [`clip_local_time`]) into local joint transforms.
pub struct SamplingJob<'a> {
    pub clip: &'a Clip,
    pub time: f32,
    pub output: &'a mut [Transform],
}

impl SamplingJob<'_> {
    pub fn validate(&self) -> Result<(), JobError> {
        if self.output.len() < self.clip.joint_count() {
            return Err(JobError::OutputSize {
                needed: self.clip.joint_count(),
                got: self.output.len(),
            });
        }
        Ok(())
    }

    pub fn run(self) -> Result<(), JobError> {
        self.validate()?;
        let clip = self.clip;
        let span = key_interval(clip.key_times(), self.time);
        for (j, out) in self.output[..clip.joint_count()].iter_mut().enumerate() {
            *out = sample_joint(clip, &span, j);
        }
        Ok(())
    }
}

/// Joint `j` of `clip` in the key interval `span` (as [`key_interval`] finds it): what
/// [`SamplingJob`] writes for it, for one joint alone.
pub fn sample_joint(clip: &Clip, span: &KeyInterval, j: usize) -> Transform {
    let (a, b) = (clip.key_pose(span.first), clip.key_pose(span.second));
    interpolate(&a[j], &b[j], span.alpha, clip.interpolation()[j])
}

/// Forward kinematics: local transforms to `root * model` matrices, walking the skeleton's
/// parents-first order. With `root` the identity the output is model space; with an agent's
/// placement it is world space.
pub struct LocalToModelJob<'a> {
    pub skeleton: &'a Skeleton,
    pub input: &'a [Transform],
    pub root: Mat4,
    pub output: &'a mut [Mat4],
}

impl LocalToModelJob<'_> {
    pub fn validate(&self) -> Result<(), JobError> {
        let needed = self.skeleton.len();
        if self.input.len() < needed {
            return Err(JobError::InputSize {
                needed,
                got: self.input.len(),
            });
        }
        if self.output.len() < needed {
            return Err(JobError::OutputSize {
                needed,
                got: self.output.len(),
            });
        }
        Ok(())
    }

    pub fn run(self) -> Result<(), JobError> {
        self.validate()?;
        for (j, joint) in self.skeleton.joints().iter().enumerate() {
            let parent = match joint.parent {
                Some(p) => self.output[p],
                None => self.root,
            };
            self.output[j] = parent * self.input[j].to_mat4();
        }
        Ok(())
    }
}

/// Model-space matrices of the skeleton's rest pose.
pub fn rest_model(skeleton: &Skeleton) -> Vec<Mat4> {
    let mut model = vec![Mat4::IDENTITY; skeleton.len()];
    LocalToModelJob {
        skeleton,
        input: &skeleton.rest_pose(),
        root: Mat4::IDENTITY,
        output: &mut model,
    }
    .run()
    .expect("sizes come from the skeleton");
    model
}
