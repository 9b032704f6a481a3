//! The command line: one file per command, each command's options a `clap::Args` struct that
//! its `run` takes whole, and the options and checks several commands share.

pub mod args;
pub mod bench;
pub mod gait;
pub mod inspect;
pub mod poses;
pub mod render;
pub mod simulate;
pub mod values;
pub mod verify;
pub mod view;
