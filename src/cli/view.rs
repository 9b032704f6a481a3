//! `crowd view`: the crowd live in a window, the selected agent steered by keys.

use std::path::PathBuf;

use anyhow::{bail, Result};

use super::args::{parse_size, GpuArgs, LodArgs, LookArgs, SceneArgs, SceneChoice};
use super::values;

/// Watch the crowd live in a window and steer the selected agent.
#[derive(clap::Args)]
#[command(after_help = format!("Controls:\n{}", crowd::viewer::CONTROLS))]
pub struct ViewArgs {
    /// Number of humans.
    #[arg(long, default_value_t = 200, allow_hyphen_values = true, value_parser = values::humans)]
    pub humans: usize,
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Seed for the crowd's random parameters.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true, value_parser = values::seed)]
    pub seed: u64,
    /// Window size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Act out keys instead of reading them, with a fixed 1/30 s step, for example
    /// "wait 0.5; hold Left 1; press Tab; resize 640x480; press Escape"; the window closes
    /// when the script ends.
    #[arg(long)]
    pub script: Option<String>,
    /// Write the last frame to this PNG file when the window closes.
    #[arg(long, value_parser = values::path)]
    pub screenshot: Option<PathBuf>,
    #[command(flatten)]
    pub look: LookArgs,
    #[command(flatten)]
    pub lod: LodArgs,
    #[command(flatten)]
    pub gpu: GpuArgs,
}

pub fn run(args: &ViewArgs) -> Result<()> {
    let script = args
        .script
        .as_deref()
        .map(crowd::viewer::parse_script)
        .transpose()
        .map_err(|e| anyhow::anyhow!("--script: {e}"))?;
    let choice = SceneChoice {
        scene: &args.scene,
        look: &args.look,
        humans: args.humans,
        seed: args.seed,
    };
    let (scene, mesh) = choice.scene(None)?;
    let about = choice.describe(&scene);
    let report = crowd::viewer::run(crowd::viewer::ViewOptions {
        scene,
        steps_on: choice.steps_on(),
        about,
        gpu: args.gpu.options(),
        size: args.size,
        script,
        screenshot: args.screenshot.clone(),
        lod: args.lod.settings(mesh.is_some()),
        show_levels: args.lod.lod_colors,
        mesh,
    })?;
    say!(
        "presented   {} frames; swapchain built {} times",
        report.frames,
        report.swapchain_builds
    );
    match &report.walking {
        None => say!(
            "selected    agent {}: heading {:.2} deg (was {:.2}), rate {:.2}, clip {}",
            report.selected,
            report.heading_degrees,
            report.start_heading_degrees,
            report.rate,
            report.clip
        ),
        Some(walk) => say!(
            "selected    agent {}: heading {:.2} deg (was {:.2}), speed {:.2} m/s (desired {}), gait {}",
            report.selected,
            report.heading_degrees,
            report.start_heading_degrees,
            walk.speed,
            walk.desired_speed
                .map_or("by its steering, not the keys".into(), |v| format!("{v:.2} m/s")),
            walk.gait
        ),
    }
    if let Some((frame, frames)) = report.recorded_frame {
        say!("replay      recorded frame {frame} of 0 to {}", frames - 1);
    }
    if report.validation_errors > 0 {
        bail!(
            "{} Vulkan validation errors (printed above)",
            report.validation_errors
        );
    }
    Ok(())
}
