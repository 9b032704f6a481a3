//! The command line's parts shared by several commands.

pub mod bench;
pub mod values;
