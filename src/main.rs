use std::process::ExitCode;

use anyhow::Result;
use clap::{Parser, Subcommand};

mod cli;

use cli::{
    bench, encode, export, gait, inspect, poses, render, simulate, study, sweep, values, verify,
    view,
};

/// Keyframe crowd animation: quaternion slerp and forward kinematics for thousands of humans.
#[derive(Parser)]
#[command(name = "crowd", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    Inspect(inspect::InspectArgs),
    Poses(poses::PosesArgs),
    Verify(verify::VerifyArgs),
    Bench(bench::BenchArgs),
    View(view::ViewArgs),
    Render(render::RenderArgs),
    Encode(encode::EncodeArgs),
    Join(encode::JoinArgs),
    Export(export::ExportArgs),
    Gait(gait::GaitArgs),
    Simulate(simulate::SimulateArgs),
    Study(study::StudyArgs),
    Sweep(sweep::SweepArgs),
}

fn main() -> ExitCode {
    if let Some(message) = values::overlong_argument() {
        eprintln!("error: {message}");
        return ExitCode::from(2);
    }
    let cli = Cli::parse();
    match run(&cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        // A reader that stops early (`crowd poses ... | head`) is not an error.
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn run(command: &Command) -> Result<()> {
    match command {
        Command::Inspect(args) => inspect::run(args),
        Command::Poses(args) => poses::run(args),
        Command::Verify(args) => verify::run(args),
        Command::Bench(args) => bench::command(args),
        Command::View(args) => view::run(args),
        Command::Render(args) => render::run(args),
        Command::Encode(args) => encode::run(args),
        Command::Join(args) => encode::join(args),
        Command::Export(args) => export::run(args),
        Command::Gait(args) => gait::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Study(args) => study::run(args),
        Command::Sweep(args) => sweep::run(args),
    }
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
