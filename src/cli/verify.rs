//! `crowd verify`: the crowd animated on the CPU and on the GPU, every joint matrix compared.

use anyhow::{bail, Result};

use super::args::{check_crowd_fits, check_validation, ClipArgs, GpuArgs};
use super::values;
use crowd::anim::compare::{self, Comparison};
use crowd::anim::crowd::{Crowd, CrowdConfig};
use crowd::render::animate::{DispatchShape, Hierarchy};
use crowd::render::AnimatePass;
use crowd::vk::GpuContext;

/// Animate a crowd on the CPU and on the GPU and compare every joint matrix.
#[derive(clap::Args)]
pub struct VerifyArgs {
    /// Number of humans.
    #[arg(long, default_value_t = 1000, allow_hyphen_values = true, value_parser = values::humans)]
    pub humans: usize,
    /// Seed for the crowd's random parameters.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true, value_parser = values::seed)]
    pub seed: u64,
    /// Crowd times in seconds, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0,0.37,1.5,4.2,30", allow_hyphen_values = true, value_parser = values::time)]
    pub times: Vec<f32>,
    #[command(flatten)]
    pub clips: ClipArgs,
    /// Dispatch shape: a thread per agent, the same with its writes staged in workgroup
    /// memory and coalesced, or a thread per joint of each agent.
    #[arg(long, value_enum, default_value = "agent")]
    pub shape: Shape,
    /// How the agent shapes walk the skeleton: unrolled up to 8 joints and looped above
    /// (auto), or always one way.
    #[arg(long, value_enum, default_value = "auto")]
    pub hierarchy: HierarchyArg,
    #[command(flatten)]
    pub gpu: GpuArgs,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum HierarchyArg {
    Auto,
    Unrolled,
    Looped,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Shape {
    Agent,
    AgentCoalesced,
    Joint,
}

pub fn run(args: &VerifyArgs) -> Result<()> {
    let (humans, seed, times) = (args.humans, args.seed, &args.times);
    let shape = match args.shape {
        Shape::Agent => DispatchShape::AgentPerThread,
        Shape::AgentCoalesced => DispatchShape::AgentPerThreadCoalesced,
        Shape::Joint => DispatchShape::JointPerThread,
    };
    let hierarchy = match args.hierarchy {
        HierarchyArg::Auto => Hierarchy::Auto,
        HierarchyArg::Unrolled => Hierarchy::Unrolled,
        HierarchyArg::Looped => Hierarchy::Looped,
    };
    if times.is_empty() {
        bail!("--times: give at least one time");
    }
    let (skeleton, clips) = args.clips.load()?;
    let ctx = GpuContext::new(&args.gpu.options())?;
    check_crowd_fits(&ctx, humans, skeleton.len())?;
    let config = CrowdConfig::new(humans, seed);
    let crowd = Crowd::generate(skeleton, clips, &config)?;
    say!(
        "device      {}{}",
        ctx.device_name(),
        if ctx.validation_enabled() {
            " (validation on)"
        } else {
            ""
        }
    );
    say!(
        "crowd       {} humans x {} joints, seed {seed}, ground {:.0} m",
        humans,
        crowd.skeleton().len(),
        crowd.ground_size()
    );
    let built = std::time::Instant::now();
    let pass = AnimatePass::build(&ctx, &crowd, true, shape, hierarchy)?;
    let form = match shape {
        DispatchShape::JointPerThread => "a thread per joint",
        _ if hierarchy.unrolls(crowd.skeleton().len()) => "hierarchy unrolled",
        _ => "hierarchy looped",
    };
    say!(
        "pipeline    {form}, made in {:.2} s",
        built.elapsed().as_secs_f64()
    );
    let mut total = Comparison::default();
    for &t in times {
        let timing = pass.dispatch(&ctx, t, true)?;
        let comparison = compare::compare(&crowd.animate(t), &pass.world_matrices());
        let dispatch = timing
            .compute_ns
            .map_or("-".into(), |ns| format!("{:.3} ms", ns / 1e6));
        say!(
            "t = {t:<8} dispatch {dispatch:>11}   rotation {:.2e}   translation {:.2e} ({:.2e} x (1 + |p|))",
            comparison.max_rotation_error, comparison.max_translation_error, comparison.max_translation_ratio
        );
        total.merge(&comparison);
    }
    drop(pass);
    check_validation(&ctx)?;
    say!("compared    {} matrices", total.matrices);
    say!(
        "max error   rotation {:.3e} (tolerance {:.0e}), translation {:.3e} x (1 + |p|) (tolerance {:.0e})",
        total.max_rotation_error,
        compare::ROTATION_TOLERANCE,
        total.max_translation_ratio,
        compare::TRANSLATION_TOLERANCE
    );
    if !total.within_tolerance() {
        // `worst` counts matrices over all frames, each frame agent-major.
        let joints = crowd.skeleton().len();
        let per_frame = crowd.agents().len() * joints;
        let (frame, index) = (total.worst / per_frame, total.worst % per_frame);
        bail!(
            "GPU and CPU disagree beyond tolerance; worst at time {}, agent {}, joint {}",
            times[frame],
            index / joints,
            crowd.skeleton().joints()[index % joints].name
        );
    }
    say!("ok          GPU matches the CPU reference");
    Ok(())
}
