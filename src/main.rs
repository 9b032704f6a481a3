use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};

use crowd::assets;
use crowd::crowd::{Crowd, CrowdConfig};
use crowd::format::keyframes::KeyframeFile;
use crowd::gpu::animate::DispatchShape;
use crowd::gpu::{AnimatePass, GpuContext, GpuOptions};
use crowd::skeleton::Skeleton;
use crowd::verify::{self, Comparison};

/// Keyframe crowd animation: quaternion slerp and forward kinematics for thousands of humans.
#[derive(Parser)]
#[command(name = "crowd", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Vulkan options shared by the commands that use the GPU.
#[derive(clap::Args, Clone)]
struct GpuArgs {
    /// Vulkan device to use: the first whose name contains this (default: a real GPU if there
    /// is one, else lavapipe). Also CROWD_DEVICE.
    #[arg(long)]
    device: Option<String>,
    /// Turn on the Khronos validation layer with synchronization validation; any validation
    /// error makes the command fail. Also CROWD_VALIDATION=1.
    #[arg(long)]
    validation: bool,
}

impl GpuArgs {
    fn options(&self) -> GpuOptions {
        let env = GpuOptions::from_env();
        GpuOptions {
            validation: self.validation || env.validation,
            device: self.device.clone().or(env.device),
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Backend {
    Cpu,
    Gpu,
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
        /// Where to animate: the CPU reference or the Vulkan compute shader.
        #[arg(long, value_enum, default_value = "cpu")]
        backend: Backend,
        #[command(flatten)]
        gpu: GpuArgs,
    },
    /// Animate a crowd on the CPU and on the GPU and compare every joint matrix.
    Verify {
        /// Number of humans.
        #[arg(long, default_value_t = 1000)]
        humans: usize,
        /// Seed for the crowd's random parameters.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Crowd times in seconds, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "0,0.37,1.5,4.2,30")]
        times: Vec<f32>,
        /// Clips the crowd plays: shipped names or files, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "walk,run")]
        clips: Vec<String>,
        /// Dispatch shape: a thread per agent, or a thread per joint of each agent.
        #[arg(long, value_enum, default_value = "agent")]
        shape: Shape,
        #[command(flatten)]
        gpu: GpuArgs,
    },
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Shape {
    Agent,
    Joint,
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
            backend,
            gpu,
        } => poses(
            &assets::clip_path(&clip),
            &times,
            skeleton.as_deref(),
            backend,
            &gpu,
        ),
        Command::Verify {
            humans,
            seed,
            times,
            clips,
            shape,
            gpu,
        } => {
            let shape = match shape {
                Shape::Agent => DispatchShape::AgentPerThread,
                Shape::Joint => DispatchShape::JointPerThread,
            };
            verify(humans, seed, &times, &clips, shape, &gpu)
        }
    }
}

fn load_skeleton_override(path: Option<&Path>) -> Result<Option<Skeleton>> {
    path.map(|p| assets::load_skeleton(p).map_err(Into::into))
        .transpose()
}

fn check_times(times: &[f32]) -> Result<()> {
    match times.iter().find(|t| !t.is_finite()) {
        Some(t) => bail!("--times: {t} is not a finite number of seconds"),
        None => Ok(()),
    }
}

fn poses(
    clip_path: &Path,
    times: &[f32],
    skeleton: Option<&Path>,
    backend: Backend,
    gpu: &GpuArgs,
) -> Result<()> {
    check_times(times)?;
    let skeleton = load_skeleton_override(skeleton)?;
    let (skeleton, clip) = assets::load_clip(clip_path, skeleton.as_ref())?;
    let frames = match backend {
        Backend::Cpu => crowd::poses::model_poses(&skeleton, &clip, times),
        Backend::Gpu => {
            let ctx = GpuContext::new(&gpu.options())?;
            let frames = crowd::poses::gpu_model_poses(&ctx, &skeleton, &clip, times);
            check_validation(&ctx)?;
            frames?
        }
    };
    let mut out = std::io::stdout().lock();
    crowd::poses::write_json(&mut out, &skeleton, times, &frames)?;
    out.flush().context("writing to stdout")
}

fn check_validation(ctx: &GpuContext) -> Result<()> {
    match ctx.validation_errors() {
        0 => Ok(()),
        n => bail!("{n} Vulkan validation errors (printed above)"),
    }
}

fn verify(
    humans: usize,
    seed: u64,
    times: &[f32],
    clips: &[String],
    shape: DispatchShape,
    gpu: &GpuArgs,
) -> Result<()> {
    check_times(times)?;
    let (skeleton, clips) = assets::load_clips(clips).context("--clips")?;
    let config = CrowdConfig {
        humans,
        seed,
        ground_size: None,
    };
    let crowd = Crowd::generate(skeleton, clips, &config)?;
    let ctx = GpuContext::new(&gpu.options())?;
    println!(
        "device      {}{}",
        ctx.device_name(),
        if ctx.validation_enabled() {
            " (validation on)"
        } else {
            ""
        }
    );
    println!(
        "crowd       {} humans x {} joints, seed {seed}, ground {:.0} m",
        humans,
        crowd.skeleton.len(),
        crowd.ground_size
    );
    let mut pass = AnimatePass::with_shape(&ctx, &crowd, true, shape)?;
    let mut total = Comparison::default();
    let result = (|| -> Result<()> {
        for &t in times {
            let timing = pass.dispatch(&ctx, t, true)?;
            let comparison = verify::compare(&crowd.animate(t), &pass.world_matrices());
            let dispatch = timing
                .compute_ns
                .map_or("-".into(), |ns| format!("{:.3} ms", ns / 1e6));
            println!(
                "t = {t:<8} dispatch {dispatch:>11}   rotation {:.2e}   translation {:.2e} ({:.2e} x (1 + |p|))",
                comparison.max_rotation_error, comparison.max_translation_error, comparison.max_translation_ratio
            );
            total.merge(&comparison);
        }
        Ok(())
    })();
    pass.destroy(&ctx);
    result?;
    check_validation(&ctx)?;
    println!("compared    {} matrices", total.matrices);
    println!(
        "max error   rotation {:.3e} (tolerance {:.0e}), translation {:.3e} x (1 + |p|) (tolerance {:.0e})",
        total.max_rotation_error,
        verify::ROTATION_TOLERANCE,
        total.max_translation_ratio,
        verify::TRANSLATION_TOLERANCE
    );
    if !total.within_tolerance() {
        let joints = crowd.skeleton.len();
        let (frame, index) = (
            total.worst / crowd.agents.len().max(1) / joints,
            total.worst % (crowd.agents.len() * joints),
        );
        bail!(
            "GPU and CPU disagree beyond tolerance; worst at time {}, agent {}, joint {}",
            times[frame.min(times.len() - 1)],
            index / joints,
            crowd.skeleton.joints[index % joints].name
        );
    }
    println!("ok          GPU matches the CPU reference");
    Ok(())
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
