//! `crowd study bottleneck`: people leaving a room through doors of several widths, their flow
//! beside the experiments'.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{bail, Result};
use glam::Vec2;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{device_name, finish, human_avoidance, step_through, BottleneckArgs, Model};
use crate::cli::chart;
use crowd::asset;
use crowd::sim::measure::{Measure, Measurements};
use crowd::sim::scenario::{
    CrowdModel, Goals, Group, KeepRight, Placement, Scenario, Simulation, Waypoint,
};
use crowd::vk::GpuContext;

/// The experiments' flow through a door, persons per metre of width per second.
const EXPERIMENT_FLOW: f64 = 1.9;
/// The room's width across the door's wall, metres.
const ROOM_WIDTH: f32 = 11.0;

/// One run through one door.
struct DoorRun {
    width: f32,
    seed: u64,
    /// Agents beyond the door at the end, and those the stuck rule counts in the room.
    out: usize,
    stuck: usize,
    /// Crossings of the door's line outwards (one who steps back in and out again crosses
    /// twice, as the experiments' line counts).
    crossings: usize,
    first: Option<f32>,
    last: Option<f32>,
}

impl DoorRun {
    /// The flow while the door flows: crossings after the first over the time from the first
    /// to the last, per second.
    fn flow(&self) -> Option<f64> {
        match (self.first, self.last) {
            (Some(a), Some(b)) if b > a && self.crossings > 1 => {
                Some((self.crossings - 1) as f64 / f64::from(b - a))
            }
            _ => None,
        }
    }
}

pub(super) fn run(args: &BottleneckArgs) -> Result<()> {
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
        out: sim.positions.iter().filter(|at| at.x > 0.0).count(),
        stuck,
        crossings: times.len(),
        first: times.first().copied(),
        last: times.last().copied(),
    })
}

/// Flow per metre against door width: each run, the mean per width, and the experiments.
fn chart(path: &Path, runs: &[DoorRun], model: Model) -> Result<()> {
    chart::write_png(path, (1000, 650), |root| draw(root, runs, model))
}

fn draw(
    root: &DrawingArea<BitMapBackend<'_>, Shift>,
    runs: &[DoorRun],
    model: Model,
) -> std::result::Result<(), String> {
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
    let mut chart = ChartBuilder::on(root)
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
    chart::legend(&mut chart, 15, SeriesLabelPosition::LowerRight)?;
    Ok(())
}
