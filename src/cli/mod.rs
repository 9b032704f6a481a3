//! The command line: one file per command, each command's options a `clap::Args` struct that
//! its `run` takes whole, and the options and checks several commands share.
//!
//! Commands print through [`say!`] and [`say_raw!`], which return an error where `println!`
//! would panic: a closed pipe ends the command quietly (see `main`), a full disk with a
//! message.

use std::io::Write as _;

/// `println!` that fails the command (with `?`) when standard output cannot be written.
macro_rules! say {
    () => {
        $crate::cli::write_out(format_args!("\n"))?
    };
    ($($arg:tt)*) => {
        $crate::cli::write_out(format_args!("{}\n", format_args!($($arg)*)))?
    };
}

/// `print!` that fails the command (with `?`) when standard output cannot be written.
macro_rules! say_raw {
    ($($arg:tt)*) => {
        $crate::cli::write_out(format_args!($($arg)*))?
    };
}

pub mod args;
pub mod bench;
pub mod chart;
pub mod encode;
pub mod export;
pub mod gait;
pub mod inspect;
pub mod poses;
pub mod render;
pub mod simulate;
pub mod study;
pub mod sweep;
pub mod values;
pub mod verify;
pub mod view;

/// Writes to standard output, flushing at once so that a full disk is reported where it
/// happens, not lost at exit.
fn write_out(args: std::fmt::Arguments) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_fmt(args)
        .and_then(|()| out.flush())
        .map_err(|e| anyhow::Error::new(e).context("cannot write to standard output"))
}
