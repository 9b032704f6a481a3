//! `crowd study counterflow`: two blocks walking against each other round a periodic
//! corridor at several densities: how fast each walks its own way, and whether they form
//! lanes (the lane index of Rex and Löwen 2007).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{bail, Result};
use glam::Vec2;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{device_name, finish, human_avoidance, step_through, CounterflowArgs};
use crate::cli::chart;
use crowd::asset;
use crowd::sim::neighbors::Period;
use crowd::sim::scenario::{CrowdModel, Goals, Group, KeepRight, Placement, Scenario, Simulation};
use crowd::vk::GpuContext;

/// Others count towards an agent's lane within this distance across the corridor, metres: a
/// body's width, those in line with it all along the corridor (Rex and Löwen's lanes run the
/// system's length, so two blocks that meet and stop read as mixed, not as lanes).
const LANE_HALF_WIDTH: f32 = 0.25;

/// Walking its own way slower than this (m/s) on average, a crowd has locked.
const MOVING: f64 = 0.3;

/// One density's run.
struct CounterflowRun {
    /// Each block's density, per square metre of its half of the corridor.
    density: f32,
    /// Mean speed along its own direction, of the block walking +x and of the one walking -x.
    speeds: [f64; 2],
    lane_index: f64,
    collisions: f64,
    deepest: f32,
    stuck: usize,
}

/// Agents in each block at `rho`.
fn block_count(args: &CounterflowArgs, rho: f32) -> usize {
    (rho * (args.corridor.length / 2.0 - args.gap) * args.corridor.width)
        .round()
        .max(1.0) as usize
}

/// The corridor: the block walking +x packed hexagonally in its left half, the one walking -x
/// in its right half, each at `rho`, [`CounterflowArgs::gap`] apart at both ends.
fn corridor(args: &CounterflowArgs, rho: f32) -> Scenario {
    let (half_l, half_w) = (args.corridor.length / 2.0, args.corridor.width / 2.0);
    let (gap, count) = (args.gap, block_count(args, rho));
    let wall = |z: f32| vec![Vec2::new(-half_l - 5.0, z), Vec2::new(half_l + 5.0, z)];
    let block = |min_x: f32, heading: Vec2| Group {
        count,
        placement: Placement::Hexagonal {
            min: Vec2::new(min_x + gap / 2.0, -half_w + args.corridor.radius),
            max: Vec2::new(min_x + half_l - gap / 2.0, half_w - args.corridor.radius),
        },
        goals: Goals::Heading(heading),
        speed: 1.3,
        speed_spread: 0.2,
        max_speed_factor: 2.0 / 1.3,
        radius: args.corridor.radius,
        arrive: 1.0,
    };
    Scenario {
        name: format!("counter-flow at {rho} /m^2"),
        dt: 1.0 / 30.0,
        seconds: args.corridor.warmup + args.corridor.seconds,
        avoidance: human_avoidance(CrowdModel::Pedestrian, KeepRight::Oncoming),
        groups: vec![block(-half_l, Vec2::X), block(0.0, -Vec2::X)],
        obstacles: vec![wall(half_w), wall(-half_w)],
        period: Some(Period {
            start: -half_l,
            length: args.corridor.length,
        }),
    }
}

/// The lane index: over agents with others in line with them (within [`LANE_HALF_WIDTH`]
/// across), the mean of ((same - opposite) / (same + opposite))^2, where same and opposite
/// count those walking its way and the other: 1 in clean lanes, near 0 mixed.
fn lane_index(positions: &[Vec2], ways: &[f32]) -> Option<f64> {
    let (mut sum, mut counted) = (0.0f64, 0usize);
    for (i, p) in positions.iter().enumerate() {
        let (mut same, mut opposite) = (0i32, 0i32);
        for (j, q) in positions.iter().enumerate() {
            if i == j || (q.y - p.y).abs() > LANE_HALF_WIDTH {
                continue;
            }
            if ways[j] == ways[i] {
                same += 1;
            } else {
                opposite += 1;
            }
        }
        if same + opposite > 0 {
            let order = f64::from(same - opposite) / f64::from(same + opposite);
            sum += order * order;
            counted += 1;
        }
    }
    (counted > 0).then(|| sum / counted as f64)
}

fn counterflow_run(
    args: &CounterflowArgs,
    rho: f32,
    ctx: Option<&GpuContext>,
) -> Result<CounterflowRun> {
    let scenario = corridor(args, rho);
    let mut sim = Simulation::new(&scenario, args.corridor.seed).map_err(|e| {
        anyhow::anyhow!(
            "the counter-flow at {rho} per m^2 with radius {} m: {e}",
            args.corridor.radius
        )
    })?;
    // Agents come group by group: the first block walks +x.
    let first = scenario.groups[0].count;
    let ways: Vec<f32> = (0..sim.len())
        .map(|i| if i < first { 1.0 } else { -1.0 })
        .collect();
    let warmup = (f64::from(args.corridor.warmup) / f64::from(sim.dt())).round() as usize;
    let steps = (f64::from(args.corridor.seconds) / f64::from(sim.dt())).round() as usize;
    let per_second = (1.0 / sim.dt()).round() as usize;
    step_through(&mut sim, ctx, warmup, |_| false)?;
    let (mut along, mut samples) = ([0.0f64; 2], 0usize);
    let (mut lanes, mut lane_samples) = (0.0f64, 0usize);
    let mut step = 0usize;
    step_through(&mut sim, ctx, steps, |sim| {
        let mut sums = [0.0f64; 2];
        for (v, way) in sim.velocities.iter().zip(&ways) {
            sums[usize::from(*way < 0.0)] += f64::from(v.x * way);
        }
        for (a, s) in along.iter_mut().zip(sums) {
            *a += s;
        }
        samples += 1;
        if step % per_second == 0 {
            if let Some(l) = lane_index(&sim.positions, &ways) {
                lanes += l;
                lane_samples += 1;
            }
        }
        step += 1;
        false
    })?;
    let counts = [first as f64, (sim.len() - first) as f64];
    let metrics = sim.metrics();
    Ok(CounterflowRun {
        density: rho,
        speeds: [
            along[0] / (samples as f64 * counts[0]),
            along[1] / (samples as f64 * counts[1]),
        ],
        lane_index: lanes / lane_samples.max(1) as f64,
        collisions: metrics.collisions_per_agent_step,
        deepest: metrics.max_penetration_m,
        stuck: metrics.stuck,
    })
}

pub(super) fn run(args: &CounterflowArgs) -> Result<()> {
    asset::output::check_outputs(&[("--csv", Some(&args.csv)), ("--plot", Some(&args.plot))])?;
    if args.densities.is_empty() {
        bail!("give one or more --densities");
    }
    if args.gap >= args.corridor.length / 2.0 - 1.0 {
        bail!(
            "--gap {} m leaves no room for the blocks in halves of {} m",
            args.gap,
            args.corridor.length / 2.0
        );
    }
    asset::output::stop_on_signals();
    let ctx = args.backend.context()?;
    say!(
        "study       counter-flow: two blocks of pedestrians of radius {} m, each in half of a periodic corridor {} m long and {} m wide, {} m apart at both ends, walking into each other, {} s warm-up then {} s measured, seed {}, on {}",
        args.corridor.radius,
        args.corridor.length,
        args.corridor.width,
        args.gap,
        args.corridor.warmup,
        args.corridor.seconds,
        args.corridor.seed,
        device_name(ctx.as_ref())
    );
    say!(
        "{:>9}  {:>8}  {:>14}  {:>14}  {:>10}  {:>10}  {:>8}  {:>5}",
        "density",
        "agents",
        "speed +x (m/s)",
        "speed -x (m/s)",
        "lane index",
        "collisions",
        "deepest",
        "stuck"
    );
    let mut runs = Vec::new();
    for &rho in &args.densities {
        let run = counterflow_run(args, rho, ctx.as_ref())?;
        say!(
            "{:>9.2}  {:>8}  {:>14.3}  {:>14.3}  {:>10.3}  {:>10.5}  {:>6.3} m  {:>5}{}",
            run.density,
            2 * block_count(args, run.density),
            run.speeds[0],
            run.speeds[1],
            run.lane_index,
            run.collisions,
            run.deepest,
            run.stuck,
            if run.speeds.iter().any(|&v| v < MOVING) {
                "  locked"
            } else {
                ""
            }
        );
        runs.push(run);
    }
    say!("(density: each block's, per m^2 of its half; speed: the block's mean velocity along its own way over the measured steps; lane index: 1 in clean lanes, near 0 mixed, each second's mean; locked: a block under {MOVING} m/s)");
    let mut csv = String::from(
        "density_per_m2,speed_plus_x_m_s,speed_minus_x_m_s,lane_index,collisions_per_agent_step,deepest_m,stuck\n",
    );
    for r in &runs {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{}",
            r.density, r.speeds[0], r.speeds[1], r.lane_index, r.collisions, r.deepest, r.stuck
        );
    }
    finish(
        &args.csv,
        &csv,
        &args.plot,
        |p| counterflow_chart(p, &runs),
        ctx.as_ref(),
    )
}

/// Speed along each block's own way and the lane index against density, with the targets.
fn counterflow_chart(path: &Path, runs: &[CounterflowRun]) -> Result<()> {
    chart::write_png(path, (1300, 600), |root| draw_counterflow(root, runs))
}

fn draw_counterflow(
    root: &DrawingArea<BitMapBackend<'_>, Shift>,
    runs: &[CounterflowRun],
) -> std::result::Result<(), String> {
    let root = root
        .titled(
            "crowd study counterflow: two blocks against each other round a periodic corridor",
            ("sans-serif", 22),
        )
        .map_err(|e| e.to_string())?;
    let panels = root.split_evenly((1, 2));
    let densest = runs
        .iter()
        .map(|r| f64::from(r.density))
        .fold(2.0, f64::max)
        + 0.25;
    let reference = RGBColor(120, 120, 120);
    type Series = (&'static str, fn(&CounterflowRun) -> f64);
    type Panel = (&'static str, f64, f64, &'static str, [Option<Series>; 2]);
    let panels_of: [Panel; 2] = [
        (
            "speed along its own way (m/s)",
            1.6,
            MOVING,
            "moving: 0.3 m/s",
            [
                Some(("block walking +x", |r| r.speeds[0])),
                Some(("block walking -x", |r| r.speeds[1])),
            ],
        ),
        (
            "lane index",
            1.0,
            0.6,
            "lanes: 0.6",
            [Some(("crowd, pedestrian model", |r| r.lane_index)), None],
        ),
    ];
    for (area, (label, top, target, target_label, series)) in panels.iter().zip(panels_of) {
        let mut chart = ChartBuilder::on(area)
            .margin(20)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..densest, 0.0..top)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("density of each block (1/m^2)")
            .y_desc(label)
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(LineSeries::new(
                vec![(0.0, target), (densest, target)],
                reference.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(target_label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], reference.stroke_width(2))
            });
        for (k, (name, value)) in series.into_iter().flatten().enumerate() {
            let color = Palette99::pick(k).to_rgba();
            let points: Vec<(f64, f64)> = runs
                .iter()
                .map(|r| (f64::from(r.density), value(r)))
                .collect();
            chart
                .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
                });
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 5, color.filled())))
                .map_err(|e| e.to_string())?;
        }
        chart::legend(&mut chart, 15, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}
