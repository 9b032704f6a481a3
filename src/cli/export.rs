//! `crowd export`: a scene's agents with their skeletal motion, for engines and DCC tools.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};

use super::args::{LookArgs, SceneArgs, SceneChoice};
use super::values;
use crowd::asset;
use crowd::asset::export::ExportCrowd;
use crowd::asset::gltf_export::GltfExport;
use crowd::asset::usd_export::UsdExport;
use crowd::render::crowd_scene::{CpuScene, CrowdScene};

/// Export a crowd with its skeletal motion: glTF 2.0 (`.glb`, or `.gltf` with a `.bin`) or
/// USD (`.usda`, UsdSkel).
///
/// glTF: every agent is a tree of joint nodes (`agent K JOINT`) with its own translation and
/// rotation channels; USD: every agent a SkelRoot with a Skeleton (shared by inheritance) and a
/// SkelAnimation. Both are sampled at --fps over --frames and interpolated linearly (slerp for
/// rotations) by readers; the bone boxes are meshes that follow the joints, the ground and the
/// obstacles' walls static meshes. The motion is computed by the CPU reference (no GPU
/// needed) and written as it is computed: memory stays bounded whatever the run's length. The
/// file appears under its name only once complete.
#[derive(clap::Args)]
pub struct ExportArgs {
    /// Number of humans.
    #[arg(long, default_value_t = 1000, allow_hyphen_values = true, value_parser = values::humans)]
    pub humans: usize,
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Frames to export, FIRST..END (END not included), at --fps: frame F is at F / fps
    /// seconds of the crowd's time, and the export's time starts at 0 with FIRST.
    #[arg(long, default_value = "0..90", value_parser = parse_frames)]
    pub frames: (u32, u32),
    /// Frames per second.
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true, value_parser = values::number(0.1, 1000.0, "frames per second"))]
    pub fps: f32,
    /// The file to write: .glb, .gltf (with FILE.bin beside it) or .usda.
    #[arg(long, value_parser = values::path)]
    pub out: PathBuf,
    /// Seed for the crowd's random parameters.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true, value_parser = values::seed)]
    pub seed: u64,
    #[command(flatten)]
    pub look: LookArgs,
    /// glTF: keep only the samples that linear interpolation of the kept ones misses by more
    /// than this, in metres for translations and radians for rotations (a joint 1 m from the
    /// one it turns about then moves at most this far). 1e-3 keeps about a third of a crowd's
    /// samples (see the README); by default every sample is kept.
    #[arg(long, allow_hyphen_values = true, value_parser = values::number(1e-7, 1.0, "metres (and radians)"))]
    pub reduce: Option<f32>,
    /// Also write, as JSON, the world matrices crowd computes for --world-agents at every
    /// exported frame: what a reader of the export should find (scripts/gltf-check).
    #[arg(long, value_parser = values::path, requires = "world_agents")]
    pub world_json: Option<PathBuf>,
    /// The agents --world-json holds, comma-separated.
    #[arg(long, value_delimiter = ',', requires = "world_json", allow_hyphen_values = true, value_parser = values::whole::<usize>(0, asset::scenario::MAX_AGENTS as u64, "agent"))]
    pub world_agents: Vec<usize>,
}

/// `A..B`: frames A to B - 1.
fn parse_frames(text: &str) -> Result<(u32, u32), String> {
    let (a, b) = text
        .split_once("..")
        .ok_or_else(|| format!("'{text}' is not FIRST..END (e.g. 0..90)"))?;
    let number = |s: &str| {
        s.trim()
            .parse::<u32>()
            .map_err(|_| format!("'{s}' in '{text}' is not a whole number of frames"))
    };
    let (a, b) = (number(a)?, number(b)?);
    if b <= a {
        return Err(format!("'{text}' holds no frame: END must be above FIRST"));
    }
    if b - a > 1_000_000 {
        return Err(format!(
            "'{text}' is {} frames; export at most 1000000",
            b - a
        ));
    }
    Ok((a, b))
}

pub fn run(job: &ExportArgs) -> Result<()> {
    asset::output::check_output_path(&job.out)?;
    let choice = SceneChoice {
        scene: &job.scene,
        look: &job.look,
        humans: job.humans,
        seed: job.seed,
    };
    let (scene, mesh) = choice.scene(None)?;
    let (first, end) = job.frames;
    let frames = (end - first) as usize;
    let agents = scene.agents();
    if let CrowdScene::Replay(replay) = &scene {
        let last = replay.frame_at((end - 1) as f32 / job.fps);
        if last >= replay.run.header.frames {
            bail!(
                "--frames {first}..{end}: at {} fps from recorded frame {}, they reach recorded frame {last}; the recording has frames 0 to {}",
                job.fps,
                replay.first,
                replay.run.header.frames - 1
            );
        }
    }
    if let Some(&agent) = job.world_agents.iter().find(|&&a| a >= agents) {
        bail!(
            "--world-agents {agent}: the crowd has agents 0 to {}",
            agents - 1
        );
    }
    if let Some(path) = &job.world_json {
        asset::output::check_output_path(path)?;
    }
    let name = match &scene {
        CrowdScene::Scenario(_) => format!(
            "scenario {}",
            job.scene.scenario.scenario.as_deref().unwrap_or_default()
        ),
        _ => choice.describe(&scene),
    };
    eprintln!(
        "exporting {agents} humans ({name}) to {}: frames {first}..{end} at {} fps, stepped and posed on the CPU",
        job.out.display(),
        job.fps
    );
    // A skinned mesh, where the clip file has one (and --look does not say boxes), is worn
    // instead of the boxes.
    let export = scene.export_crowd(name, mesh, frames, job.fps);
    let mut cpu = CpuScene::new(scene);
    asset::output::stop_on_signals();
    let started = Instant::now();
    let time = |frame: u32| frame as f32 / job.fps;
    // Frames before the first are stepped through, not written.
    let first_frame = cpu.frame(time(first))?;
    // The world matrices crowd computed for --world-agents at each exported frame
    // (column-major), for the reader checks.
    let mut world: Option<Vec<serde_json::Value>> = job.world_json.as_ref().map(|_| Vec::new());
    let joints = export.skeleton.len();
    let mut keep = |frame: u32, matrices: &[glam::Mat4]| {
        if let Some(world) = &mut world {
            let agents: Vec<Vec<[f32; 16]>> = job
                .world_agents
                .iter()
                .map(|&a| {
                    matrices[a * joints..(a + 1) * joints]
                        .iter()
                        .map(|m| m.to_cols_array())
                        .collect()
                })
                .collect();
            world.push(serde_json::json!({
                "time": (frame - first) as f32 / job.fps,
                "agents": agents,
            }));
        }
    };
    keep(first, &first_frame);
    let mut file = Writer::create(&job.out, &export, &first_frame, job.reduce)?;
    let progress = ProgressBar::new(frames as u64).with_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {eta} left")
            .expect("a valid template"),
    );
    progress.inc(1);
    for frame in first + 1..end {
        if asset::output::interrupted() {
            progress.abandon();
            bail!(
                "interrupted at frame {frame}; {} was not written",
                job.out.display()
            );
        }
        let matrices = cpu.frame(time(frame))?;
        keep(frame, &matrices);
        file.push_frame(&matrices)
            .with_context(|| format!("frame {frame}"))?;
        progress.inc(1);
    }
    let bytes = file.finish()?;
    progress.finish_and_clear();
    if let (Some(path), Some(world)) = (&job.world_json, world) {
        let joints: Vec<&str> = export
            .skeleton
            .joints()
            .iter()
            .map(|j| j.name.as_str())
            .collect();
        let world = serde_json::json!({
            "joints": joints,
            "agents": job.world_agents,
            "frames": world,
        });
        let text = serde_json::to_vec(&world).context("the world matrices' JSON")?;
        asset::output::write_file(path, &text)?;
        say!(
            "world       {} (agents {:?})",
            path.display(),
            job.world_agents
        );
    }
    let seconds = started.elapsed().as_secs_f64();
    say!(
        "export      {} ({:.1} MB: {agents} agents x {} joints x {frames} frames)",
        job.out.display(),
        bytes as f64 / 1e6,
        export.skeleton.len(),
    );
    say!(
        "speed       {:.1} s, {:.1} frames per second",
        seconds,
        frames as f64 / seconds.max(1e-9)
    );
    Ok(())
}

/// The format the output's extension picks.
enum Writer {
    Gltf(Box<GltfExport>),
    Usd(Box<UsdExport>),
}

impl Writer {
    fn create(
        path: &std::path::Path,
        crowd: &ExportCrowd,
        first: &[glam::Mat4],
        reduce: Option<f32>,
    ) -> Result<Writer> {
        Ok(match path.extension().and_then(|e| e.to_str()) {
            Some("usda") if reduce.is_some() => bail!(
                "--reduce: a USD layer's time samples hold every joint of an agent at once, so there is nothing to drop per joint; export .glb to reduce"
            ),
            Some("usda") => Writer::Usd(Box::new(UsdExport::create(path, crowd, first)?)),
            Some("glb" | "gltf") => Writer::Gltf(Box::new(GltfExport::create(path, crowd, first, reduce)?)),
            _ => bail!(
                "{}: give a file name ending in .glb, .gltf or .usda",
                path.display()
            ),
        })
    }

    fn push_frame(&mut self, world: &[glam::Mat4]) -> Result<()> {
        match self {
            Writer::Gltf(w) => w.push_frame(world)?,
            Writer::Usd(w) => w.push_frame(world)?,
        }
        Ok(())
    }

    /// Bytes written.
    fn finish(self) -> Result<u64> {
        Ok(match self {
            Writer::Gltf(w) => w.finish()?,
            Writer::Usd(w) => w.finish()?,
        })
    }
}
