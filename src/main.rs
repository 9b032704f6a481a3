use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};

use crowd::assets;
use crowd::format::keyframes::KeyframeFile;
use crowd::skeleton::Skeleton;

/// Keyframe crowd animation: quaternion slerp and forward kinematics for thousands of humans.
#[derive(Parser)]
#[command(name = "crowd", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Summarise a skeleton or clip file.
    Inspect {
        /// A keyframe file (skeleton or clip), or a shipped clip's name (walk, run, greet, box, jump).
        file: String,
    },
    /// Print model-space joint matrices of one character as JSON.
    Poses {
        /// A clip file, or a shipped clip's name.
        clip: String,
        /// Clip-local times in seconds, comma-separated; looping clips wrap.
        #[arg(
            long,
            value_delimiter = ',',
            required = true,
            allow_negative_numbers = true
        )]
        times: Vec<f32>,
        /// Skeleton file to use instead of the one the clip names.
        #[arg(long)]
        skeleton: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // A reader that stops early (`crowd poses ... | head`) is not an error.
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Inspect { file } => inspect(&assets::clip_path(&file)),
        Command::Poses {
            clip,
            times,
            skeleton,
        } => poses(&assets::clip_path(&clip), &times, skeleton.as_deref()),
    }
}

fn load_skeleton_override(path: Option<&Path>) -> Result<Option<Skeleton>> {
    path.map(|p| assets::load_skeleton(p).map_err(Into::into))
        .transpose()
}

fn poses(clip_path: &Path, times: &[f32], skeleton: Option<&Path>) -> Result<()> {
    if let Some(t) = times.iter().find(|t| !t.is_finite()) {
        bail!("--times: {t} is not a finite number of seconds");
    }
    let skeleton = load_skeleton_override(skeleton)?;
    let (skeleton, clip) = assets::load_clip(clip_path, skeleton.as_ref())?;
    let frames = crowd::poses::model_poses(&skeleton, &clip, times);
    let mut out = std::io::stdout().lock();
    crowd::poses::write_json(&mut out, &skeleton, times, &frames)?;
    out.flush().context("writing to stdout")
}

fn inspect(path: &Path) -> Result<()> {
    match assets::load_keyframe_file(path)? {
        KeyframeFile::Skeleton(skeleton) => {
            print_skeleton(path, &skeleton);
            Ok(())
        }
        KeyframeFile::Clip(_) => {
            let (skeleton, clip) = assets::load_clip(path, None)?;
            println!("clip        {} ({})", clip.name, path.display());
            println!("skeleton    {} ({} joints)", skeleton.name, skeleton.len());
            println!("keys        {}", clip.key_count());
            println!("duration    {:.3} s", clip.duration());
            println!("loop        {}", if clip.looping { "yes" } else { "no" });
            println!("ground      {:.2} m/s", clip.ground_speed);
            let times: Vec<String> = clip.key_times().iter().map(|t| format!("{t:.3}")).collect();
            println!("key times   {}", times.join(" "));
            let mut modes: Vec<(&str, Vec<&str>)> = Vec::new();
            for (joint, mode) in skeleton.joints.iter().zip(&clip.interpolation) {
                match modes.iter_mut().find(|(m, _)| *m == mode.name()) {
                    Some((_, joints)) => joints.push(&joint.name),
                    None => modes.push((mode.name(), vec![&joint.name])),
                }
            }
            for (mode, joints) in modes {
                println!("{mode:<11} {}", joints.join(" "));
            }
            Ok(())
        }
    }
}

fn print_skeleton(path: &Path, skeleton: &Skeleton) {
    let rest = crowd::sampling::rest_model(skeleton);
    let height = skeleton
        .bone_corners(&rest)
        .map(|c| c.y)
        .fold(f32::MIN, f32::max);
    println!("skeleton    {} ({})", skeleton.name, path.display());
    println!("joints      {}", skeleton.len());
    println!(
        "height      {:.3} m (top of the highest bone box in the rest pose)",
        height
    );
    println!();
    println!(
        "{:>3}  {:<12} {:<12} {:>22}  bone size",
        "#", "joint", "parent", "offset"
    );
    for (i, j) in skeleton.joints.iter().enumerate() {
        let parent = j.parent.map_or("-", |p| skeleton.joints[p].name.as_str());
        let t = j.rest.translation;
        let bone = j.bone.map_or("-".to_string(), |b| {
            format!("{:.2} x {:.2} x {:.2}", b.size.x, b.size.y, b.size.z)
        });
        println!(
            "{i:>3}  {:<12} {:<12} {:>22}  {bone}",
            j.name,
            parent,
            format!("({:.2}, {:.2}, {:.2})", t.x, t.y, t.z)
        );
    }
}
