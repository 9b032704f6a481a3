//! `crowd poses`: model-space joint matrices of one character as JSON.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

use super::args::{check_validation, GpuArgs, ImportArgs};
use super::values;
use crowd::anim::skeleton::Skeleton;
use crowd::asset;
use crowd::vk::GpuContext;

/// Print model-space joint matrices of one character as JSON.
#[derive(clap::Args)]
pub struct PosesArgs {
    /// A clip file, or a shipped clip's name.
    #[arg(value_parser = values::name_or_path)]
    pub clip: String,
    /// Clip-local times in seconds, comma-separated; looping clips wrap.
    #[arg(
        long,
        value_delimiter = ',',
        required = true,
        allow_hyphen_values = true,
        value_parser = values::time
    )]
    pub times: Vec<f32>,
    /// Skeleton file to use instead of the one the clip names.
    #[arg(long, value_parser = values::path)]
    pub skeleton: Option<PathBuf>,
    /// Where to animate: the CPU reference or the Vulkan compute shader.
    #[arg(long, value_enum, default_value = "cpu")]
    pub backend: Backend,
    /// Loop the clip (keyframe clips loop when their file says so; imported ones only with this).
    #[arg(long = "loop")]
    pub looping: bool,
    #[command(flatten)]
    pub import: ImportArgs,
    #[command(flatten)]
    pub gpu: GpuArgs,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    Cpu,
    Gpu,
}

pub fn run(args: &PosesArgs) -> Result<()> {
    let path = asset::clip_path(&args.clip);
    let times = &args.times;
    let skeleton = load_skeleton_override(args.skeleton.as_deref())?;
    if skeleton.is_some() && asset::ClipFormat::of(&path) != asset::ClipFormat::Keyframes {
        bail!(
            "--skeleton is for keyframe XML clips; {} carries its own skeleton",
            path.display()
        );
    }
    let (skeleton, mut clip) =
        asset::load_clip_with(&path, skeleton.as_ref(), &args.import.options())?;
    if args.looping && clip.set_looping(true).is_err() {
        bail!(
            "--loop: {} has a single key, there is nothing to loop",
            path.display()
        );
    }
    let frames = match args.backend {
        Backend::Cpu => crowd::anim::poses::model_poses(&skeleton, &clip, times),
        Backend::Gpu => {
            let ctx = GpuContext::new(&args.gpu.options())?;
            let frames = crowd::render::poses::gpu_model_poses(&ctx, &skeleton, &clip, times);
            check_validation(&ctx)?;
            frames?
        }
    };
    let mut out = std::io::stdout().lock();
    crowd::asset::poses_json::write_json(&mut out, &skeleton, times, &frames)?;
    out.flush().context("writing to stdout")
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
