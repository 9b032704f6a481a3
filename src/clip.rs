//! Clips: one timeline of key times and, per key, a pose of every joint.
//!
//! All agents playing a clip share its keys, and a sample finds its key interval once for all
//! joints. Formats with a timeline per channel (glTF) are merged onto the union of their key
//! times before they become a `Clip`.

use crate::interp::Interpolation;
use crate::transform::Transform;

#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    pub name: String,
    /// Name of the skeleton the clip animates; its joint count is `joint_count`.
    pub skeleton: String,
    /// Looping clips wrap at `duration()`; others hold their last key after it.
    pub looping: bool,
    /// Metres per second the character travels when it plays at rate 1 (0 for clips in place).
    pub ground_speed: f32,
    /// Rotation interpolation per joint.
    pub interpolation: Vec<Interpolation>,
    key_times: Vec<f32>,
    /// Key-major: `poses[k * joint_count + j]` is joint `j` at key `k`.
    poses: Vec<Transform>,
    joint_count: usize,
}

/// Why clip data is not a valid clip. Keys are 0-based.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClipError {
    #[error("the clip has no keys")]
    NoKeys,
    #[error("a looping clip needs at least two keys (the last one closes the cycle)")]
    LoopNeedsTwoKeys,
    #[error("key {key} has time {time}, which is not a finite number")]
    TimeNotFinite { key: usize, time: f32 },
    #[error("key {key} at {time} s does not come after key {} at {previous} s", key - 1)]
    TimesNotIncreasing {
        key: usize,
        time: f32,
        previous: f32,
    },
    #[error("key {key} holds {got} joint poses, the skeleton has {expected} joints")]
    PoseCount {
        key: usize,
        got: usize,
        expected: usize,
    },
    #[error("key {key}, joint {joint}: a pose value is not a finite number")]
    PoseNotFinite { key: usize, joint: usize },
    #[error("{got} interpolation modes for a skeleton of {expected} joints")]
    InterpolationCount { got: usize, expected: usize },
    #[error("ground speed {0} is not a finite, non-negative number of m/s")]
    GroundSpeed(f32),
}

impl Clip {
    /// Builds a clip from key times and one pose per key (each `joint_count` long).
    /// Rotations are normalised here, so samplers may assume unit quaternions.
    pub fn new(
        name: impl Into<String>,
        skeleton: impl Into<String>,
        looping: bool,
        ground_speed: f32,
        interpolation: Vec<Interpolation>,
        keys: Vec<(f32, Vec<Transform>)>,
    ) -> Result<Clip, ClipError> {
        let joint_count = interpolation.len();
        if keys.is_empty() {
            return Err(ClipError::NoKeys);
        }
        if looping && keys.len() < 2 {
            return Err(ClipError::LoopNeedsTwoKeys);
        }
        if !ground_speed.is_finite() || ground_speed < 0.0 {
            return Err(ClipError::GroundSpeed(ground_speed));
        }
        let mut key_times = Vec::with_capacity(keys.len());
        let mut poses = Vec::with_capacity(keys.len() * joint_count);
        for (key, (time, pose)) in keys.into_iter().enumerate() {
            if !time.is_finite() {
                return Err(ClipError::TimeNotFinite { key, time });
            }
            if let Some(&previous) = key_times.last() {
                if time <= previous {
                    return Err(ClipError::TimesNotIncreasing {
                        key,
                        time,
                        previous,
                    });
                }
            }
            if pose.len() != joint_count {
                return Err(ClipError::PoseCount {
                    key,
                    got: pose.len(),
                    expected: joint_count,
                });
            }
            for (joint, mut t) in pose.into_iter().enumerate() {
                t.rotation = t.rotation.normalize();
                if !t.is_finite() {
                    return Err(ClipError::PoseNotFinite { key, joint });
                }
                poses.push(t);
            }
            key_times.push(time);
        }
        Ok(Clip {
            name: name.into(),
            skeleton: skeleton.into(),
            looping,
            ground_speed,
            interpolation,
            key_times,
            poses,
            joint_count,
        })
    }

    pub fn joint_count(&self) -> usize {
        self.joint_count
    }

    pub fn key_count(&self) -> usize {
        self.key_times.len()
    }

    pub fn key_times(&self) -> &[f32] {
        &self.key_times
    }

    /// The pose of every joint at key `k`.
    pub fn key_pose(&self, k: usize) -> &[Transform] {
        &self.poses[k * self.joint_count..(k + 1) * self.joint_count]
    }

    /// All key poses, key-major.
    pub fn poses(&self) -> &[Transform] {
        &self.poses
    }

    /// Calls `f` with the time and the root joint's transform (joint 0: skeletons are parents
    /// first) of every key, to change them.
    pub fn map_root(&mut self, mut f: impl FnMut(f32, &mut Transform)) {
        for (k, &t) in self.key_times.iter().enumerate() {
            f(t, &mut self.poses[k * self.joint_count]);
        }
    }

    /// Time of the last key: the loop period of a looping clip.
    pub fn duration(&self) -> f32 {
        *self.key_times.last().expect("a clip has at least one key")
    }
}
