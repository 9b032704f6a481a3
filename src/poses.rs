//! The `crowd poses` output: model-space joint matrices of one character at clip-local times,
//! as JSON. Outside tools read this format, so it is a contract:
//! `{"joints": [names], "parents": [index or -1], "frames": [{"time": t, "model": [[16 floats]]}]}`
//! with each matrix column-major.

use std::io::{self, Write};

use glam::{Mat4, Vec2};

use crate::clip::Clip;
use crate::crowd::{Agent, Crowd};
use crate::gpu::{AnimatePass, GpuContext, GpuError};
use crate::sampling::{clip_local_time, LocalToModelJob, SamplingJob};
use crate::skeleton::Skeleton;
use crate::transform::Transform;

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

/// The same matrices as [`model_poses`], computed by the GPU compute pass: one agent at the
/// origin with no locomotion, playing the clip from its start at rate 1.
pub fn gpu_model_poses(
    ctx: &GpuContext,
    skeleton: &Skeleton,
    clip: &Clip,
    times: &[f32],
) -> Result<Vec<Vec<Mat4>>, GpuError> {
    let mut in_place = clip.clone();
    in_place.ground_speed = 0.0;
    let crowd = Crowd {
        skeleton: skeleton.clone(),
        clips: vec![in_place],
        agents: vec![Agent {
            clip: 0,
            phase: 0.0,
            rate: 1.0,
            start: Vec2::ZERO,
            heading: 0.0,
            scale: 1.0,
            blend: None,
        }],
        ground_size: 1.0,
    };
    let mut pass = AnimatePass::new(ctx, &crowd, true)?;
    let frames = times
        .iter()
        .map(|&t| {
            pass.dispatch(ctx, t, true)?;
            Ok(pass.world_matrices())
        })
        .collect();
    pass.destroy(ctx);
    frames
}

/// Writes the JSON document. Numbers are printed as the shortest decimal that reads back as the
/// same f32.
pub fn write_json(
    out: &mut impl Write,
    skeleton: &Skeleton,
    times: &[f32],
    frames: &[Vec<Mat4>],
) -> io::Result<()> {
    let names: Vec<String> = skeleton
        .joints
        .iter()
        .map(|j| serde_json::Value::from(j.name.as_str()).to_string())
        .collect();
    let parents: Vec<String> = skeleton
        .parent_indices()
        .iter()
        .map(i32::to_string)
        .collect();
    // JSON has no infinity or NaN: such a matrix is an error, not output.
    for (time, model) in times.iter().zip(frames) {
        if let Some(j) = model.iter().position(|m| !m.is_finite()) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!(
                    "joint '{}' at time {time} s has a matrix that is not finite",
                    skeleton.joints[j].name
                ),
            ));
        }
    }
    writeln!(out, "{{")?;
    writeln!(out, "  \"joints\": [{}],", names.join(", "))?;
    writeln!(out, "  \"parents\": [{}],", parents.join(", "))?;
    writeln!(out, "  \"frames\": [")?;
    for (f, (time, model)) in times.iter().zip(frames).enumerate() {
        writeln!(out, "    {{\"time\": {}, \"model\": [", number(*time))?;
        for (j, m) in model.iter().enumerate() {
            let cols: Vec<String> = m.to_cols_array().iter().map(|&v| number(v)).collect();
            let comma = if j + 1 < model.len() { "," } else { "" };
            writeln!(out, "      [{}]{comma}", cols.join(", "))?;
        }
        let comma = if f + 1 < frames.len() { "," } else { "" };
        writeln!(out, "    ]}}{comma}")?;
    }
    writeln!(out, "  ]")?;
    writeln!(out, "}}")
}

fn number(v: f32) -> String {
    // `-0` is valid JSON but reads oddly; every value written is finite.
    if v == 0.0 {
        "0".to_string()
    } else {
        format!("{v}")
    }
}
