//! crowd: keyframe animation of crowds. The CPU model here (skeleton, clips, interpolation,
//! sampling, forward kinematics, crowd) has no GPU dependency and is the reference that the
//! Vulkan compute path is checked against.

pub mod assets;
pub mod bench;
pub mod clip;
pub mod crowd;
pub mod error;
pub mod fast;
pub mod format;
pub mod gpu;
pub mod interp;
pub mod locomotion;
pub mod output;
pub mod poses;
pub mod sampling;
pub mod scene;
pub mod skeleton;
pub mod transform;
pub mod verify;
pub mod view;

pub use error::{Error, Result};
