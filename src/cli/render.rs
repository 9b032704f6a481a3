//! `crowd render`: the crowd animated and drawn on the GPU into PNG frames and a GIF.

use std::path::PathBuf;

use anyhow::{bail, Result};
use indicatif::{ProgressBar, ProgressStyle};

use super::args::{
    check_crowd_fits, check_validation, parse_size, scenario_gait, start_recording, CameraArgs,
    GpuArgs, LodArgs, LookArgs, RecordedScenario, SceneArgs, SceneChoice, StepBackend,
};
use super::values;
use crowd::asset::output::{EncodeTimes, FrameOutputs, FrameWriter};
use crowd::asset::recording::RecordingWriter;
use crowd::asset::video::VideoSettings;
use crowd::render::crowd_scene::{AnimatedScene, CrowdScene};
use crowd::render::layout::GpuMotionState;
use crowd::render::scene::CameraRig;
use crowd::render::DrawPass;
use crowd::vk::GpuContext;

/// Animate and draw a crowd on the GPU into PNG frames and an animated GIF.
///
/// Each file is written under a temporary name and renamed when complete; an interrupted
/// render (Ctrl-C, SIGTERM) stops after the frame it is on and leaves no partial file.
/// Frames an earlier, longer render left in the folder (frame_NNNN.png past the last new
/// frame) are removed, so the folder holds one render.
#[derive(clap::Args)]
pub struct RenderArgs {
    /// Number of humans.
    #[arg(long, default_value_t = 1000, allow_hyphen_values = true, value_parser = values::humans)]
    pub humans: usize,
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Number of frames, or, for a recorded run (--replay), FIRST..END: its frames FIRST to
    /// END - 1.
    #[arg(long, default_value = "90", allow_hyphen_values = true, value_parser = parse_frames)]
    pub frames: Frames,
    /// Frames per second of crowd time.
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true, value_parser = values::number(0.1, 1000.0, "frames per second"))]
    pub fps: f32,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Folder for frame_0000.png, frame_0001.png, ... (stale frames of a longer earlier
    /// render there are removed).
    #[arg(long, default_value = "out", value_parser = values::path)]
    pub out: PathBuf,
    /// Animated GIF to write (default: OUT/crowd.gif).
    #[arg(long, value_parser = values::path)]
    pub gif: Option<PathBuf>,
    /// Write no GIF, only the PNG frames (and the video, if asked).
    #[arg(long, conflicts_with = "gif")]
    pub no_gif: bool,
    /// Also write the frames as H.264 video in an MP4 (through ffmpeg, which `make test-deps`
    /// installs), at --fps.
    #[arg(long, value_parser = values::path)]
    pub video: Option<PathBuf>,
    /// The video's quality: x264's constant rate factor, 0 (lossless) to 51; 18-23 look clean.
    #[arg(long, default_value_t = 20, requires = "video", value_parser = values::whole::<u8>(0, 51, "quality"))]
    pub crf: u8,
    /// Write no PNG frames, only the GIF or the video.
    #[arg(long)]
    pub no_frames: bool,
    /// Also record the scenario's run (`--scenario`, stepped with `--backend cpu`) at --fps
    /// into FILE (a `.crowdrun`, see docs/recording.md), the states of the frames drawn, for
    /// `crowd render --replay` later.
    #[arg(long, value_parser = values::path, requires = "scenario")]
    pub record: Option<PathBuf>,
    /// Seed for the crowd's random parameters.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true, value_parser = values::seed)]
    pub seed: u64,
    #[command(flatten)]
    pub camera: CameraArgs,
    #[command(flatten)]
    pub look: LookArgs,
    #[command(flatten)]
    pub lod: LodArgs,
    #[command(flatten)]
    pub gpu: GpuArgs,
}

/// The frames a render draws: `count` of them, from a recorded run's frame `first`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Frames {
    pub first: u32,
    pub count: u32,
}

/// `N`, or `FIRST..END`.
fn parse_frames(text: &str) -> Result<Frames, String> {
    let whole = |s: &str| {
        s.trim().parse::<u32>().map_err(|_| {
            format!(
                "'{text}' must be a number of frames (1 to 100000) or FIRST..END (e.g. 1500..1590)"
            )
        })
    };
    let (first, count) = match text.split_once("..") {
        Some((a, b)) => {
            let (a, b) = (whole(a)?, whole(b)?);
            if b <= a {
                return Err(format!("'{text}' holds no frame: END must be above FIRST"));
            }
            (a, b - a)
        }
        None => (0, whole(text)?),
    };
    if !(1..=100_000).contains(&count) {
        return Err(format!(
            "'{text}' is {count} frames; the count must be 1 to 100000"
        ));
    }
    Ok(Frames { first, count })
}

impl RenderArgs {
    /// The GIF to write, if any: `--gif`, or OUT/crowd.gif unless `--no-gif`.
    fn gif_path(&self) -> Option<PathBuf> {
        (!self.no_gif).then(|| {
            self.gif
                .clone()
                .unwrap_or_else(|| self.out.join("crowd.gif"))
        })
    }
}

pub fn run(job: &RenderArgs) -> Result<()> {
    let gif = job.gif_path();
    if let Some(i) = job.camera.follow.filter(|&i| i >= job.humans) {
        bail!("--follow {i}: the crowd has agents 0 to {}", job.humans - 1);
    }
    if job.no_frames && gif.is_none() && job.video.is_none() {
        bail!("--no-frames with --no-gif and no --video leaves nothing to write");
    }
    for path in gif.iter().chain(&job.video) {
        crowd::asset::output::check_output_path(path)?;
    }
    if let Some(path) = &job.record {
        crowd::asset::output::check_output_path(path)?;
        if job.scene.scenario.backend != StepBackend::Cpu {
            bail!("--record steps on the CPU, the reference every replay is checked against: add --backend cpu");
        }
    }
    let ctx = GpuContext::new(&job.gpu.options())?;
    let choice = SceneChoice {
        scene: &job.scene,
        look: &job.look,
        humans: job.humans,
        seed: job.seed,
    };
    let (mut scene, mesh) = choice.scene(Some(&ctx))?;
    if job.frames.first > 0 {
        let first = job.frames.first as usize;
        match &mut scene {
            CrowdScene::Replay(_) if job.scene.scenario.from != 0 => {
                bail!("--frames {first}.. and --from both give the first frame: give one")
            }
            CrowdScene::Replay(replay) if first >= replay.run.header.frames => bail!(
                "--frames {first}..: the recording has frames 0 to {}",
                replay.run.header.frames - 1
            ),
            CrowdScene::Replay(replay) => replay.first = first,
            _ => bail!(
                "--frames FIRST..END draws the frames of a recorded run (--replay FILE); a crowd or scenario is drawn from its start: give --frames N"
            ),
        }
    }
    if let CrowdScene::Replay(replay) = &scene {
        let frames = replay.run.header.frames;
        let end = replay.first + job.frames.count as usize;
        if end > frames {
            bail!(
                "--frames: frames {}..{end} asked for, but {} has frames 0 to {}: ask for fewer",
                replay.first,
                job.scene
                    .scenario
                    .replay
                    .as_ref()
                    .expect("a replay's file")
                    .display(),
                frames - 1
            );
        }
    }
    let humans = scene.agents();
    check_crowd_fits(&ctx, humans, scene.skeleton().len())?;
    crowd::render::targets::check_image_size(&ctx, job.size.0, job.size.1)?;
    if !job.no_frames {
        crowd::asset::output::create_dir(&job.out)?;
    }
    crowd::asset::output::stop_on_signals();
    eprintln!(
        "rendering {} humans ({}) on {}: {} frames at {} fps, {}x{}",
        humans,
        choice.describe(&scene),
        ctx.device_name(),
        job.frames.count,
        job.fps,
        job.size.0,
        job.size.1
    );
    let bodies = match mesh {
        Some(mesh) => scene.bodies().with_mesh(mesh),
        None => scene.bodies(),
    };
    let recording = match (&job.record, &scene, &job.scene.scenario.scenario) {
        (Some(out), CrowdScene::Scenario(sim), Some(name)) => {
            let set = &job.scene.scenario.set;
            let gait = scenario_gait(name, set, &job.scene.speeds)?;
            let what = RecordedScenario {
                name,
                agents: job.scene.scenario.agents,
                overrides: set,
                seed: job.seed,
                gait: &gait,
            };
            Some(start_recording(out, &what, sim, job.fps)?)
        }
        _ => None,
    };
    let ground_size = scene.ground_size();
    let walls = scene.walls();
    let mut scene = AnimatedScene::new(&ctx, scene, choice.steps_on())?;
    let mut draw = DrawPass::new(
        &ctx,
        &bodies,
        humans,
        ground_size,
        &walls,
        scene.animation(),
        job.size.0,
        job.size.1,
    )?;
    let lod = job.lod.settings(bodies.mesh().is_some());
    draw.set_lod(lod, job.lod.lod_colors);
    let result = render_frames(job, gif.as_deref(), &ctx, &mut scene, &draw, recording);
    drop((draw, scene));
    let unwritten: Vec<String> = gif
        .iter()
        .chain(&job.video)
        .map(|p| p.display().to_string())
        .collect();
    let stats = match result {
        Err(e) if !unwritten.is_empty() => {
            return Err(e.context(format!(
                "render stopped; {} not written",
                unwritten.join(" and ")
            )))
        }
        result => result?,
    };
    check_validation(&ctx)?;
    if stats.frames < job.frames.count {
        let pngs = if job.no_frames {
            String::from("no PNG frames were asked for")
        } else {
            format!(
                "{}/frame_0000.png ... frame_{:04}.png are complete",
                job.out.display(),
                stats.frames.saturating_sub(1)
            )
        };
        bail!(
            "interrupted after {} of {} frames: {pngs}; no GIF or video was written",
            stats.frames,
            job.frames.count,
        );
    }
    let stale = if job.no_frames {
        0
    } else {
        crowd::asset::output::remove_stale_frames(&job.out, job.frames.count)?
    };

    let median = |v: &mut Vec<f64>| -> Option<f64> {
        v.sort_by(f64::total_cmp);
        (!v.is_empty()).then(|| v[v.len() / 2])
    };
    let ms = |v: Option<f64>| v.map_or("-".into(), |ns| format!("{:.2} ms", ns / 1e6));
    let (mut compute, mut draw_times) = (stats.compute_ns, stats.draw_ns);
    say!(
        "per frame   compute {}, draw {} (GPU timestamps, median of {} frames)",
        ms(median(&mut compute)),
        ms(median(&mut draw_times)),
        job.frames.count
    );
    if !stats.skin_ns.is_empty() {
        let mut skin = stats.skin_ns;
        say!(
            "skin pass   {} of the draw (GPU timestamps, median)",
            ms(median(&mut skin))
        );
    }
    let [near, middle, far] = stats.levels;
    say!(
        "levels      near {near}, middle {middle}, far {far}, not drawn {} (out of view or under {} px; last frame)",
        humans as u32 - near - middle - far,
        lod.far_pixels
    );
    let (triangles, skinned) = stats.load;
    say!("drawn       {triangles} triangles, {skinned} vertices skinned (last frame)");
    let per_frame = |s: f64| s * 1e3 / f64::from(job.frames.count.max(1));
    let encoded: Vec<String> = [
        (!job.no_frames).then(|| format!("PNG {:.1} ms", per_frame(stats.encoding.png_s))),
        gif.as_ref()
            .map(|_| format!("GIF {:.1} ms", per_frame(stats.encoding.gif_s))),
        job.video
            .as_ref()
            .map(|_| format!("MP4 {:.1} ms", per_frame(stats.encoding.video_s))),
    ]
    .into_iter()
    .flatten()
    .collect();
    say!("encoding    {} per frame", encoded.join(", "));
    if let Some((frames, seconds)) = stats.lead_in {
        say!(
            "lead-in     recorded frames 0 to {} posed and culled, not drawn, for the levels' hysteresis ({seconds:.2} s; none with --no-lod)",
            frames - 1
        );
    }
    if !job.no_frames {
        say!(
            "frames      {}/frame_0000.png ... frame_{:04}.png{}",
            job.out.display(),
            job.frames.count.saturating_sub(1),
            match stale {
                0 => String::new(),
                n => format!(" (removed {n} stale frames of an earlier render)"),
            }
        );
    }
    let size = |path: &std::path::Path| {
        std::fs::metadata(path).map_or(String::new(), |m| {
            format!(" ({:.1} MB)", m.len() as f64 / 1e6)
        })
    };
    if let Some(gif) = &gif {
        say!("gif         {}{}", gif.display(), size(gif));
    }
    if let Some(video) = &job.video {
        say!("video       {}{}", video.display(), size(video));
    }
    if let (Some(path), Some(bytes)) = (&job.record, stats.recorded) {
        say!(
            "recording   {} ({:.1} MB, {} frames)",
            path.display(),
            bytes as f64 / 1e6,
            job.frames.count
        );
    }
    Ok(())
}

#[derive(Default)]
struct RenderStats {
    /// Frames written: fewer than asked for when interrupted.
    frames: u32,
    compute_ns: Vec<f64>,
    draw_ns: Vec<f64>,
    skin_ns: Vec<f64>,
    encoding: EncodeTimes,
    /// Bodies drawn near, middle and far in the last frame.
    levels: [u32; 3],
    /// Triangles drawn and vertices skinned in the last frame.
    load: (u64, u64),
    /// The recorded frames before the first that were posed and culled, and the seconds it
    /// took.
    lead_in: Option<(usize, f64)>,
    /// The bytes of the recording written (`--record`).
    recorded: Option<u64>,
}

/// The followed member's state, where the last frame left it (read back from the GPU, a frame
/// behind), for the camera; `None` without one to follow.
fn followed_state(
    ctx: &GpuContext,
    rig: &CameraRig,
    scene: &AnimatedScene,
) -> Result<Option<GpuMotionState>> {
    Ok(match (rig.follow, scene.motion()) {
        (Some(i), Some(pass)) => {
            let states = pass.read_states(ctx)?;
            Some(states[i.min(states.len() - 1)])
        }
        _ => None,
    })
}

fn render_frames(
    job: &RenderArgs,
    gif: Option<&std::path::Path>,
    ctx: &GpuContext,
    scene: &mut AnimatedScene,
    draw: &DrawPass,
    mut recording: Option<RecordingWriter>,
) -> Result<RenderStats> {
    let outputs = FrameOutputs {
        pngs: (!job.no_frames).then_some(job.out.as_path()),
        gif: gif.map(|path| (path, job.fps)),
        video: job.video.as_deref().map(|path| {
            (
                path,
                VideoSettings {
                    fps: job.fps,
                    crf: job.crf,
                },
            )
        }),
    };
    let mut writer = FrameWriter::start(&outputs, draw.width(), draw.height())?;
    let progress = ProgressBar::new(u64::from(job.frames.count)).with_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {eta} left")
            .expect("a valid template"),
    );
    let rig = job.camera.rig();
    let mut stats = RenderStats::default();
    let lead_in = scene.first_recorded_frame();
    if lead_in > 0 && draw.levels_remember() {
        let started = std::time::Instant::now();
        scene.prepare_lead_in(ctx)?;
        for frame in 0..lead_in {
            if crowd::asset::output::interrupted() {
                return Ok(stats);
            }
            scene.show_recorded_frame(ctx, frame)?;
            let camera = scene.camera(&rig, 0.0, followed_state(ctx, &rig, scene)?);
            draw.advance_levels(ctx, scene.animation(), 0.0, &camera)?;
        }
        stats.lead_in = Some((lead_in, started.elapsed().as_secs_f64()));
    }
    for frame in 0..job.frames.count {
        if crowd::asset::output::interrupted() {
            break;
        }
        let t = frame as f32 / job.fps;
        scene.step_on_cpu_to(ctx, t)?;
        if let Some(writer) = &mut recording {
            writer.push(
                scene
                    .walkers()
                    .expect("a recorded scenario has bodies")
                    .states(),
            )?;
        }
        let camera = scene.camera(&rig, t, followed_state(ctx, &rig, scene)?);
        let timing = draw.render(ctx, scene.animation(), t, &camera)?;
        stats.compute_ns.extend(timing.compute_ns);
        stats.draw_ns.extend(timing.draw_ns);
        stats.skin_ns.extend(timing.skin_ns);
        stats.levels = draw.level_counts();
        stats.load = draw.frame_load();
        writer = writer.push(draw.pixels().to_vec())?;
        stats.frames += 1;
        progress.inc(1);
    }
    progress.finish_and_clear();
    stats.encoding = writer.finish(stats.frames == job.frames.count)?;
    // An interrupted render leaves no recording (dropped unfinished, it removes itself).
    if let (Some(writer), true) = (recording, stats.frames == job.frames.count) {
        let bytes = writer.finish()?;
        stats.recorded = Some(bytes);
    }
    Ok(stats)
}
