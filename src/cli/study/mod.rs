//! `crowd study`: the experiments of pedestrian dynamics run on crowd, with the published
//! figures drawn beside crowd's.

mod bottleneck;
mod counterflow;
mod fundamental;

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};

use super::args::{check_validation, GpuArgs};
use super::simulate::Backend;
use super::values;
use crowd::asset;
use crowd::render::simulation::SimulationPass;
use crowd::sim::scenario::{Avoidance, CrowdModel, KeepRight, Simulation};
use crowd::vk::GpuContext;

/// Run a published pedestrian experiment on crowd and chart it against the measurements.
#[derive(clap::Args)]
pub struct StudyArgs {
    #[command(subcommand)]
    pub study: Study,
}

#[derive(clap::Subcommand)]
pub enum Study {
    Bottleneck(BottleneckArgs),
    Counterflow(CounterflowArgs),
    FundamentalDiagram(FundamentalArgs),
}

/// Where a study's runs step.
#[derive(clap::Args)]
pub struct StudyBackend {
    /// Where the steps run (the GPU backend reads every step back to measure it).
    #[arg(long, value_enum, default_value = "cpu")]
    pub backend: Backend,
    #[command(flatten)]
    pub gpu: GpuArgs,
}

impl StudyBackend {
    fn context(&self) -> Result<Option<GpuContext>> {
        Ok(match self.backend {
            Backend::Cpu => None,
            Backend::Gpu => Some(GpuContext::new(&self.gpu.options())?),
        })
    }
}

/// The periodic corridor and the run the corridor studies share.
#[derive(clap::Args)]
pub struct CorridorArgs {
    /// The people's radius, metres.
    #[arg(long, default_value_t = 0.25, allow_hyphen_values = true, value_parser = values::number(0.1, 0.4, "metres"))]
    pub radius: f32,
    /// The corridor's length (its period) and width, metres.
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true, value_parser = values::number(20.0, 500.0, "metres"))]
    pub length: f32,
    #[arg(long, default_value_t = 4.0, allow_hyphen_values = true, value_parser = values::number(1.0, 20.0, "metres"))]
    pub width: f32,
    /// Seconds before measuring, and seconds measured.
    #[arg(long, default_value_t = 20.0, allow_hyphen_values = true, value_parser = values::number(0.0, 600.0, "seconds"))]
    pub warmup: f32,
    #[arg(long, default_value_t = 40.0, allow_hyphen_values = true, value_parser = values::number(1.0, 3600.0, "seconds"))]
    pub seconds: f32,
    #[arg(long, default_value_t = 1, allow_hyphen_values = true, value_parser = values::seed)]
    pub seed: u64,
}

/// People walk one way round a periodic corridor at each density: their speed and the flow
/// per metre of width against the density, measured as the corridor experiments measure them
/// (after a warm-up, in an area and across a line), beside Weidmann's fundamental diagram.
#[derive(clap::Args)]
pub struct FundamentalArgs {
    /// Densities, per square metre, comma-separated (bodies of radius r pack hexagonally up
    /// to 1 / (2 sqrt(3) r^2): 4.6 at 0.25 m).
    #[arg(long, value_delimiter = ',', default_value = "0.5,1,1.5,2,2.5,3,3.5,4", allow_hyphen_values = true, value_parser = values::number(0.05, 8.0, "per square metre"))]
    pub densities: Vec<f32>,
    #[command(flatten)]
    pub corridor: CorridorArgs,
    /// Each density's figures as CSV.
    #[arg(long, default_value = "out/study-fundamental-diagram.csv", value_parser = values::path)]
    pub csv: PathBuf,
    /// Speed and flow against density (PNG).
    #[arg(long, default_value = "out/study-fundamental-diagram.png", value_parser = values::path)]
    pub plot: PathBuf,
    #[command(flatten)]
    pub backend: StudyBackend,
}

/// Two blocks of pedestrians walk against each other round a periodic corridor at each
/// density: how fast each walks its own way and whether they form lanes, against what people
/// do (moving, in lanes, up to about 2 per m^2 per direction).
#[derive(clap::Args)]
pub struct CounterflowArgs {
    /// Each block's density in its half of the corridor, per square metre, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0.5,1,1.5,2", allow_hyphen_values = true, value_parser = values::number(0.05, 4.0, "per square metre"))]
    pub densities: Vec<f32>,
    /// How far apart the blocks start at both their ends, metres: they walk into each other,
    /// as the experiments' groups do, rather than start pressed together.
    #[arg(long, default_value_t = 5.0, allow_hyphen_values = true, value_parser = values::number(0.0, 200.0, "metres"))]
    pub gap: f32,
    #[command(flatten)]
    pub corridor: CorridorArgs,
    /// Each density's figures as CSV.
    #[arg(long, default_value = "out/study-counterflow.csv", value_parser = values::path)]
    pub csv: PathBuf,
    /// Speeds and lane index against density (PNG).
    #[arg(long, default_value = "out/study-counterflow.png", value_parser = values::path)]
    pub plot: PathBuf,
    #[command(flatten)]
    pub backend: StudyBackend,
}

/// A room empties through a door of each width: flow per metre of door against its width,
/// beside the experiments' 1.9 persons per metre per second (Seyfried et al. 2009, Kretz et
/// al. 2006, Liddle et al. 2011).
#[derive(clap::Args)]
pub struct BottleneckArgs {
    /// Door widths, metres, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0.8,1.0,1.2,1.6,2.0,2.5", allow_hyphen_values = true, value_parser = values::number(0.6, 10.0, "metres"))]
    pub widths: Vec<f32>,
    /// People in the room, placed at random in front of the door.
    #[arg(long, default_value_t = 150, allow_hyphen_values = true, value_parser = values::whole::<usize>(2, 2000, "agents"))]
    pub agents: usize,
    /// Their density in the room, per square metre.
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true, value_parser = values::number(0.1, 3.0, "per square metre"))]
    pub density: f32,
    /// Seeds of the placements, comma-separated: each width runs once per seed.
    #[arg(long, value_delimiter = ',', default_value = "1,2,3", allow_hyphen_values = true, value_parser = values::seed)]
    pub seeds: Vec<u64>,
    /// The longest a run lasts, seconds.
    #[arg(long, default_value_t = 150.0, allow_hyphen_values = true, value_parser = values::number(1.0, 3600.0, "seconds"))]
    pub seconds: f32,
    /// Each run as CSV.
    #[arg(long, default_value = "out/study-bottleneck.csv", value_parser = values::path)]
    pub csv: PathBuf,
    /// Flow per metre against width (PNG).
    #[arg(long, default_value = "out/study-bottleneck.png", value_parser = values::path)]
    pub plot: PathBuf,
    /// Pedestrians (the default: slowed by the density ahead, personal space giving way in
    /// a crowd, taking turns at the door) or RVO2's agents (each at its preferred speed).
    #[arg(long, value_enum, default_value = "pedestrian")]
    pub model: Model,
    #[command(flatten)]
    pub backend: StudyBackend,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Model {
    Orca,
    Pedestrian,
}

impl Model {
    fn people(self) -> &'static str {
        match self {
            Model::Orca => "ORCA agents",
            Model::Pedestrian => "pedestrians",
        }
    }
}

pub fn run(args: &StudyArgs) -> Result<()> {
    match &args.study {
        Study::Bottleneck(b) => bottleneck::run(b),
        Study::Counterflow(c) => counterflow::run(c),
        Study::FundamentalDiagram(f) => fundamental::run(f),
    }
}

/// Steps `sim` up to `steps` times on the CPU, or on `ctx`'s GPU (its state read back after
/// every step), handing each step's state to `after`, which says whether to stop.
fn step_through(
    sim: &mut Simulation,
    ctx: Option<&GpuContext>,
    steps: usize,
    mut after: impl FnMut(&Simulation) -> bool,
) -> Result<()> {
    let pass = ctx
        .map(|ctx| SimulationPass::new(ctx, sim, None))
        .transpose()?;
    for _ in 0..steps {
        if asset::output::interrupted() {
            bail!("interrupted; no CSV or chart was written");
        }
        match (&pass, ctx) {
            (Some(pass), Some(ctx)) => {
                pass.run(ctx, 1, None)?;
                pass.download(ctx, sim, None)?;
            }
            _ => sim.step(),
        }
        if after(sim) {
            break;
        }
    }
    Ok(())
}

/// Writes a study's CSV and chart, says where, and fails if the GPU's validation reported
/// errors.
fn finish(
    csv_path: &Path,
    csv: &str,
    plot: &Path,
    chart: impl FnOnce(&Path) -> Result<()>,
    ctx: Option<&GpuContext>,
) -> Result<()> {
    asset::output::write_file(csv_path, csv.as_bytes())?;
    chart(plot)?;
    say!("csv         {}", csv_path.display());
    say!("chart       {}", plot.display());
    if let Some(ctx) = ctx {
        check_validation(ctx)?;
    }
    Ok(())
}

/// How the studies' people look ahead: the shipped human-scale scenarios' parameters.
fn human_avoidance(model: CrowdModel, keep_right: KeepRight) -> Avoidance {
    Avoidance {
        neighbor_dist: 6.0,
        max_neighbors: 10,
        time_horizon: 3.0,
        time_horizon_obst: 2.0,
        margin: 0.03,
        model,
        keep_right,
    }
}

/// The device a study ran on, for its header.
fn device_name(ctx: Option<&GpuContext>) -> String {
    ctx.map_or_else(|| "CPU, one thread".to_string(), GpuContext::device_name)
}
