//! Clips: one timeline of key times and, per key, a pose of every joint.
//!
//! All agents playing a clip share its keys, and a sample finds its key interval once for all
//! joints. Formats with a timeline per channel (glTF) are merged onto the union of their key
//! times before they become a `Clip`.

use crate::anim::interp::Interpolation;
use crate::anim::skeleton::{Skeleton, MAX_REACH};
use crate::anim::transform::Transform;

/// A checked clip: made only by [`Clip::new`] (increasing finite key times, one finite pose
/// of every joint per key, normalised rotations), changed only by methods that keep that so.
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    name: String,
    /// Name of the skeleton the clip animates; its joint count is `joint_count`.
    skeleton: String,
    /// Looping clips wrap at `duration()`; others hold their last key after it.
    looping: bool,
    /// Metres per second the character travels when it plays at rate 1 (0 for clips in place).
    ground_speed: f32,
    /// Rotation interpolation per joint.
    interpolation: Vec<Interpolation>,
    key_times: Vec<f32>,
    /// Key-major: `poses[k * joint_count + j]` is joint `j` at key `k`.
    poses: Vec<Transform>,
    joint_count: usize,
}

/// The most joint poses (keys times joints) a clip may hold: 16M poses are 640 MB, far beyond
/// any real clip, and a bound on what a small file can make crowd allocate.
const MAX_POSES: usize = 1 << 24;
/// Key times beyond this many seconds (11 days) are refused: f32 time loses its milliseconds
/// there.
pub const MAX_TIME: f32 = 1e6;
/// Faster than this (m/s) is no walker or runner: a clip in the wrong units.
pub const MAX_GROUND_SPEED: f32 = 100.0;

/// Checks that `keys` keys of `joints` joints fit in [`MAX_POSES`], before they are made.
pub fn check_size(keys: usize, joints: usize) -> Result<(), ClipError> {
    match keys.checked_mul(joints) {
        Some(poses) if poses <= MAX_POSES => Ok(()),
        _ => Err(ClipError::TooManyPoses { keys, joints }),
    }
}

/// Why clip data is not a valid clip. Keys are numbered from 1, as people count them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClipError {
    #[error("the clip has no keys")]
    NoKeys,
    #[error("a looping clip needs at least two keys (the last one closes the cycle)")]
    LoopNeedsTwoKeys,
    #[error(
        "key {key} has time {time}, which is not a finite number of seconds within {MAX_TIME}"
    )]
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
    #[error("joint '{joint}' reaches farther than {MAX_REACH} units from the skeleton's origin (its largest offset, {offset}, is at key {key}): are the keys in the right units?")]
    OutOfReach {
        joint: String,
        key: usize,
        offset: f32,
    },
    #[error("{keys} keys of {joints} joints are more than the {MAX_POSES} poses crowd holds in a clip; resample it to fewer keys")]
    TooManyPoses { keys: usize, joints: usize },
    #[error("{got} interpolation modes for a skeleton of {expected} joints")]
    InterpolationCount { got: usize, expected: usize },
    #[error("ground speed {0} is not a number of m/s from 0 to {MAX_GROUND_SPEED}")]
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
        if !(0.0..=MAX_GROUND_SPEED).contains(&ground_speed) {
            return Err(ClipError::GroundSpeed(ground_speed));
        }
        check_size(keys.len(), joint_count)?;
        let mut key_times = Vec::with_capacity(keys.len());
        let mut poses = Vec::with_capacity(keys.len() * joint_count);
        for (index, (time, pose)) in keys.into_iter().enumerate() {
            let key = index + 1;
            if !(time.is_finite() && time.abs() <= MAX_TIME) {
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
                let joint = joint + 1;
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

    pub fn name(&self) -> &str {
        &self.name
    }

    /// The name of the skeleton the clip animates.
    pub fn skeleton_name(&self) -> &str {
        &self.skeleton
    }

    /// Looping clips wrap at [`Clip::duration`]; others hold their last key after it.
    pub fn looping(&self) -> bool {
        self.looping
    }

    /// Makes the clip loop or not; a loop needs two keys (the last closes the cycle).
    pub fn set_looping(&mut self, looping: bool) -> Result<(), ClipError> {
        if looping && self.key_count() < 2 {
            return Err(ClipError::LoopNeedsTwoKeys);
        }
        self.looping = looping;
        Ok(())
    }

    /// Metres per second the character travels when it plays at rate 1 (0 for clips in place).
    pub fn ground_speed(&self) -> f32 {
        self.ground_speed
    }

    pub fn set_ground_speed(&mut self, speed: f32) -> Result<(), ClipError> {
        if !(0.0..=MAX_GROUND_SPEED).contains(&speed) {
            return Err(ClipError::GroundSpeed(speed));
        }
        self.ground_speed = speed;
        Ok(())
    }

    /// Rotation interpolation of each joint.
    pub fn interpolation(&self) -> &[Interpolation] {
        &self.interpolation
    }

    pub fn set_interpolation(&mut self, joint: usize, mode: Interpolation) {
        self.interpolation[joint] = mode;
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

    /// Checks that every joint stays within [`MAX_REACH`] of the origin in every pose the clip
    /// can make, keys and everything between them (see [`Skeleton::first_out_of_reach`]).
    pub fn check_reach(&self, skeleton: &Skeleton) -> Result<(), ClipError> {
        let (offsets, scales, widest) = self.joint_extremes();
        match skeleton.first_out_of_reach(&offsets, &scales) {
            None => Ok(()),
            Some(j) => Err(ClipError::OutOfReach {
                joint: skeleton.joints()[j].name.clone(),
                key: widest[j] + 1,
                offset: offsets[j],
            }),
        }
    }

    /// For each joint, the largest length of its offset and the largest scale it takes over
    /// the keys (and so over every pose between them), and the key with the longest offset.
    pub fn joint_extremes(&self) -> (Vec<f32>, Vec<f32>, Vec<usize>) {
        let n = self.joint_count;
        let mut offsets = vec![0.0f32; n];
        let mut scales = vec![0.0f32; n];
        let mut widest = vec![0; n];
        for (i, t) in self.poses.iter().enumerate() {
            let j = i % n;
            let offset = t.translation.length();
            if offset > offsets[j] {
                offsets[j] = offset;
                widest[j] = i / n;
            }
            scales[j] = scales[j].max(t.scale.abs().max_element());
        }
        (offsets, scales, widest)
    }

    /// Time of the last key: the loop period of a looping clip.
    pub fn duration(&self) -> f32 {
        *self.key_times.last().expect("a clip has at least one key")
    }
}
