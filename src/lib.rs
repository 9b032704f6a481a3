//! crowd: keyframe animation of crowds.
//!
//! The layers, each a folder: `anim` (the CPU animation model and reference), `sim` (the
//! crowd and its locomotion), `asset` (file formats and outputs) have no GPU dependency; `vk`
//! is the Vulkan backend, `render` the GPU passes over a crowd, `viewer` the interactive
//! window.

pub mod anim;
pub mod asset;
pub mod error;
pub mod render;
pub mod sim;
pub mod viewer;
pub mod vk;

pub use error::{Error, Result};
