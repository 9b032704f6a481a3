//! crowd: keyframe animation of crowds.
//!
//! The layers, each a folder: `anim` (the CPU animation model and reference), `sim` (the
//! crowd and its locomotion), `asset` (file formats and outputs) have no GPU dependency; `vk`
//! is the Vulkan backend, `render` the GPU passes over a crowd, `viewer` the interactive
//! window.

// Every unsafe block says why it is sound; CI's clippy -D warnings holds this.
#![warn(clippy::undocumented_unsafe_blocks, clippy::missing_safety_doc)]

pub mod anim;
pub mod asset;
pub mod error;
pub mod render;
pub mod sim;
pub mod viewer;
pub mod vk;

pub use error::{Error, Result};
