//! `crowd study fundamental-diagram`: a one-way corridor at several densities, speed and flow
//! beside Weidmann's fundamental diagram.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{bail, Result};
use glam::Vec2;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{device_name, finish, human_avoidance, step_through, FundamentalArgs};
use crate::cli::chart;
use crowd::asset;
use crowd::sim::density;
use crowd::sim::measure::{Measure, MeasureValue, Measurements};
use crowd::sim::neighbors::Period;
use crowd::sim::scenario::{CrowdModel, Goals, Group, KeepRight, Placement, Scenario, Simulation};
use crowd::vk::GpuContext;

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
    let (half_l, half_w) = (args.corridor.length / 2.0, args.corridor.width / 2.0);
    let count = (rho * args.corridor.length * args.corridor.width)
        .round()
        .max(1.0) as usize;
    let wall = |z: f32| vec![Vec2::new(-half_l - 5.0, z), Vec2::new(half_l + 5.0, z)];
    let scenario = Scenario {
        name: format!("periodic corridor at {rho} /m^2"),
        dt: 1.0 / 30.0,
        seconds: args.corridor.warmup + args.corridor.seconds,
        avoidance: human_avoidance(CrowdModel::Pedestrian, KeepRight::Oncoming),
        groups: vec![Group {
            count,
            placement: Placement::Hexagonal {
                min: Vec2::new(-half_l, -half_w + args.corridor.radius),
                max: Vec2::new(half_l, half_w - args.corridor.radius),
            },
            goals: Goals::Heading(Vec2::X),
            speed: 1.3,
            speed_spread: 0.2,
            max_speed_factor: 2.0 / 1.3,
            radius: args.corridor.radius,
            arrive: 1.0,
        }],
        obstacles: vec![wall(half_w), wall(-half_w)],
        period: Some(Period {
            start: -half_l,
            length: args.corridor.length,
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
    let mut sim = Simulation::new(&scenario, args.corridor.seed).map_err(|e| {
        anyhow::anyhow!(
            "the corridor at {rho} per m^2 with radius {} m: {e}",
            args.corridor.radius
        )
    })?;
    let warmup = (f64::from(args.corridor.warmup) / f64::from(sim.dt())).round() as usize;
    let steps = (f64::from(args.corridor.seconds) / f64::from(sim.dt())).round() as usize;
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
            (left as f64 - right as f64).abs()
                / f64::from(args.corridor.seconds)
                / f64::from(args.corridor.width)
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

pub(super) fn run(args: &FundamentalArgs) -> Result<()> {
    asset::output::check_outputs(&[("--csv", Some(&args.csv)), ("--plot", Some(&args.plot))])?;
    if args.densities.is_empty() {
        bail!("give one or more --densities");
    }
    asset::output::stop_on_signals();
    let ctx = args.backend.context()?;
    say!(
        "study       fundamental diagram: pedestrians of radius {} m round a periodic corridor {} m long and {} m wide, {} s warm-up then {} s measured, on {}",
        args.corridor.radius,
        args.corridor.length,
        args.corridor.width,
        args.corridor.warmup,
        args.corridor.seconds,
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
    chart::write_png(path, (1300, 600), |root| draw_fundamental(root, runs))
}

fn draw_fundamental(
    root: &DrawingArea<BitMapBackend<'_>, Shift>,
    runs: &[DensityRun],
) -> std::result::Result<(), String> {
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
        chart::legend(&mut chart, 15, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}
