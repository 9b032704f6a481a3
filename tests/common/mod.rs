//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use glam::{Mat4, Quat};

/// A fresh folder under the system's temporary folder, unique to this test process and name.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("crowd-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create a temporary folder");
    dir
}

/// Angle in radians between two rotations (0 for `q` and `-q`), in f64 from the relative
/// rotation's vector and scalar parts: accurate for small angles, where `acos(dot)` is not.
pub fn angle_between(a: Quat, b: Quat) -> f64 {
    let r = a.as_dquat().conjugate() * b.as_dquat();
    2.0 * r.xyz().length().atan2(r.w.abs())
}

/// Largest deviation of a matrix's upper 3x3 from orthonormal (with scale 1).
pub fn orthonormal_error(m: &Mat4) -> f32 {
    let r = glam::Mat3::from_mat4(*m);
    let should_be_identity = r.transpose() * r;
    (should_be_identity - glam::Mat3::IDENTITY)
        .to_cols_array()
        .iter()
        .fold(0.0f32, |a, v| a.max(v.abs()))
}

pub fn repo_path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}
