//! `crowd study`: the experiments of pedestrian dynamics run on crowd, with the published
//! figures drawn beside crowd's.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Result};
use glam::Vec2;
use plotters::prelude::*;

use super::args::{check_validation, GpuArgs};
use super::simulate::Backend;
use super::values;
use crowd::asset;
use crowd::render::simulation::SimulationPass;
use crowd::sim::density;
use crowd::sim::measure::{Measure, MeasureValue, Measurements};
use crowd::sim::neighbors::Period;
use crowd::sim::scenario::{
    Avoidance, CrowdModel, Goals, Group, KeepRight, Placement, Scenario, Simulation, Waypoint,
};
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

/// People walk one way round a periodic corridor at each density: their speed and the flow
/// per metre of width against the density, measured as the corridor experiments measure them
/// (after a warm-up, in an area and across a line), beside Weidmann's fundamental diagram.
#[derive(clap::Args)]
pub struct FundamentalArgs {
    /// Densities, per square metre, comma-separated (bodies of radius r pack hexagonally up
    /// to 1 / (2 sqrt(3) r^2): 4.6 at 0.25 m).
    #[arg(long, value_delimiter = ',', default_value = "0.5,1,1.5,2,2.5,3,3.5,4", allow_hyphen_values = true, value_parser = values::number(0.05, 8.0, "per square metre"))]
    pub densities: Vec<f32>,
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
    /// Each density's figures as CSV.
    #[arg(long, default_value = "out/study-fundamental-diagram.csv", value_parser = values::path)]
    pub csv: PathBuf,
    /// Speed and flow against density (PNG).
    #[arg(long, default_value = "out/study-fundamental-diagram.png", value_parser = values::path)]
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

/// The experiments' flow through a door, persons per metre of width per second.
const EXPERIMENT_FLOW: f64 = 1.9;
/// The room's width across the door's wall, metres.
const ROOM_WIDTH: f32 = 11.0;

pub fn run(args: &StudyArgs) -> Result<()> {
    match &args.study {
        Study::Bottleneck(b) => bottleneck(b),
        Study::FundamentalDiagram(f) => fundamental_diagram(f),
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

/// One run through one door.
struct DoorRun {
    width: f32,
    seed: u64,
    /// Agents through the door, and those the stuck rule counts in the room at the end.
    out: usize,
    stuck: usize,
    first: Option<f32>,
    last: Option<f32>,
}

impl DoorRun {
    /// The flow while the door flows: crossings after the first over the time from the first
    /// to the last, per second.
    fn flow(&self) -> Option<f64> {
        match (self.first, self.last) {
            (Some(a), Some(b)) if b > a && self.out > 1 => {
                Some((self.out - 1) as f64 / f64::from(b - a))
            }
            _ => None,
        }
    }
}

fn bottleneck(args: &BottleneckArgs) -> Result<()> {
    asset::output::check_outputs(&[("--csv", Some(&args.csv)), ("--plot", Some(&args.plot))])?;
    if args.widths.is_empty() || args.seeds.is_empty() {
        bail!("give one or more --widths and --seeds");
    }
    asset::output::stop_on_signals();
    let ctx = args.backend.context()?;
    say!(
        "study       bottleneck: {} {} at {} per m^2 in a room {ROOM_WIDTH} m wide leave by a door, up to {} s, seeds {:?}, on {}",
        args.agents,
        args.model.people(),
        args.density,
        args.seconds,
        args.seeds,
        device_name(ctx.as_ref())
    );
    say!(
        "{:>8}  {:>5}  {:>9}  {:>6}  {:>10}  {:>10}  {:>9}  {:>14}",
        "width",
        "seed",
        "out",
        "stuck",
        "first (s)",
        "last (s)",
        "flow /s",
        "flow /(m s)"
    );
    let mut runs = Vec::new();
    for &width in &args.widths {
        for &seed in &args.seeds {
            let run = door_run(args, width, seed, ctx.as_ref())?;
            say!(
                "{:>6.2} m  {seed:>5}  {:>4} of {:<3} {:>6}  {:>10}  {:>10}  {:>9}  {:>14}",
                width,
                run.out,
                args.agents,
                run.stuck,
                run.first.map_or("-".into(), |t| format!("{t:.1}")),
                run.last.map_or("-".into(), |t| format!("{t:.1}")),
                run.flow().map_or("-".into(), |f| format!("{f:.2}")),
                run.flow()
                    .map_or("-".into(), |f| format!("{:.2}", f / f64::from(width)))
            );
            runs.push(run);
        }
    }
    say!("(flow: crossings after the first over the time from the first to the last; the experiments: about {EXPERIMENT_FLOW} per m and s)");
    let mut csv =
        String::from("width_m,seed,agents,out,stuck,first_s,last_s,flow_per_s,flow_per_m_s\n");
    for r in &runs {
        let cell = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{}",
            r.width,
            r.seed,
            args.agents,
            r.out,
            r.stuck,
            cell(r.first.map(f64::from)),
            cell(r.last.map(f64::from)),
            cell(r.flow()),
            cell(r.flow().map(|f| f / f64::from(r.width)))
        );
    }
    finish(
        &args.csv,
        &csv,
        &args.plot,
        |p| chart(p, &runs, args.model),
        ctx.as_ref(),
    )
}

/// The room: `agents` at random in front of a door of `width` in its east wall at x = 0,
/// heading through the door's middle to a point 30 m beyond; a line across the door counts
/// them out.
fn room(args: &BottleneckArgs, width: f32) -> (Scenario, Measure) {
    let half = ROOM_WIDTH / 2.0;
    let depth = args.agents as f32 / args.density / (ROOM_WIDTH - 1.0);
    let back = -depth - 1.5;
    let door = width / 2.0;
    let wall = |a: (f32, f32), b: (f32, f32)| vec![Vec2::new(a.0, a.1), Vec2::new(b.0, b.1)];
    let scenario = Scenario {
        name: format!("bottleneck {width} m"),
        dt: 1.0 / 30.0,
        seconds: args.seconds,
        avoidance: human_avoidance(
            match args.model {
                Model::Orca => CrowdModel::Orca,
                Model::Pedestrian => CrowdModel::Pedestrian,
            },
            KeepRight::Always,
        ),
        groups: vec![Group {
            count: args.agents,
            placement: Placement::Random {
                min: Vec2::new(-0.5 - depth, -half + 0.5),
                max: Vec2::new(-0.5, half - 0.5),
            },
            // Through the door's middle: aiming through it as a portal, at its point nearest
            // each, crowds its posts (1.43-1.67 per m and s from 1.6 to 2.5 m, seed 1).
            goals: Goals::Waypoints(vec![
                Waypoint::point(Vec2::new(0.5, 0.0)),
                Waypoint::point(Vec2::new(30.0, 0.0)),
            ]),
            speed: 1.3,
            speed_spread: 0.2,
            max_speed_factor: 2.0 / 1.3,
            radius: 0.25,
            arrive: 1.0,
        }],
        period: None,
        obstacles: vec![
            wall((back, -half), (0.0, -half)),
            wall((back, half), (0.0, half)),
            wall((back, -half), (back, half)),
            wall((0.0, -half), (0.0, -door)),
            wall((0.0, door), (0.0, half)),
        ],
    };
    let line = Measure::Line {
        name: "door".into(),
        from: Vec2::new(0.0, door),
        to: Vec2::new(0.0, -door),
    };
    (scenario, line)
}

fn door_run(
    args: &BottleneckArgs,
    width: f32,
    seed: u64,
    ctx: Option<&GpuContext>,
) -> Result<DoorRun> {
    let (scenario, line) = room(args, width);
    let mut sim = Simulation::new(&scenario, seed)
        .map_err(|e| anyhow::anyhow!("the bottleneck of {width} m, seed {seed}: {e}"))?;
    let mut measured = Measurements::new(vec![line], sim.dt(), &sim.positions);
    let steps = (f64::from(args.seconds) / f64::from(sim.dt())).round() as usize;
    step_through(&mut sim, ctx, steps, |sim| {
        measured.record(&sim.positions, &sim.velocities);
        sim.finished()
    })?;
    let times = measured.crossing_times(0);
    // Stuck in the room (x < 0), not among those beyond the door crowding at their goal.
    let stuck = sim
        .progress()
        .iter()
        .zip(&sim.positions)
        .filter(|(p, at)| p.is_stuck() && at.x < 0.0)
        .count();
    Ok(DoorRun {
        width,
        seed,
        out: times.len(),
        stuck,
        first: times.first().copied(),
        last: times.last().copied(),
    })
}

/// Flow per metre against door width: each run, the mean per width, and the experiments.
fn chart(path: &Path, runs: &[DoorRun], model: Model) -> Result<()> {
    const SIZE: (u32, u32) = (1000, 650);
    let mut rgb = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    draw(&mut rgb, SIZE, runs, model)
        .map_err(|e| anyhow::anyhow!("{}: cannot draw the chart: {e}", path.display()))?;
    Ok(asset::output::write_png_rgb(path, SIZE.0, SIZE.1, &rgb)?)
}

fn draw(
    rgb: &mut [u8],
    size: (u32, u32),
    runs: &[DoorRun],
    model: Model,
) -> std::result::Result<(), String> {
    super::chart::register_font();
    let root = BitMapBackend::with_buffer(rgb, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let per_metre: Vec<(f64, f64)> = runs
        .iter()
        .filter_map(|r| Some((f64::from(r.width), r.flow()? / f64::from(r.width))))
        .collect();
    let wide = runs.iter().map(|r| f64::from(r.width)).fold(1.0, f64::max) + 0.3;
    let top = per_metre
        .iter()
        .map(|p| p.1)
        .fold(EXPERIMENT_FLOW, f64::max)
        * 1.25;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "crowd study bottleneck: flow through a door",
            ("sans-serif", 22),
        )
        .margin(20)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..wide, 0.0..top)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("door width (m)")
        .y_desc("flow per metre of door (1/(m s))")
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    let reference = RGBColor(120, 120, 120);
    chart
        .draw_series(LineSeries::new(
            [(0.0, EXPERIMENT_FLOW), (wide, EXPERIMENT_FLOW)],
            reference.stroke_width(2),
        ))
        .map_err(|e| e.to_string())?
        .label("experiments: about 1.9 (Seyfried 2009, Kretz 2006, Liddle 2011)")
        .legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 20, y)], reference.stroke_width(2))
        });
    let color = Palette99::pick(0).to_rgba();
    let mut widths: Vec<f64> = runs.iter().map(|r| f64::from(r.width)).collect();
    widths.dedup();
    let means: Vec<(f64, f64)> = widths
        .iter()
        .filter_map(|&w| {
            let at: Vec<f64> = per_metre.iter().filter(|p| p.0 == w).map(|p| p.1).collect();
            (!at.is_empty()).then(|| (w, at.iter().sum::<f64>() / at.len() as f64))
        })
        .collect();
    chart
        .draw_series(LineSeries::new(means, color.stroke_width(3)))
        .map_err(|e| e.to_string())?
        .label(format!("crowd, {}: mean over the seeds", model.people()))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
    chart
        .draw_series(per_metre.iter().map(|&p| Circle::new(p, 5, color.filled())))
        .map_err(|e| e.to_string())?;
    super::chart::legend(&mut chart, 15, SeriesLabelPosition::LowerRight)?;
    root.present().map_err(|e| e.to_string())
}

/// Weidmann's free walking speed, m/s.
const WEIDMANN_FREE: f64 = 1.34;

/// One density's run round the periodic corridor.
struct DensityRun {
    /// The density asked for, and what the area measured.
    asked: f32,
    density: f64,
    speed: Option<f64>,
    /// Crossings of the line per second per metre of width.
    flow: f64,
    collisions: f64,
    deepest: f32,
    stuck: usize,
}

/// Weidmann's walking speed at `rho`, m/s.
fn weidmann_speed(rho: f64) -> f64 {
    WEIDMANN_FREE * f64::from(density::weidmann(rho as f32))
}

/// The periodic corridor at `rho`: pedestrians packed hexagonally along its whole length,
/// walking along +x, measured in an area 4 m long and across a line in its middle.
fn corridor(args: &FundamentalArgs, rho: f32) -> (Scenario, Vec<Measure>) {
    let (half_l, half_w) = (args.length / 2.0, args.width / 2.0);
    let count = (rho * args.length * args.width).round().max(1.0) as usize;
    let wall = |z: f32| vec![Vec2::new(-half_l - 5.0, z), Vec2::new(half_l + 5.0, z)];
    let scenario = Scenario {
        name: format!("periodic corridor at {rho} /m^2"),
        dt: 1.0 / 30.0,
        seconds: args.warmup + args.seconds,
        avoidance: human_avoidance(CrowdModel::Pedestrian, KeepRight::Oncoming),
        groups: vec![Group {
            count,
            placement: Placement::Hexagonal {
                min: Vec2::new(-half_l, -half_w + args.radius),
                max: Vec2::new(half_l, half_w - args.radius),
            },
            goals: Goals::Heading(Vec2::X),
            speed: 1.3,
            speed_spread: 0.2,
            max_speed_factor: 2.0 / 1.3,
            radius: args.radius,
            arrive: 1.0,
        }],
        obstacles: vec![wall(half_w), wall(-half_w)],
        period: Some(Period {
            start: -half_l,
            length: args.length,
        }),
    };
    let measures = vec![
        Measure::Area {
            name: "middle".into(),
            polygon: vec![
                Vec2::new(-2.0, -half_w),
                Vec2::new(2.0, -half_w),
                Vec2::new(2.0, half_w),
                Vec2::new(-2.0, half_w),
            ],
        },
        Measure::Line {
            name: "gate".into(),
            from: Vec2::new(0.0, half_w),
            to: Vec2::new(0.0, -half_w),
        },
    ];
    (scenario, measures)
}

fn density_run(args: &FundamentalArgs, rho: f32, ctx: Option<&GpuContext>) -> Result<DensityRun> {
    let (scenario, measures) = corridor(args, rho);
    let mut sim = Simulation::new(&scenario, args.seed).map_err(|e| {
        anyhow::anyhow!(
            "the corridor at {rho} per m^2 with radius {} m: {e}",
            args.radius
        )
    })?;
    let warmup = (f64::from(args.warmup) / f64::from(sim.dt())).round() as usize;
    let steps = (f64::from(args.seconds) / f64::from(sim.dt())).round() as usize;
    step_through(&mut sim, ctx, warmup, |_| false)?;
    let mut measured =
        Measurements::new(measures, sim.dt(), &sim.positions).with_period(sim.period());
    step_through(&mut sim, ctx, steps, |sim| {
        measured.record(&sim.positions, &sim.velocities);
        false
    })?;
    let metrics = sim.metrics();
    let totals = measured.totals();
    let (density, speed) = match totals[0] {
        MeasureValue::Area { density, speed } => (density, speed),
        MeasureValue::Line { .. } => unreachable!("the first measure is the area"),
    };
    let flow = match totals[1] {
        MeasureValue::Line { left, right, .. } => {
            (left as f64 - right as f64).abs() / f64::from(args.seconds) / f64::from(args.width)
        }
        MeasureValue::Area { .. } => unreachable!("the second measure is the line"),
    };
    Ok(DensityRun {
        asked: rho,
        density,
        speed,
        flow,
        collisions: metrics.collisions_per_agent_step,
        deepest: metrics.max_penetration_m,
        stuck: metrics.stuck,
    })
}

fn fundamental_diagram(args: &FundamentalArgs) -> Result<()> {
    asset::output::check_outputs(&[("--csv", Some(&args.csv)), ("--plot", Some(&args.plot))])?;
    if args.densities.is_empty() {
        bail!("give one or more --densities");
    }
    asset::output::stop_on_signals();
    let ctx = args.backend.context()?;
    say!(
        "study       fundamental diagram: pedestrians of radius {} m round a periodic corridor {} m long and {} m wide, {} s warm-up then {} s measured, on {}",
        args.radius,
        args.length,
        args.width,
        args.warmup,
        args.seconds,
        device_name(ctx.as_ref())
    );
    say!(
        "{:>9}  {:>9}  {:>11}  {:>9}  {:>13}  {:>11}  {:>10}  {:>8}  {:>5}",
        "asked",
        "measured",
        "speed (m/s)",
        "Weidmann",
        "flow /(m s)",
        "rho v",
        "collisions",
        "deepest",
        "stuck"
    );
    let mut runs = Vec::new();
    for &rho in &args.densities {
        let run = density_run(args, rho, ctx.as_ref())?;
        say!(
            "{:>9.2}  {:>9.3}  {:>11}  {:>9.3}  {:>13.3}  {:>11}  {:>10.5}  {:>6.3} m  {:>5}",
            run.asked,
            run.density,
            run.speed.map_or("-".into(), |v| format!("{v:.3}")),
            weidmann_speed(run.density),
            run.flow,
            run.speed
                .map_or("-".into(), |v| format!("{:.3}", v * run.density)),
            run.collisions,
            run.deepest,
            run.stuck
        );
        runs.push(run);
    }
    say!("(measured: agents per m^2 in a 4 m area across the corridor and their mean speed; flow: net crossings of a line across it per second and metre; Weidmann: 1.34 (1 - exp(-1.913 (1/rho - 1/5.4))) at the measured density)");
    let mut csv = String::from(
        "asked_per_m2,density_per_m2,speed_m_s,weidmann_m_s,flow_per_m_s,collisions_per_agent_step,deepest_m,stuck\n",
    );
    for r in &runs {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{}",
            r.asked,
            r.density,
            r.speed.map_or(String::new(), |v| v.to_string()),
            weidmann_speed(r.density),
            r.flow,
            r.collisions,
            r.deepest,
            r.stuck
        );
    }
    finish(
        &args.csv,
        &csv,
        &args.plot,
        |p| fundamental_chart(p, &runs),
        ctx.as_ref(),
    )
}

/// Speed and flow per metre against density, crowd's points over Weidmann's curves.
fn fundamental_chart(path: &Path, runs: &[DensityRun]) -> Result<()> {
    const SIZE: (u32, u32) = (1300, 600);
    let mut rgb = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    draw_fundamental(&mut rgb, SIZE, runs)
        .map_err(|e| anyhow::anyhow!("{}: cannot draw the chart: {e}", path.display()))?;
    Ok(asset::output::write_png_rgb(path, SIZE.0, SIZE.1, &rgb)?)
}

fn draw_fundamental(
    rgb: &mut [u8],
    size: (u32, u32),
    runs: &[DensityRun],
) -> std::result::Result<(), String> {
    super::chart::register_font();
    let root = BitMapBackend::with_buffer(rgb, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(
            "crowd study fundamental-diagram: a periodic corridor at each density",
            ("sans-serif", 22),
        )
        .map_err(|e| e.to_string())?;
    let panels = root.split_evenly((1, 2));
    let densest = runs.iter().map(|r| r.density).fold(4.0, f64::max) + 0.5;
    let curve = |f: fn(f64) -> f64| -> Vec<(f64, f64)> {
        (1..=200)
            .map(|k| densest * k as f64 / 200.0)
            .map(|rho| (rho, f(rho)))
            .collect()
    };
    let reference = RGBColor(120, 120, 120);
    let color = Palette99::pick(0).to_rgba();
    type Panel = (
        &'static str,
        f64,
        fn(f64) -> f64,
        fn(&DensityRun) -> Option<(f64, f64)>,
    );
    let panels_of: [Panel; 2] = [
        (
            "speed (m/s)",
            1.6,
            |rho| weidmann_speed(rho),
            |r| r.speed.map(|v| (r.density, v)),
        ),
        (
            "flow per metre of width (1/(m s))",
            2.2,
            |rho| rho * weidmann_speed(rho),
            |r| Some((r.density, r.flow)),
        ),
    ];
    for (area, (label, top, reference_curve, point)) in panels.iter().zip(panels_of) {
        let mut chart = ChartBuilder::on(area)
            .margin(20)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..densest, 0.0..top)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("density (1/m^2)")
            .y_desc(label)
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(LineSeries::new(
                curve(reference_curve),
                reference.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label("Weidmann (1993)")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], reference.stroke_width(2))
            });
        let points: Vec<(f64, f64)> = runs.iter().filter_map(point).collect();
        chart
            .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label("crowd, pedestrian model")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
            });
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 5, color.filled())))
            .map_err(|e| e.to_string())?;
        super::chart::legend(&mut chart, 15, SeriesLabelPosition::UpperRight)?;
    }
    root.present().map_err(|e| e.to_string())
}
