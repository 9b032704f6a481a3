//! `crowd bench`: every backend on the same crowds in one run, as a table, a CSV file and a
//! chart. Medians of per-frame times, with time advancing 1/60 s per frame.

use std::path::Path;
use std::time::Instant;

use plotters::prelude::*;

use super::args::{
    check_crowd_fits, check_validation, parse_size, ClipArgs, GpuArgs, Look, LookArgs,
};
use super::values;
use anyhow::{bail, Result};
use crowd::anim::crowd::{Crowd, CrowdConfig};
use crowd::anim::fast::FastCrowd;
use crowd::anim::matrix::JointMatrix;
use crowd::anim::skeleton::Skeleton;
use crowd::error::Error;
use crowd::render::lod::{BodyBoxes, LodSettings};
use crowd::render::scene::CameraRig;
use crowd::render::{AnimatePass, DrawPass};
use crowd::vk::GpuContext;
use std::path::PathBuf;

/// Measure every backend (CPU reference, fast CPU, GPU) on crowds of several sizes.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Crowd sizes, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1000,10000,100000", allow_hyphen_values = true, value_parser = values::humans)]
    pub humans: Vec<usize>,
    /// Frames measured per backend and size (whole rendered frames: a tenth, at least 3).
    #[arg(long, default_value_t = 50, allow_hyphen_values = true, value_parser = values::whole::<usize>(1, 10_000, "frames"))]
    pub frames: usize,
    #[command(flatten)]
    pub clips: ClipArgs,
    /// With `--look mesh`, the frame rows draw a glTF clip's skinned mesh (its levels and
    /// impostors; no row without levels, which skins every body in full); bone boxes otherwise.
    #[command(flatten)]
    pub look: LookArgs,
    /// CSV file of the results.
    #[arg(long, default_value = "out/bench.csv", value_parser = values::path)]
    pub csv: PathBuf,
    /// PNG chart of time per frame (with --scenario: per step) against crowd size.
    #[arg(long, default_value = "out/bench.png", value_parser = values::path)]
    pub plot: PathBuf,
    /// Image size of the rendered frames, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    #[command(flatten)]
    pub gpu: GpuArgs,
    /// Measure a scenario's simulation step instead (a shipped name or a file), at each of
    /// --agents.
    #[arg(long, value_parser = values::name_or_path)]
    pub scenario: Option<String>,
    /// Agents in the scenario, comma-separated (its groups scaled in proportion).
    #[arg(long, value_delimiter = ',', default_value = "1000,10000", allow_hyphen_values = true, value_parser = values::agents)]
    pub agents: Vec<usize>,
    /// Steps measured per size, after as many unmeasured.
    #[arg(long, default_value_t = 200, allow_hyphen_values = true, value_parser = values::whole::<usize>(1, 1_000_000, "steps"))]
    pub steps: usize,
}

pub fn command(args: &BenchArgs) -> Result<()> {
    if let Some(name) = &args.scenario {
        return simulation(args, name);
    }
    let (humans, frames, clips, size) = (&args.humans, args.frames, &args.clips, args.size);
    let (csv, chart) = (args.csv.as_path(), args.plot.as_path());
    if humans.is_empty() {
        bail!("--humans: give one or more crowd sizes");
    }
    check_outputs(args)?;
    let (skeleton, clips_loaded) = clips.load()?;
    let ctx = GpuContext::new(&args.gpu.options())?;
    // Every limit before anything runs: the largest crowd, and the frame size.
    let largest = humans.iter().copied().max().unwrap_or(1);
    check_crowd_fits(&ctx, largest, skeleton.len())?;
    crowd::render::targets::check_image_size(&ctx, size.0, size.1)?;
    let cpu = cpu_name();
    let threads = rayon::current_num_threads();
    say!("cpu         {cpu} ({threads} threads)");
    say!("device      {}", ctx.device_name());
    say!(
        "crowd       {} ({} joints), time advancing 1/60 s a frame, median of {frames} frames",
        clips.names().join(", "),
        skeleton.len()
    );
    if args.look.look == Some(Look::Mesh) {
        say!("look        the skinned mesh (frame rows)");
    }
    let mesh = match args.look.look {
        Some(Look::Mesh) => args.look.mesh(clips, &skeleton)?,
        _ => None,
    };
    let config = BenchConfig {
        humans: humans.to_vec(),
        frames,
        frame_size: size,
        mesh,
    };
    crowd::asset::output::stop_on_signals();
    let rows = run(&ctx, &skeleton, &clips_loaded, &config, |row| {
        eprintln!(
            "  {:<22} {:>8} humans: {:>10.3} ms per frame",
            row.backend,
            row.humans,
            row.frame_ns / 1e6
        );
    })?;
    check_validation(&ctx)?;
    say!();
    say_raw!("{}", table(&rows));
    for path in [csv, chart] {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            crowd::asset::output::create_dir(dir)?;
        }
    }
    write_csv(csv, &rows, &cpu, &ctx.device_name())?;
    let title = format!(
        "crowd: {} on {} / {}",
        clips.names().join(", "),
        cpu,
        ctx.device_name()
    );
    let series: Vec<Series> = BACKENDS
        .iter()
        .map(|&backend| {
            let points = rows
                .iter()
                .filter(|r| r.backend == backend)
                .map(|r| (r.humans as f64, r.frame_ns / 1e6))
                .collect();
            (backend, points)
        })
        .collect();
    plot(chart, &series, &title, ("humans", "ms per frame"))?;
    say!();
    say!("csv         {}", csv.display());
    say!("chart       {}", chart.display());
    Ok(())
}

/// What to measure.
pub struct BenchConfig {
    pub humans: Vec<usize>,
    pub frames: usize,
    pub frame_size: (u32, u32),
    /// The skinned mesh the frame rows draw, or bone boxes.
    pub mesh: Option<crowd::anim::skinning::SkinnedMesh>,
}

/// One backend at one crowd size.
#[derive(Debug, Clone)]
pub struct BenchRow {
    pub backend: &'static str,
    pub humans: usize,
    pub joints: usize,
    /// Median time of one frame, in nanoseconds.
    pub frame_ns: f64,
    /// Frames measured.
    pub frames: usize,
    /// For frame rows: bodies drawn near, middle and far, and not drawn, in the last frame.
    pub levels: Option<[u32; 4]>,
}

impl BenchRow {
    fn ns_per_agent(&self) -> f64 {
        self.frame_ns / self.humans as f64
    }

    pub fn joints_per_second(&self) -> f64 {
        (self.humans * self.joints) as f64 / (self.frame_ns * 1e-9)
    }
}

pub const BACKENDS: [&str; 8] = [
    "cpu_reference",
    "cpu_fast_1thread",
    "cpu_fast_threads",
    "gpu_compute",
    "gpu_compute_readback",
    "gpu_frame",
    "gpu_frame_no_lod",
    "gpu_frame_inside",
];

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Runs `frame` for each of `frames` frames (after one untimed warm-up) and returns the median
/// of what it reports, in nanoseconds.
fn measure(frames: usize, mut frame: impl FnMut(f32) -> Result<f64>) -> Result<f64> {
    frame(0.0)?;
    let times = (1..=frames)
        .map(|f| {
            stop_if_interrupted()?;
            frame(f as f32 / 60.0)
        })
        .collect::<Result<Vec<f64>>>()?;
    Ok(median(times))
}

/// Ends the bench, writing nothing, once Ctrl-C (or SIGTERM) has arrived.
fn stop_if_interrupted() -> Result<()> {
    if crowd::asset::output::interrupted() {
        bail!("interrupted; no CSV or chart was written");
    }
    Ok(())
}

/// The CSV and the chart: regular files (or new ones), and not the same.
fn check_outputs(args: &BenchArgs) -> Result<()> {
    Ok(crowd::asset::output::check_outputs(&[
        ("--csv", Some(&args.csv)),
        ("--plot", Some(&args.plot)),
    ])?)
}

fn wall(f: impl FnOnce() -> Result<()>) -> Result<f64> {
    let start = Instant::now();
    f()?;
    Ok(start.elapsed().as_nanos() as f64)
}

/// Measures every backend on a crowd of each size, calling `progress` after each measurement.
pub fn run(
    ctx: &GpuContext,
    skeleton: &Skeleton,
    clips: &[crowd::anim::clip::Clip],
    config: &BenchConfig,
    mut progress: impl FnMut(&BenchRow),
) -> Result<Vec<BenchRow>> {
    let mut rows = Vec::new();
    let crowds = config
        .humans
        .iter()
        .map(|&humans| {
            let crowd = CrowdConfig::new(humans, 1);
            Crowd::generate(skeleton.clone(), clips.to_vec(), &crowd)
        })
        .collect::<Result<Vec<Crowd>, _>>()?;
    let mut push = |backend, crowd: &Crowd, frame_ns, frames, levels| {
        let row = BenchRow {
            backend,
            humans: crowd.agents().len(),
            joints: crowd.skeleton().len(),
            frame_ns,
            frames,
            levels,
        };
        progress(&row);
        rows.push(row);
    };
    for crowd in &crowds {
        let (humans, joints) = (crowd.agents().len(), crowd.skeleton().len());
        let mut world = vec![glam::Mat4::IDENTITY; humans * joints];
        let mut scratch = crowd::anim::crowd::AgentScratch::new(joints);
        let reference_frames = config.frames.min((20_000_000 / humans).max(3));
        let ns = measure(reference_frames, |t| {
            wall(|| {
                for (i, chunk) in world.chunks_exact_mut(joints).enumerate() {
                    crowd.animate_agent(i, t, &mut scratch, chunk);
                }
                Ok(())
            })
        })?;
        push("cpu_reference", crowd, ns, reference_frames, None);

        let fast = FastCrowd::new(crowd)?;
        let mut out = vec![
            JointMatrix {
                rows: [[0.0; 4]; 3]
            };
            humans * joints
        ];
        let ns = measure(config.frames, |t| {
            wall(|| {
                fast.animate(t, &mut out);
                Ok(())
            })
        })?;
        push("cpu_fast_1thread", crowd, ns, config.frames, None);
        let ns = measure(config.frames, |t| {
            wall(|| {
                fast.animate_parallel(t, &mut out);
                Ok(())
            })
        })?;
        push("cpu_fast_threads", crowd, ns, config.frames, None);
    }
    // All compute measurements before any drawing: on Mesa lavapipe 22.3 the timestamps of a
    // compute pass made after a draw pass has been destroyed come out far too short.
    for crowd in &crowds {
        let animate = AnimatePass::new(ctx, crowd, true)?;
        if ctx.timestamp_period.is_some() {
            let ns = measure(config.frames, |t| {
                let timing = animate.dispatch(ctx, t, false)?;
                Ok(timing.compute_ns.expect("the device has timestamps"))
            })?;
            push("gpu_compute", crowd, ns, config.frames, None);
        }
        let ns = measure(config.frames, |t| {
            wall(|| Ok(animate.dispatch(ctx, t, true).map(|_| ())?))
        })?;
        push("gpu_compute_readback", crowd, ns, config.frames, None);
    }
    // Whole frames (compute, draw, copy to the host) are slow on a CPU driver: fewer of them.
    let render_frames = (config.frames / 10).max(3);
    for crowd in &crowds {
        let animate = AnimatePass::new(ctx, crowd, false)?;
        let (w, h) = config.frame_size;
        let bodies = match &config.mesh {
            Some(mesh) => BodyBoxes::of_crowd(crowd).with_mesh(mesh.clone()),
            None => BodyBoxes::of_crowd(crowd),
        };
        let draw = DrawPass::new(
            ctx,
            &bodies,
            crowd.agents().len(),
            crowd.ground_size(),
            &[],
            &animate,
            w,
            h,
        )?;
        let mut draw = draw;
        let humans = crowd.agents().len() as u32;
        let overview = CameraRig::default();
        let inside = CameraRig {
            inside: true,
            ..CameraRig::default()
        };
        let frames = match config.mesh {
            Some(_) => vec![
                ("gpu_frame", overview, LodSettings::MESH),
                ("gpu_frame_inside", inside, LodSettings::MESH),
            ],
            None => vec![
                ("gpu_frame", overview, LodSettings::default()),
                ("gpu_frame_no_lod", overview, LodSettings::ALL_NEAR),
                ("gpu_frame_inside", inside, LodSettings::default()),
            ],
        };
        for (backend, rig, lod) in frames {
            draw.set_lod(lod, false);
            let ns = measure(render_frames, |t| {
                wall(|| {
                    Ok(draw
                        .render(ctx, &animate, t, &rig.camera(crowd, t))
                        .map(|_| ())?)
                })
            })?;
            let [near, middle, far] = draw.level_counts();
            let levels = [near, middle, far, humans - near - middle - far];
            push(backend, crowd, ns, render_frames, Some(levels));
        }
    }
    rows.sort_by_key(|r| (r.humans, BACKENDS.iter().position(|b| *b == r.backend)));
    Ok(rows)
}

/// Speed-up of a row over the CPU reference at the same crowd size.
fn speedup(rows: &[BenchRow], row: &BenchRow) -> f64 {
    rows.iter()
        .find(|r| r.backend == "cpu_reference" && r.humans == row.humans)
        .map_or(f64::NAN, |r| r.frame_ns / row.frame_ns)
}

/// The table `crowd bench` prints.
pub fn table(rows: &[BenchRow]) -> String {
    let mut s = format!(
        "{:<22} {:>8} {:>14} {:>14} {:>16} {:>9}\n",
        "backend", "humans", "ms per frame", "ns per agent", "joints per s", "speed-up"
    );
    for r in rows {
        s += &format!(
            "{:<22} {:>8} {:>14.3} {:>14.1} {:>16.3e} {:>8.1}x\n",
            r.backend,
            r.humans,
            r.frame_ns / 1e6,
            r.ns_per_agent(),
            r.joints_per_second(),
            speedup(rows, r)
        );
    }
    s += "\nframes drawn, bodies a level in the last frame (gpu_frame: the default camera; no_lod: every\nbody in view with every box; inside: the camera standing in the crowd):\n";
    s += &format!(
        "{:<22} {:>8} {:>9} {:>9} {:>9} {:>10}\n",
        "backend", "humans", "near", "middle", "far", "not drawn"
    );
    for r in rows {
        if let Some([near, middle, far, hidden]) = r.levels {
            s += &format!(
                "{:<22} {:>8} {near:>9} {middle:>9} {far:>9} {hidden:>10}\n",
                r.backend, r.humans
            );
        }
    }
    s
}

pub fn write_csv(path: &Path, rows: &[BenchRow], cpu: &str, device: &str) -> Result<()> {
    let mut s = String::from("backend,humans,joints,frames,ms_per_frame,ns_per_agent_per_frame,joints_per_second,speedup_over_reference,cpu,device,near,middle,far,not_drawn\n");
    for r in rows {
        let levels = r
            .levels
            .map_or(",,,".to_string(), |l| l.map(|n| n.to_string()).join(","));
        s += &format!(
            "{},{},{},{},{:.6},{:.3},{:.6e},{:.3},\"{cpu}\",\"{device}\",{levels}\n",
            r.backend,
            r.humans,
            r.joints,
            r.frames,
            r.frame_ns / 1e6,
            r.ns_per_agent(),
            r.joints_per_second(),
            speedup(rows, r)
        );
    }
    Ok(crowd::asset::output::write_file(path, s.as_bytes())?)
}

/// A line of a chart: its label and its (crowd size, milliseconds) points.
pub type Series = (&'static str, Vec<(f64, f64)>);

/// A chart of milliseconds against crowd size, one line per series, log-log; `axes` names
/// the x and y axes.
pub fn plot(path: &Path, series: &[Series], title: &str, axes: (&str, &str)) -> Result<()> {
    let fail = |e: String| Error::in_file(path, format!("cannot draw the chart: {e}"));
    super::chart::register_font();
    const SIZE: (u32, u32) = (1100, 700);
    let mut rgb = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    draw_chart(&mut rgb, SIZE, series, title, axes).map_err(fail)?;
    Ok(crowd::asset::output::write_png_rgb(
        path, SIZE.0, SIZE.1, &rgb,
    )?)
}

fn draw_chart(
    rgb: &mut [u8],
    size: (u32, u32),
    series: &[Series],
    title: &str,
    (x_desc, y_desc): (&str, &str),
) -> std::result::Result<(), String> {
    let root = BitMapBackend::with_buffer(rgb, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let all = || series.iter().flat_map(|(_, points)| points.iter());
    let humans: Vec<f64> = all().map(|p| p.0).collect();
    let ms: Vec<f64> = all().map(|p| p.1).collect();
    let (x0, x1) = bounds(&humans);
    let (y0, y1) = bounds(&ms);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_labels(6)
        .y_labels(8)
        .x_label_formatter(&|x| format!("{}", x.round() as u64))
        .y_label_formatter(&|y| format!("{y}"))
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    for (i, (backend, points)) in series.iter().enumerate() {
        if points.is_empty() {
            continue;
        }
        let color = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(points.clone(), color.stroke_width(3)))
            .map_err(|e| e.to_string())?
            .label(*backend)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
            });
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 5, color.filled())))
            .map_err(|e| e.to_string())?;
    }
    super::chart::legend(&mut chart, 15, SeriesLabelPosition::UpperLeft)?;
    root.present().map_err(|e| e.to_string())
}

/// A log axis range around the values, with some room.
fn bounds(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(0.0, f64::max);
    (lo / 1.6, hi * 1.6)
}

/// The CPU's model name, where the system says it.
fn cpu_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into())
}

/// `crowd bench --scenario`: the simulation step of a scenario at several sizes, on the CPU
/// (one thread, the reference, and every core) and on the GPU (the whole step as compute
/// passes, each step its own submission and wait, nothing read back): median and mean time
/// per step over `--steps` steps after as many unmeasured ones.
fn simulation(args: &BenchArgs, name: &str) -> Result<()> {
    use crowd::render::simulation::SimulationPass;
    use crowd::sim::scenario::Simulation;
    check_outputs(args)?;
    let path = crowd::asset::scenario_path(name);
    let file = crowd::asset::scenario::load(&path)?;
    let ctx = GpuContext::new(&args.gpu.options())?;
    // The device's limits before any crowd is placed.
    for &agents in &args.agents {
        let scenario = file.scenario.with_agents(agents);
        let total = scenario.groups.iter().map(|g| g.count).sum();
        crowd::render::simulation::check_simulation_fits(&ctx, total)?;
    }
    crowd::asset::output::stop_on_signals();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    // The CPU backend on one thread and on every core, then the GPU.
    let mut backends = vec![("cpu", 1)];
    if cores > 1 {
        backends.push(("cpu_threads", cores));
    }
    backends.push(("gpu", 0));
    let mut series: Vec<Series> = backends.iter().map(|b| (b.0, Vec::new())).collect();
    say!(
        "cpu         {} (the CPU backend on one thread, cpu_threads on {cores})",
        cpu_name()
    );
    say!("device      {}", ctx.device_name());
    say!(
        "scenario    {}: {} unmeasured steps, then the median and mean of {} steps of {} s",
        file.scenario.name,
        args.steps,
        args.steps,
        file.scenario.dt
    );
    say!(
        "{:>10}  {:>8}  {:>14}  {:>14}  {:>16}",
        "agents",
        "backend",
        "median ms/step",
        "mean ms/step",
        "us/agent/step"
    );
    let mut csv = String::from(
        "scenario,agents,backend,median_ms_per_step,mean_ms_per_step,us_per_agent_step\n",
    );
    for &agents in &args.agents {
        let scenario = file.scenario.with_agents(agents);
        for (line, &(backend, threads)) in backends.iter().enumerate() {
            let mut sim = Simulation::new(&scenario, 1)
                .map_err(|e| crowd::asset::scenario::invalid(&path, e))?;
            sim.set_threads(threads.max(1))
                .map_err(|e| anyhow::anyhow!("cannot start {threads} threads: {e}"))?;
            let mut pass = match backend {
                "gpu" => Some(SimulationPass::new(&ctx, &sim, None)?),
                _ => None,
            };
            let mut step = |sim: &mut Simulation| -> Result<()> {
                match &mut pass {
                    None => sim.step(),
                    Some(pass) => pass.run(&ctx, 1, None)?,
                }
                Ok(())
            };
            for _ in 0..args.steps {
                stop_if_interrupted()?;
                step(&mut sim)?;
            }
            let mut times = Vec::with_capacity(args.steps);
            for _ in 0..args.steps {
                stop_if_interrupted()?;
                let start = Instant::now();
                step(&mut sim)?;
                times.push(start.elapsed().as_secs_f64());
            }
            let mean = times.iter().sum::<f64>() / times.len() as f64;
            times.sort_by(f64::total_cmp);
            let median = times[times.len() / 2];
            let per_agent = median * 1e6 / sim.len() as f64;
            series[line].1.push((sim.len() as f64, median * 1e3));
            say!(
                "{:>10}  {:>8}  {:>14.3}  {:>14.3}  {:>16.3}",
                sim.len(),
                backend,
                median * 1e3,
                mean * 1e3,
                per_agent
            );
            csv.push_str(&format!(
                "{},{},{backend},{},{},{}\n",
                scenario.name,
                sim.len(),
                median * 1e3,
                mean * 1e3,
                per_agent
            ));
        }
    }
    check_validation(&ctx)?;
    crowd::asset::output::write_file(&args.csv, csv.as_bytes())?;
    let title = format!(
        "crowd: the {} step on {} / {}",
        file.scenario.name,
        cpu_name(),
        ctx.device_name()
    );
    plot(&args.plot, &series, &title, ("agents", "ms per step"))?;
    say!("csv         {}", args.csv.display());
    say!("chart       {}", args.plot.display());
    Ok(())
}
