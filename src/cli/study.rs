//! `crowd study`: the experiments of pedestrian dynamics run on crowd, with the published
//! figures drawn beside crowd's.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Result};
use glam::Vec2;
use plotters::prelude::*;

use super::values;
use crowd::asset;
use crowd::sim::measure::{Measure, Measurements};
use crowd::sim::scenario::{
    Avoidance, CrowdModel, Goals, Group, KeepRight, Placement, Scenario, Simulation,
};

/// Run a published pedestrian experiment on crowd and chart it against the measurements.
#[derive(clap::Args)]
pub struct StudyArgs {
    #[command(subcommand)]
    pub study: Study,
}

#[derive(clap::Subcommand)]
pub enum Study {
    Bottleneck(BottleneckArgs),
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
}

/// The experiments' flow through a door, persons per metre of width per second.
const EXPERIMENT_FLOW: f64 = 1.9;
/// The room's width across the door's wall, metres.
const ROOM_WIDTH: f32 = 11.0;

pub fn run(args: &StudyArgs) -> Result<()> {
    match &args.study {
        Study::Bottleneck(b) => bottleneck(b),
    }
}

/// One run through one door.
struct DoorRun {
    width: f32,
    seed: u64,
    /// Agents through the door, and those the stuck rule counts at the end.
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
    say!(
        "study       bottleneck: {} people at {} per m^2 in a room {ROOM_WIDTH} m wide leave by a door, up to {} s, seeds {:?}",
        args.agents,
        args.density,
        args.seconds,
        args.seeds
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
            let run = door_run(args, width, seed)?;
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
    asset::output::write_file(&args.csv, csv.as_bytes())?;
    chart(&args.plot, &runs)?;
    say!("csv         {}", args.csv.display());
    say!("chart       {}", args.plot.display());
    Ok(())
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
        avoidance: Avoidance {
            neighbor_dist: 6.0,
            max_neighbors: 10,
            time_horizon: 3.0,
            time_horizon_obst: 2.0,
            margin: 0.03,
            model: CrowdModel::Orca,
            keep_right: KeepRight::Always,
        },
        groups: vec![Group {
            count: args.agents,
            placement: Placement::Random {
                min: Vec2::new(-0.5 - depth, -half + 0.5),
                max: Vec2::new(-0.5, half - 0.5),
            },
            goals: Goals::Waypoints(vec![Vec2::new(0.5, 0.0), Vec2::new(30.0, 0.0)]),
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

fn door_run(args: &BottleneckArgs, width: f32, seed: u64) -> Result<DoorRun> {
    let (scenario, line) = room(args, width);
    let mut sim = Simulation::new(&scenario, seed)
        .map_err(|e| anyhow::anyhow!("the bottleneck of {width} m, seed {seed}: {e}"))?;
    let mut measured = Measurements::new(vec![line], sim.dt(), &sim.positions);
    let steps = (f64::from(args.seconds) / f64::from(sim.dt())).round() as usize;
    for _ in 0..steps {
        if asset::output::interrupted() {
            bail!("interrupted; no CSV or chart was written");
        }
        sim.step();
        measured.record(&sim.positions, &sim.velocities);
        if sim.finished() {
            break;
        }
    }
    let times = measured.crossing_times(0);
    Ok(DoorRun {
        width,
        seed,
        out: times.len(),
        stuck: sim.metrics().stuck,
        first: times.first().copied(),
        last: times.last().copied(),
    })
}

/// Flow per metre against door width: each run, the mean per width, and the experiments.
fn chart(path: &Path, runs: &[DoorRun]) -> Result<()> {
    const SIZE: (u32, u32) = (1000, 650);
    let mut rgb = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    draw(&mut rgb, SIZE, runs)
        .map_err(|e| anyhow::anyhow!("{}: cannot draw the chart: {e}", path.display()))?;
    Ok(asset::output::write_png_rgb(path, SIZE.0, SIZE.1, &rgb)?)
}

fn draw(rgb: &mut [u8], size: (u32, u32), runs: &[DoorRun]) -> std::result::Result<(), String> {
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
        .label("crowd: mean over the seeds")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
    chart
        .draw_series(per_metre.iter().map(|&p| Circle::new(p, 5, color.filled())))
        .map_err(|e| e.to_string())?;
    super::chart::legend(&mut chart, 15, SeriesLabelPosition::LowerRight)?;
    root.present().map_err(|e| e.to_string())
}
