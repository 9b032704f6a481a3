use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};

mod cli;

use cli::values;
use crowd::anim::compare::{self, Comparison};
use crowd::anim::skeleton::Skeleton;
use crowd::asset;
use crowd::asset::import::{ImportOptions, UpAxis};
use crowd::asset::keyframes::KeyframeFile;
use crowd::asset::output::GifWriter;
use crowd::render::animate::DispatchShape;
use crowd::render::scene::CameraRig;
use crowd::render::{AnimatePass, DrawPass};
use crowd::sim::crowd::{Crowd, CrowdConfig};
use crowd::vk::{GpuContext, GpuOptions};
use indicatif::{ProgressBar, ProgressStyle};
use std::time::Instant;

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

/// How to read glTF and BVH files.
#[derive(clap::Args, Clone)]
struct ImportArgs {
    /// Animation to use, by name or index, in files with several (glTF).
    #[arg(long)]
    anim: Option<String>,
    /// Metres per file unit (default: 1 for glTF; for BVH chosen from the skeleton's height:
    /// 0.01 for centimetres, 0.056444 for CMU units).
    #[arg(long, allow_negative_numbers = true, value_parser = values::number(1e-6, 1e6, "metres per unit"))]
    scale: Option<f32>,
    /// The file's up axis.
    #[arg(long, value_enum, default_value = "y")]
    up: Up,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Up {
    Y,
    Z,
}

impl ImportArgs {
    fn options(&self) -> Result<ImportOptions> {
        Ok(ImportOptions {
            animation: self.anim.clone(),
            scale: self.scale,
            up: match self.up {
                Up::Y => UpAxis::Y,
                Up::Z => UpAxis::Z,
            },
        })
    }
}

/// The clips a crowd plays.
#[derive(clap::Args, Clone)]
struct ClipArgs {
    /// Clips the crowd plays: shipped names (walk, run, greet, box, jump) or files (keyframe
    /// XML, .glb, .gltf, .bvh), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "walk,run")]
    clips: Vec<String>,
    /// One clip file for the whole crowd (the same as --clips FILE).
    #[arg(long, conflicts_with = "clips", value_parser = values::name_or_path)]
    clip: Option<String>,
    #[command(flatten)]
    import: ImportArgs,
}

impl ClipArgs {
    fn names(&self) -> Vec<String> {
        match &self.clip {
            Some(c) => vec![c.clone()],
            None => self.clips.clone(),
        }
    }

    fn load(&self) -> Result<(Skeleton, Vec<crowd::anim::clip::Clip>)> {
        let options = self.import.options()?;
        asset::load_crowd_clips(&self.names(), &options).context("--clips")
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
        /// A keyframe file (skeleton or clip), a .glb/.gltf/.bvh file, or a shipped clip's name
        /// (walk, run, greet, box, jump).
        #[arg(value_parser = values::name_or_path)]
        file: String,
        #[command(flatten)]
        import: ImportArgs,
    },
    /// Print model-space joint matrices of one character as JSON.
    Poses {
        /// A clip file, or a shipped clip's name.
        #[arg(value_parser = values::name_or_path)]
        clip: String,
        /// Clip-local times in seconds, comma-separated; looping clips wrap.
        #[arg(
            long,
            value_delimiter = ',',
            required = true,
            allow_hyphen_values = true,
            value_parser = values::time
        )]
        times: Vec<f32>,
        /// Skeleton file to use instead of the one the clip names.
        #[arg(long, value_parser = values::path)]
        skeleton: Option<PathBuf>,
        /// Where to animate: the CPU reference or the Vulkan compute shader.
        #[arg(long, value_enum, default_value = "cpu")]
        backend: Backend,
        /// Loop the clip (keyframe clips loop when their file says so; imported ones only with this).
        #[arg(long = "loop")]
        looping: bool,
        #[command(flatten)]
        import: ImportArgs,
        #[command(flatten)]
        gpu: GpuArgs,
    },
    /// Animate a crowd on the CPU and on the GPU and compare every joint matrix.
    Verify {
        /// Number of humans.
        #[arg(long, default_value_t = 1000, allow_negative_numbers = true, value_parser = values::humans)]
        humans: usize,
        /// Seed for the crowd's random parameters.
        #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = values::seed)]
        seed: u64,
        /// Crowd times in seconds, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "0,0.37,1.5,4.2,30", allow_hyphen_values = true, value_parser = values::time)]
        times: Vec<f32>,
        #[command(flatten)]
        clips: ClipArgs,
        /// Dispatch shape: a thread per agent, or a thread per joint of each agent.
        #[arg(long, value_enum, default_value = "agent")]
        shape: Shape,
        #[command(flatten)]
        gpu: GpuArgs,
    },
    /// Measure every backend (CPU reference, fast CPU, GPU) on crowds of several sizes.
    Bench {
        /// Crowd sizes, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "1000,10000,100000", allow_hyphen_values = true, value_parser = values::humans)]
        humans: Vec<usize>,
        /// Frames measured per backend and size (whole rendered frames: a tenth, at least 3).
        #[arg(long, default_value_t = 50, allow_negative_numbers = true, value_parser = values::whole::<usize>(1, 10_000, "frames"))]
        frames: usize,
        #[command(flatten)]
        clips: ClipArgs,
        /// CSV file of the results.
        #[arg(long, default_value = "out/bench.csv", value_parser = values::path)]
        csv: PathBuf,
        /// PNG chart of time per frame against crowd size.
        #[arg(long, default_value = "out/bench.png", value_parser = values::path)]
        plot: PathBuf,
        /// Image size of the rendered frames, WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
        #[command(flatten)]
        gpu: GpuArgs,
    },
    /// Watch the crowd live in a window and steer the selected agent.
    #[command(after_help = format!("Controls:\n{}", crowd::viewer::CONTROLS))]
    View {
        /// Number of humans.
        #[arg(long, default_value_t = 200, allow_negative_numbers = true, value_parser = values::humans)]
        humans: usize,
        #[command(flatten)]
        clips: ClipArgs,
        /// Seed for the crowd's random parameters.
        #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = values::seed)]
        seed: u64,
        /// Window size, WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
        /// Act out keys instead of reading them, with a fixed 1/30 s step, for example
        /// "wait 0.5; hold Left 1; press Tab; resize 640x480; press Escape"; the window closes
        /// when the script ends.
        #[arg(long)]
        script: Option<String>,
        /// Write the last frame to this PNG file when the window closes.
        #[arg(long, value_parser = values::path)]
        screenshot: Option<PathBuf>,
        #[command(flatten)]
        gpu: GpuArgs,
    },
    /// Animate and draw a crowd on the GPU into PNG frames and an animated GIF.
    ///
    /// Each file is written under a temporary name and renamed when complete; an interrupted
    /// render (Ctrl-C, SIGTERM) stops after the frame it is on and leaves no partial file.
    /// Frames an earlier, longer render left in the folder (frame_NNNN.png past the last new
    /// frame) are removed, so the folder holds one render.
    Render {
        /// Number of humans.
        #[arg(long, default_value_t = 1000, allow_negative_numbers = true, value_parser = values::humans)]
        humans: usize,
        #[command(flatten)]
        clips: ClipArgs,
        /// Number of frames.
        #[arg(long, default_value_t = 90, allow_negative_numbers = true, value_parser = values::whole::<u32>(1, 100_000, "frames"))]
        frames: u32,
        /// Frames per second of crowd time.
        #[arg(long, default_value_t = 30.0, allow_negative_numbers = true, value_parser = values::number(0.1, 1000.0, "frames per second"))]
        fps: f32,
        /// Image size, WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
        /// Folder for frame_0000.png, frame_0001.png, ... (stale frames of a longer earlier
        /// render there are removed).
        #[arg(long, default_value = "out", value_parser = values::path)]
        out: PathBuf,
        /// Animated GIF to write (default: OUT/crowd.gif).
        #[arg(long, value_parser = values::path)]
        gif: Option<PathBuf>,
        /// Write no GIF, only the PNG frames.
        #[arg(long, conflicts_with = "gif")]
        no_gif: bool,
        /// Seed for the crowd's random parameters.
        #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = values::seed)]
        seed: u64,
        #[command(flatten)]
        camera: CameraArgs,
        #[command(flatten)]
        gpu: GpuArgs,
    },
}

/// The largest image side asked for; the device's own limit is checked before anything runs.
const MAX_IMAGE_SIDE: u32 = 16384;

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("\"{s}\" is not WIDTHxHEIGHT, e.g. 1280x720"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|n| (1..=MAX_IMAGE_SIDE).contains(n))
    };
    match (parse(w), parse(h)) {
        (Some(w), Some(h)) => Ok((w, h)),
        _ => Err(format!(
            "{} is not WIDTHxHEIGHT with whole numbers from 1 to {MAX_IMAGE_SIDE}, e.g. 1280x720",
            crowd::error::quoted(s)
        )),
    }
}

/// Camera placement for `crowd render`.
#[derive(clap::Args, Clone)]
struct CameraArgs {
    /// Camera angle about the vertical, in degrees (when following: from the agent's front).
    #[arg(long, allow_negative_numbers = true, value_parser = values::number(-3600.0, 3600.0, "degrees"))]
    orbit: Option<f32>,
    /// Camera height above the ground in metres.
    #[arg(long, allow_negative_numbers = true, value_parser = values::number(0.05, 100_000.0, "metres"))]
    height: Option<f32>,
    /// Camera distance from its target along the ground, in metres.
    #[arg(long, allow_negative_numbers = true, value_parser = values::number(0.5, 100_000.0, "metres"))]
    distance: Option<f32>,
    /// Follow this agent (0-based index) instead of framing the crowd; a crowd of one is
    /// followed anyway.
    #[arg(long, allow_negative_numbers = true, value_parser = values::whole::<usize>(0, u64::MAX, "an agent index"))]
    follow: Option<usize>,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Shape {
    Agent,
    Joint,
}

fn main() -> ExitCode {
    if let Some(message) = values::overlong_argument() {
        eprintln!("error: {message}");
        return ExitCode::from(2);
    }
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
        Command::Inspect { file, import } => inspect(&asset::clip_path(&file), &import.options()?),
        Command::Poses {
            clip,
            times,
            skeleton,
            backend,
            looping,
            import,
            gpu,
        } => {
            let source = ClipSource {
                path: asset::clip_path(&clip),
                skeleton,
                looping,
                import: import.options()?,
            };
            poses(&source, &times, backend, &gpu)
        }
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
        Command::Bench {
            humans,
            frames,
            clips,
            csv,
            plot,
            size,
            gpu,
        } => bench(&humans, frames, &clips, &csv, &plot, size, &gpu),
        Command::View {
            humans,
            clips,
            seed,
            size,
            script,
            screenshot,
            gpu,
        } => view(
            humans,
            &clips,
            seed,
            size,
            script.as_deref(),
            screenshot,
            &gpu,
        ),
        Command::Render {
            humans,
            clips,
            frames,
            fps,
            size,
            out,
            gif,
            no_gif,
            seed,
            camera,
            gpu,
        } => {
            let gif = (!no_gif).then(|| gif.unwrap_or_else(|| out.join("crowd.gif")));
            let job = RenderJob {
                humans,
                clips,
                frames,
                fps,
                size,
                out,
                gif,
                seed,
                rig: CameraRig {
                    orbit: camera.orbit,
                    height: camera.height,
                    distance: camera.distance,
                    follow: camera.follow,
                },
            };
            render(&job, &gpu)
        }
    }
}

fn load_skeleton_override(path: Option<&Path>) -> Result<Option<Skeleton>> {
    let Some(path) = path else {
        return Ok(None);
    };
    if asset::ClipFormat::of(path) != asset::ClipFormat::Keyframes {
        bail!(
            "--skeleton takes a keyframe XML skeleton (.skeleton.xml); {} is a {} file, which carries its own skeleton: pass it as the clip",
            path.display(),
            path.extension().map_or("".into(), |e| e.to_string_lossy())
        );
    }
    Ok(Some(asset::load_skeleton(path)?))
}

/// Where `crowd poses` takes its clip from.
struct ClipSource {
    path: PathBuf,
    skeleton: Option<PathBuf>,
    looping: bool,
    import: ImportOptions,
}

fn poses(source: &ClipSource, times: &[f32], backend: Backend, gpu: &GpuArgs) -> Result<()> {
    let skeleton = load_skeleton_override(source.skeleton.as_deref())?;
    if skeleton.is_some() && asset::ClipFormat::of(&source.path) != asset::ClipFormat::Keyframes {
        bail!(
            "--skeleton is for keyframe XML clips; {} carries its own skeleton",
            source.path.display()
        );
    }
    let (skeleton, mut clip) =
        asset::load_clip_with(&source.path, skeleton.as_ref(), &source.import)?;
    if source.looping {
        if clip.key_count() < 2 {
            bail!(
                "--loop: {} has a single key, there is nothing to loop",
                source.path.display()
            );
        }
        clip.looping = true;
    }
    let frames = match backend {
        Backend::Cpu => crowd::anim::poses::model_poses(&skeleton, &clip, times),
        Backend::Gpu => {
            let ctx = GpuContext::new(&gpu.options())?;
            let frames = crowd::render::poses::gpu_model_poses(&ctx, &skeleton, &clip, times);
            check_validation(&ctx)?;
            frames?
        }
    };
    let mut out = std::io::stdout().lock();
    crowd::asset::poses_json::write_json(&mut out, &skeleton, times, &frames)?;
    out.flush().context("writing to stdout")
}

/// The device's limits for a crowd, checked before anything is allocated for it.
fn check_crowd_fits(ctx: &GpuContext, humans: usize, joints: usize) -> Result<()> {
    crowd::render::animate::check_crowd_fits(ctx, humans, joints)?;
    Ok(())
}

/// A crowd drawn as bone boxes needs a skeleton that has some.
fn check_drawable(skeleton: &Skeleton) -> Result<()> {
    if skeleton.joints.iter().all(|j| j.bone.is_none()) {
        bail!(
            "skeleton '{}' has no bone boxes, so there is nothing to draw: give its joints <bone> elements (or, for imported files, a joint with a child or an end site)",
            skeleton.name
        );
    }
    Ok(())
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
    clips: &ClipArgs,
    shape: DispatchShape,
    gpu: &GpuArgs,
) -> Result<()> {
    if times.is_empty() {
        bail!("--times: give at least one time");
    }
    let (skeleton, clips) = clips.load()?;
    let ctx = GpuContext::new(&gpu.options())?;
    check_crowd_fits(&ctx, humans, skeleton.len())?;
    let config = CrowdConfig {
        humans,
        seed,
        ground_size: None,
    };
    let crowd = Crowd::generate(skeleton, clips, &config)?;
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
    let pass = AnimatePass::with_shape(&ctx, &crowd, true, shape)?;
    let mut total = Comparison::default();
    for &t in times {
        let timing = pass.dispatch(&ctx, t, true)?;
        let comparison = compare::compare(&crowd.animate(t), &pass.world_matrices());
        let dispatch = timing
            .compute_ns
            .map_or("-".into(), |ns| format!("{:.3} ms", ns / 1e6));
        println!(
            "t = {t:<8} dispatch {dispatch:>11}   rotation {:.2e}   translation {:.2e} ({:.2e} x (1 + |p|))",
            comparison.max_rotation_error, comparison.max_translation_error, comparison.max_translation_ratio
        );
        total.merge(&comparison);
    }
    drop(pass);
    check_validation(&ctx)?;
    println!("compared    {} matrices", total.matrices);
    println!(
        "max error   rotation {:.3e} (tolerance {:.0e}), translation {:.3e} x (1 + |p|) (tolerance {:.0e})",
        total.max_rotation_error,
        compare::ROTATION_TOLERANCE,
        total.max_translation_ratio,
        compare::TRANSLATION_TOLERANCE
    );
    if !total.within_tolerance() {
        // `worst` counts matrices over all frames, each frame agent-major.
        let joints = crowd.skeleton.len();
        let per_frame = crowd.agents.len() * joints;
        let (frame, index) = (total.worst / per_frame, total.worst % per_frame);
        bail!(
            "GPU and CPU disagree beyond tolerance; worst at time {}, agent {}, joint {}",
            times[frame],
            index / joints,
            crowd.skeleton.joints[index % joints].name
        );
    }
    println!("ok          GPU matches the CPU reference");
    Ok(())
}

fn bench(
    humans: &[usize],
    frames: usize,
    clips: &ClipArgs,
    csv: &Path,
    plot: &Path,
    size: (u32, u32),
    gpu: &GpuArgs,
) -> Result<()> {
    if humans.is_empty() {
        bail!("--humans: give one or more crowd sizes");
    }
    for path in [csv, plot] {
        crowd::asset::output::check_output_path(path)?;
    }
    let (skeleton, clips_loaded) = clips.load()?;
    let ctx = GpuContext::new(&gpu.options())?;
    // Every limit before anything runs: the largest crowd, and the frame size.
    let largest = humans.iter().copied().max().unwrap_or(1);
    check_crowd_fits(&ctx, largest, skeleton.len())?;
    crowd::render::draw::check_image_size(&ctx, size.0, size.1)?;
    let cpu = cli::bench::cpu_name();
    let threads = rayon::current_num_threads();
    println!("cpu         {cpu} ({threads} threads)");
    println!("device      {}", ctx.device_name());
    println!(
        "crowd       {} ({} joints), time advancing 1/60 s a frame, median of {frames} frames",
        clips.names().join(", "),
        skeleton.len()
    );
    let config = cli::bench::BenchConfig {
        humans: humans.to_vec(),
        frames,
        frame_size: size,
    };
    let rows = cli::bench::run(&ctx, &skeleton, &clips_loaded, &config, |row| {
        eprintln!(
            "  {:<22} {:>8} humans: {:>10.3} ms per frame",
            row.backend,
            row.humans,
            row.frame_ns / 1e6
        );
    })?;
    check_validation(&ctx)?;
    println!();
    print!("{}", cli::bench::table(&rows));
    for path in [csv, plot] {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            crowd::asset::output::create_dir(dir)?;
        }
    }
    cli::bench::write_csv(csv, &rows, &cpu, &ctx.device_name())?;
    let title = format!(
        "crowd: {} on {} / {}",
        clips.names().join(", "),
        cpu,
        ctx.device_name()
    );
    cli::bench::plot(plot, &rows, &title)?;
    println!();
    println!("csv         {}", csv.display());
    println!("chart       {}", plot.display());
    Ok(())
}

fn view(
    humans: usize,
    clips: &ClipArgs,
    seed: u64,
    size: (u32, u32),
    script: Option<&str>,
    screenshot: Option<PathBuf>,
    gpu: &GpuArgs,
) -> Result<()> {
    let script = script
        .map(crowd::viewer::parse_script)
        .transpose()
        .map_err(|e| anyhow::anyhow!("--script: {e}"))?;
    let (skeleton, clips) = clips.load()?;
    check_drawable(&skeleton)?;
    let crowd = Crowd::generate(
        skeleton,
        clips,
        &CrowdConfig {
            humans,
            seed,
            ground_size: None,
        },
    )?;
    let report = crowd::viewer::run(crowd::viewer::ViewOptions {
        crowd,
        gpu: gpu.options(),
        size,
        script,
        screenshot,
    })?;
    println!(
        "presented   {} frames; swapchain built {} times",
        report.frames, report.swapchain_builds
    );
    println!(
        "selected    agent {}: heading {:.2} deg (was {:.2}), rate {:.2}, clip {}",
        report.selected,
        report.heading_degrees,
        report.start_heading_degrees,
        report.rate,
        report.clip
    );
    if report.validation_errors > 0 {
        bail!(
            "{} Vulkan validation errors (printed above)",
            report.validation_errors
        );
    }
    Ok(())
}

struct RenderJob {
    humans: usize,
    clips: ClipArgs,
    frames: u32,
    fps: f32,
    size: (u32, u32),
    out: PathBuf,
    gif: Option<PathBuf>,
    seed: u64,
    rig: CameraRig,
}

fn render(job: &RenderJob, gpu: &GpuArgs) -> Result<()> {
    if let Some(i) = job.rig.follow.filter(|&i| i >= job.humans) {
        bail!("--follow {i}: the crowd has agents 0 to {}", job.humans - 1);
    }
    if let Some(gif) = &job.gif {
        crowd::asset::output::check_output_path(gif)?;
    }
    let (skeleton, clips) = job.clips.load()?;
    check_drawable(&skeleton)?;
    let ctx = GpuContext::new(&gpu.options())?;
    check_crowd_fits(&ctx, job.humans, skeleton.len())?;
    crowd::render::draw::check_image_size(&ctx, job.size.0, job.size.1)?;
    let config = CrowdConfig {
        humans: job.humans,
        seed: job.seed,
        ground_size: None,
    };
    let crowd = Crowd::generate(skeleton, clips, &config)?;
    crowd::asset::output::create_dir(&job.out)?;
    crowd::asset::output::stop_on_signals();
    eprintln!(
        "rendering {} humans ({}) on {}: {} frames at {} fps, {}x{}",
        job.humans,
        job.clips.names().join(", "),
        ctx.device_name(),
        job.frames,
        job.fps,
        job.size.0,
        job.size.1
    );
    let animate = AnimatePass::new(&ctx, &crowd, false)?;
    let draw = DrawPass::new(&ctx, &crowd, &animate, job.size.0, job.size.1)?;
    let result = render_frames(job, &ctx, &crowd, &animate, &draw);
    drop((draw, animate));
    let stats = match (result, &job.gif) {
        (Err(e), Some(gif)) => {
            return Err(e.context(format!("render stopped; {} was not written", gif.display())))
        }
        (result, _) => result?,
    };
    check_validation(&ctx)?;
    if stats.frames < job.frames {
        bail!(
            "interrupted after {} of {} frames: {}/frame_0000.png ... frame_{:04}.png are complete; no GIF was written",
            stats.frames,
            job.frames,
            job.out.display(),
            stats.frames.saturating_sub(1)
        );
    }
    let stale = crowd::asset::output::remove_stale_frames(&job.out, job.frames)?;

    let median = |v: &mut Vec<f64>| -> Option<f64> {
        v.sort_by(f64::total_cmp);
        (!v.is_empty()).then(|| v[v.len() / 2])
    };
    let ms = |v: Option<f64>| v.map_or("-".into(), |ns| format!("{:.2} ms", ns / 1e6));
    let (mut compute, mut draw_times) = (stats.compute_ns, stats.draw_ns);
    println!(
        "per frame   compute {}, draw {} (GPU timestamps, median of {} frames)",
        ms(median(&mut compute)),
        ms(median(&mut draw_times)),
        job.frames
    );
    println!(
        "encoding    PNG {:.1} ms per frame{}",
        stats.png_s * 1e3 / f64::from(job.frames.max(1)),
        if job.gif.is_some() {
            format!(
                ", GIF {:.1} ms per frame",
                stats.gif_s * 1e3 / f64::from(job.frames.max(1))
            )
        } else {
            String::new()
        }
    );
    println!(
        "frames      {}/frame_0000.png ... frame_{:04}.png{}",
        job.out.display(),
        job.frames.saturating_sub(1),
        match stale {
            0 => String::new(),
            n => format!(" (removed {n} stale frames of an earlier render)"),
        }
    );
    if let Some(gif) = &job.gif {
        println!("gif         {}", gif.display());
    }
    Ok(())
}

#[derive(Default)]
struct RenderStats {
    /// Frames written: fewer than asked for when interrupted.
    frames: u32,
    compute_ns: Vec<f64>,
    draw_ns: Vec<f64>,
    png_s: f64,
    gif_s: f64,
}

fn render_frames(
    job: &RenderJob,
    ctx: &GpuContext,
    crowd: &Crowd,
    animate: &AnimatePass,
    draw: &DrawPass,
) -> Result<RenderStats> {
    let mut gif = job
        .gif
        .as_deref()
        .map(|path| GifWriter::create(path, draw.width(), draw.height(), job.fps))
        .transpose()?;
    let progress = ProgressBar::new(u64::from(job.frames)).with_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {eta} left")
            .expect("a valid template"),
    );
    let mut stats = RenderStats::default();
    for frame in 0..job.frames {
        if crowd::asset::output::interrupted() {
            break;
        }
        let t = frame as f32 / job.fps;
        let camera = job.rig.camera(crowd, t);
        let timing = draw.render(ctx, animate, t, &camera)?;
        stats.compute_ns.extend(timing.compute_ns);
        stats.draw_ns.extend(timing.draw_ns);
        let started = Instant::now();
        let path = job.out.join(crowd::asset::output::frame_name(frame));
        crowd::asset::output::write_png(&path, draw.width(), draw.height(), draw.pixels())?;
        stats.png_s += started.elapsed().as_secs_f64();
        if let Some(gif) = &mut gif {
            let started = Instant::now();
            gif.add_frame(draw.pixels())?;
            stats.gif_s += started.elapsed().as_secs_f64();
        }
        stats.frames += 1;
        progress.inc(1);
    }
    progress.finish_and_clear();
    // Dropped unfinished, the GIF leaves nothing behind.
    if let Some(gif) = gif.filter(|_| stats.frames == job.frames) {
        gif.finish()?;
    }
    Ok(stats)
}

fn inspect(path: &Path, import: &ImportOptions) -> Result<()> {
    let is_skeleton = asset::ClipFormat::of(path) == asset::ClipFormat::Keyframes
        && matches!(asset::load_keyframe_file(path)?, KeyframeFile::Skeleton(_));
    match is_skeleton {
        true => {
            print_skeleton(path, &asset::load_skeleton(path)?);
            Ok(())
        }
        false => {
            let (skeleton, clip) = asset::load_clip_with(path, None, import)?;
            let height = match asset::first_key_height(&skeleton, &clip) {
                Some(h) => format!("{h:.2} m from lowest to highest bone at the first key"),
                None => "no bone boxes".to_string(),
            };
            println!("clip        {} ({})", clip.name, path.display());
            println!(
                "skeleton    {} ({} joints, {height})",
                skeleton.name,
                skeleton.len(),
            );
            println!("keys        {}", clip.key_count());
            println!("duration    {:.3} s", clip.duration());
            println!("loop        {}", if clip.looping { "yes" } else { "no" });
            println!("ground      {:.2} m/s", clip.ground_speed);
            if asset::ClipFormat::of(path) != asset::ClipFormat::Keyframes {
                let mut in_place = clip.clone();
                crowd::sim::locomotion::make_in_place(&mut in_place, &skeleton)
                    .map_err(|why| anyhow::anyhow!("{}: {why}", path.display()))?;
                println!(
                    "in a crowd  loops in place at {:.2} m/s",
                    in_place.ground_speed
                );
            }
            let times: Vec<String> = clip
                .key_times()
                .iter()
                .take(12)
                .map(|t| format!("{t:.3}"))
                .collect();
            let more = if clip.key_count() > 12 { " ..." } else { "" };
            println!("key times   {}{more}", times.join(" "));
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
    let rest = crowd::anim::sampling::rest_model(skeleton);
    let height = skeleton.bone_corners(&rest).map(|c| c.y).reduce(f32::max);
    println!("skeleton    {} ({})", skeleton.name, path.display());
    println!("joints      {}", skeleton.len());
    match height {
        Some(h) => println!("height      {h:.3} m (top of the highest bone box in the rest pose)"),
        None => println!("height      - (no bone boxes)"),
    }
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
