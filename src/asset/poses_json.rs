//! The `crowd poses` output as JSON. Outside tools read this format, so it is a contract:
//! `{"joints": [names], "parents": [index or -1], "frames": [{"time": t, "model": [[16 floats]]}]}`
//! with each matrix column-major.

use std::io::{self, Write};

use glam::Mat4;

use crate::anim::skeleton::Skeleton;

/// Writes the JSON document. Numbers are printed as the shortest decimal that reads back as the
/// same f32.
pub fn write_json(
    out: &mut impl Write,
    skeleton: &Skeleton,
    times: &[f32],
    frames: &[Vec<Mat4>],
) -> io::Result<()> {
    let names: Vec<String> = skeleton
        .joints()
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
                    skeleton.joints()[j].name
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
