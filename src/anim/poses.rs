//! The `crowd poses` output: model-space joint matrices of one character at clip-local times,
//! as JSON. Outside tools read this format, so it is a contract:
//! `{"joints": [names], "parents": [index or -1], "frames": [{"time": t, "model": [[16 floats]]}]}`
//! with each matrix column-major.

use glam::Mat4;

use crate::anim::clip::Clip;
use crate::anim::sampling::{clip_local_time, LocalToModelJob, SamplingJob};
use crate::anim::skeleton::Skeleton;
use crate::anim::transform::Transform;

/// Model-space matrices of every joint at each clip-local time (looping clips wrap).
pub fn model_poses(skeleton: &Skeleton, clip: &Clip, times: &[f32]) -> Vec<Vec<Mat4>> {
    let mut locals = vec![Transform::IDENTITY; skeleton.len()];
    times
        .iter()
        .map(|&t| {
            let mut model = vec![Mat4::IDENTITY; skeleton.len()];
            SamplingJob {
                clip,
                time: clip_local_time(clip, t),
                output: &mut locals,
            }
            .run()
            .expect("one local per joint");
            LocalToModelJob {
                skeleton,
                input: &locals,
                root: Mat4::IDENTITY,
                output: &mut model,
            }
            .run()
            .expect("one matrix per joint");
            model
        })
        .collect()
}
