//! `crowd sweep`: a sweep file's runs, each the `crowd simulate` its arguments name, their
//! metrics gathered into one CSV and a chart. Other drivers (`python/crowd_ray.py`) take the
//! runs from `--list`, make them where they like and hand the metrics back to `--gather`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use clap::Parser as _;
use plotters::prelude::*;

use super::chart;
use super::simulate::{self, SimulateArgs};
use super::values;
use crowd::asset;
use crowd::asset::sweep::{Run, Sweep};

/// Run a sweep file's scenario variants (`--set` overrides over seeds) and gather their
/// metrics into OUT/sweep.csv and a chart, OUT/sweep.png.
///
/// Each run is `crowd simulate` with the arguments `--list` prints, its metrics in
/// OUT/runs/run-NNNN.json; a row of the CSV is those metrics, the same as a separate
/// `crowd simulate ... --metrics` of them gives.
#[derive(clap::Args)]
pub struct SweepArgs {
    /// The sweep file (see `docs/sweeps.md`).
    #[arg(value_parser = values::path)]
    pub sweep: PathBuf,
    /// Folder for runs/run-NNNN.json, sweep.csv and sweep.png.
    #[arg(long, default_value = "out/sweep", value_parser = values::path)]
    pub out: PathBuf,
    /// Print the runs, one JSON object a line ({"run", "name", "metrics", "args"}: the
    /// `crowd simulate` arguments, and the file its metrics go to), and run nothing.
    #[arg(long, conflicts_with = "gather")]
    pub list: bool,
    /// Run nothing: gather the metrics other drivers left in OUT/runs.
    #[arg(long)]
    pub gather: bool,
    /// Extra arguments for every run's `crowd simulate` (e.g. "--backend gpu" or
    /// "--threads 1"), after `--`.
    #[arg(last = true, allow_hyphen_values = true)]
    pub simulate: Vec<String>,
}

/// `crowd simulate`'s arguments, parsed as the command line parses them.
#[derive(clap::Parser)]
#[command(name = "crowd simulate")]
struct SimulateLine {
    #[command(flatten)]
    args: SimulateArgs,
}

pub fn run(args: &SweepArgs) -> Result<()> {
    let sweep = asset::sweep::load(&args.sweep)?;
    let runs = sweep.runs();
    // Every run's scenario is read before any runs, so that a bad value stops the sweep here.
    let lines = runs
        .iter()
        .map(|run| {
            let mut line = vec!["crowd simulate".to_string()];
            line.extend(run.simulate_args(&sweep));
            line.extend(args.simulate.iter().cloned());
            line.extend([
                "--metrics".to_string(),
                run.metrics_file(&args.out).to_string_lossy().into_owned(),
            ]);
            let parsed = SimulateLine::try_parse_from(&line).map_err(|e| {
                anyhow!(
                    "{}: run {} ({}): {}",
                    args.sweep.display(),
                    run.index,
                    run.name(&sweep),
                    e.render().to_string().trim()
                )
            })?;
            let path = asset::scenario_path(&parsed.args.scenario);
            asset::scenario::load_with(&path, &parsed.args.set).with_context(|| {
                format!(
                    "{}: run {} ({})",
                    args.sweep.display(),
                    run.index,
                    run.name(&sweep)
                )
            })?;
            Ok((line, parsed.args))
        })
        .collect::<Result<Vec<_>>>()?;
    if args.list {
        for (run, (line, _)) in runs.iter().zip(&lines) {
            let value = serde_json::json!({
                "run": run.index,
                "name": run.name(&sweep),
                "metrics": run.metrics_file(Path::new("")).to_string_lossy(),
                "args": line[1..line.len() - 2],
            });
            say!("{value}");
        }
        return Ok(());
    }
    asset::output::check_outputs(&[
        ("--out sweep.csv", Some(&args.out.join("sweep.csv"))),
        ("--out sweep.png", Some(&args.out.join("sweep.png"))),
    ])?;
    if !args.gather {
        asset::output::create_dir(&args.out.join("runs"))?;
        for (run, (_, simulate_args)) in runs.iter().zip(&lines) {
            say!(
                "sweep       run {} of {}: {}",
                run.index + 1,
                runs.len(),
                run.name(&sweep)
            );
            simulate::run(simulate_args)?;
        }
    }
    gather(args, &sweep, &runs)
}

/// Reads every run's metrics and writes sweep.csv and, if the sweep has a chart, sweep.png.
fn gather(args: &SweepArgs, sweep: &Sweep, runs: &[Run]) -> Result<()> {
    let mut missing = Vec::new();
    let mut rows = Vec::new();
    for run in runs {
        let file = run.metrics_file(&args.out);
        match std::fs::read_to_string(&file) {
            Ok(text) => {
                let value: serde_json::Value = serde_json::from_str(&text)
                    .with_context(|| format!("{}: not a run's metrics JSON", file.display()))?;
                rows.push(flatten(&value).with_context(|| file.display().to_string())?);
            }
            Err(_) => missing.push(run.index),
        }
    }
    if !missing.is_empty() {
        bail!(
            "{}: the metrics of {} of {} runs are missing (runs {:?}); run them (crowd sweep without --gather) or copy them there",
            args.out.join("runs").display(),
            missing.len(),
            runs.len(),
            missing
        );
    }
    let mut columns: Vec<String> = Vec::new();
    for row in &rows {
        for (key, _) in row {
            if !columns.contains(key) {
                columns.push(key.clone());
            }
        }
    }
    let mut csv = String::from("run,name,seed");
    for (path, _) in &sweep.varied {
        let _ = write!(csv, ",{}", cell(path));
    }
    for c in &columns {
        let _ = write!(csv, ",{}", cell(c));
    }
    csv.push('\n');
    for (run, row) in runs.iter().zip(&rows) {
        let _ = write!(csv, "{},{},{}", run.index, cell(&run.name(sweep)), run.seed);
        for v in &run.values {
            let _ = write!(csv, ",{}", cell(v));
        }
        for c in &columns {
            let value = row.iter().find(|(k, _)| k == c).map_or("", |(_, v)| v);
            let _ = write!(csv, ",{}", cell(value));
        }
        csv.push('\n');
    }
    let csv_path = args.out.join("sweep.csv");
    asset::output::write_file(&csv_path, csv.as_bytes())?;
    say!("csv         {} ({} runs)", csv_path.display(), runs.len());
    if let Some((x, y)) = &sweep.chart {
        let column = columns.iter().position(|c| c == y).ok_or_else(|| {
            anyhow!(
                "{}: the chart's y '{y}' is not a column of the metrics; they are: {}",
                args.sweep.display(),
                columns.join(", ")
            )
        })?;
        let axis = sweep
            .varied
            .iter()
            .position(|(p, _)| p == x)
            .expect("checked when read");
        let mut points = Vec::new();
        for (run, row) in runs.iter().zip(&rows) {
            let px: f64 = run.values[axis].trim().parse().map_err(|_| {
                anyhow!(
                    "the chart's x '{x}' takes the value '{}', which is not a number",
                    run.values[axis]
                )
            })?;
            let series: Vec<&str> = run
                .values
                .iter()
                .enumerate()
                .filter(|&(k, _)| k != axis)
                .map(|(_, v)| v.as_str())
                .collect();
            let key = sweep
                .varied
                .iter()
                .enumerate()
                .filter(|&(k, _)| k != axis)
                .zip(&series)
                .map(|((_, (p, _)), v)| format!("{p}={v}"))
                .collect::<Vec<_>>()
                .join(" ");
            let value = row
                .iter()
                .find(|(k, _)| *k == columns[column])
                .map(|(_, v)| v);
            if let Some(py) = value.and_then(|v| v.parse::<f64>().ok()) {
                points.push((key, px, py));
            }
        }
        let plot = args.out.join("sweep.png");
        draw_chart(&plot, &args.sweep, x, y, &points)?;
        say!("chart       {}", plot.display());
    }
    Ok(())
}

/// A run's metrics as (column, value) pairs: the scalars under their keys, each measure's
/// fields under `NAME.FIELD`.
fn flatten(value: &serde_json::Value) -> Result<Vec<(String, String)>> {
    let object = value
        .as_object()
        .ok_or_else(|| anyhow!("not a JSON object"))?;
    let mut out = Vec::new();
    let mut keys: Vec<&String> = object.keys().collect();
    keys.sort();
    for key in keys {
        match &object[key] {
            serde_json::Value::Array(measures) if key == "measures" => {
                for m in measures {
                    let name = m["name"].as_str().unwrap_or("measure");
                    let mut fields: Vec<(&String, &serde_json::Value)> = m
                        .as_object()
                        .into_iter()
                        .flatten()
                        .filter(|(k, _)| *k != "name" && *k != "kind")
                        .collect();
                    fields.sort_by(|a, b| a.0.cmp(b.0));
                    for (field, v) in fields {
                        out.push((format!("{name}.{field}"), scalar(v)));
                    }
                }
            }
            v => out.push((key.clone(), scalar(v))),
        }
    }
    Ok(out)
}

fn scalar(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Null => String::new(),
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A CSV cell, quoted where it holds a comma, a quote or a line break.
fn cell(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// Every run's point, and a line through the mean of each x for each series (the values of
/// the other varied paths), over the seeds.
fn draw_chart(
    plot: &Path,
    sweep: &Path,
    x: &str,
    y: &str,
    points: &[(String, f64, f64)],
) -> Result<()> {
    const SIZE: (u32, u32) = (1000, 650);
    let mut rgb = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    draw(&mut rgb, SIZE, sweep, x, y, points)
        .map_err(|e| anyhow!("{}: cannot draw the chart: {e}", plot.display()))?;
    Ok(asset::output::write_png_rgb(plot, SIZE.0, SIZE.1, &rgb)?)
}

fn draw(
    rgb: &mut [u8],
    size: (u32, u32),
    sweep: &Path,
    x: &str,
    y: &str,
    points: &[(String, f64, f64)],
) -> std::result::Result<(), String> {
    chart::register_font();
    let root = BitMapBackend::with_buffer(rgb, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let range = |values: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        if lo.is_finite() {
            let pad = ((hi - lo) * 0.08).max(1e-3 * hi.abs().max(1.0));
            // Axes of quantities that cannot go below 0 start at 0.
            let bottom = if lo >= 0.0 {
                (lo - pad).max(0.0)
            } else {
                lo - pad
            };
            (bottom, hi + pad)
        } else {
            (0.0, 1.0)
        }
    };
    let (x0, x1) = range(&mut points.iter().map(|p| p.1));
    let (y0, y1) = range(&mut points.iter().map(|p| p.2).chain([0.0]));
    let name = sweep
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("crowd sweep {name}: {y} against {x}"),
            ("sans-serif", 22),
        )
        .margin(20)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(x)
        .y_desc(y)
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    let mut series: Vec<&str> = points.iter().map(|p| p.0.as_str()).collect();
    series.dedup();
    series.sort_unstable();
    series.dedup();
    for (k, key) in series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        let mine: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.0 == *key)
            .map(|p| (p.1, p.2))
            .collect();
        chart
            .draw_series(mine.iter().map(|&p| Circle::new(p, 4, color.filled())))
            .map_err(|e| e.to_string())?;
        let mut xs: Vec<f64> = mine.iter().map(|p| p.0).collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        let means = xs.iter().map(|&px| {
            let at: Vec<f64> = mine.iter().filter(|p| p.0 == px).map(|p| p.1).collect();
            (px, at.iter().sum::<f64>() / at.len() as f64)
        });
        let label = if key.is_empty() {
            "mean over the seeds".to_string()
        } else {
            format!("{key} (mean over the seeds)")
        };
        chart
            .draw_series(LineSeries::new(means, color.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(label)
            .legend(move |(lx, ly)| {
                PathElement::new(vec![(lx, ly), (lx + 20, ly)], color.stroke_width(2))
            });
    }
    chart::legend(&mut chart, 15, SeriesLabelPosition::UpperLeft)?;
    root.present().map_err(|e| e.to_string())
}
