//! `crowd simulate`: a scenario run headless, its metrics printed and written.

use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{anyhow, bail, Result};

use super::args::{check_validation, GpuArgs, ImportArgs};
use super::values;
use crowd::asset;
use crowd::asset::scenario::Override;
use crowd::render::crowd_scene::steps_to;
use crowd::render::simulation::{check_simulation_fits, SimulationPass};
use crowd::render::MotionPass;
use crowd::sim::measure::{Measure, MeasureValue, Measurements};
use crowd::sim::scenario::{Metrics, Simulation};
use crowd::vk::GpuContext;

/// Run a scenario headless and measure it: arrivals, collisions, detours, time per step.
#[derive(clap::Args)]
pub struct SimulateArgs {
    /// A shipped scenario (circle, circle-rvo2, blocks, crossing, corridor, bottleneck, plaza)
    /// or a scenario file.
    pub scenario: String,
    /// Agents in all (each group scaled in proportion; a circle grows with its count).
    #[arg(long, allow_hyphen_values = true, value_parser = values::whole::<usize>(1, asset::scenario::MAX_AGENTS as u64, "agents"))]
    pub agents: Option<usize>,
    /// Change a scenario attribute for this run, PATH=VALUE (repeatable): `seconds=60`,
    /// `group[0].speed=1.5`, `avoidance.model=pedestrian`, `door.width=1.2`. PATH names
    /// elements from the root down, with `[INDEX]` where there are several of a name.
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = Override::parse)]
    pub set: Vec<Override>,
    /// Seconds to run (default: the scenario's), ending early when every agent has arrived.
    #[arg(long, allow_hyphen_values = true, value_parser = values::number(0.001, 1e6, "seconds"))]
    pub seconds: Option<f32>,
    /// Where the step runs.
    #[arg(long, value_enum, default_value = "cpu")]
    pub backend: Backend,
    /// CPU threads the step's agents are spread over (default and 0: every core); the
    /// results are the same bit for bit on any number.
    #[arg(long, allow_hyphen_values = true, value_parser = values::whole::<usize>(0, 1024, "threads"))]
    pub threads: Option<usize>,
    /// Seed for random placements and goals.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true, value_parser = values::seed)]
    pub seed: u64,
    /// The metrics as JSON.
    #[arg(long, value_parser = values::path)]
    pub metrics: Option<PathBuf>,
    /// Positions and velocities as CSV (step,agent,x,z,vx,vz), every --trace-every steps.
    #[arg(long, value_parser = values::path)]
    pub trace: Option<PathBuf>,
    #[arg(long, default_value_t = 10, allow_hyphen_values = true, value_parser = values::whole::<usize>(1, 1_000_000, "steps"))]
    pub trace_every: usize,
    /// Every step's positions as a trajectory file PedPy reads (`pedpy.load_trajectory_from_txt`:
    /// `id frame x y z` in metres, the frame rate in its header; crowd's z is PedPy's y).
    #[arg(long, value_parser = values::path)]
    pub trajectories: Option<PathBuf>,
    /// The scenario's <measure> areas and lines second by second, as CSV.
    #[arg(long, value_parser = values::path)]
    pub measurements: Option<PathBuf>,
    /// Give the agents bodies on a gait (the scenario's, or --gait) that follow ORCA's
    /// velocities, and measure how fast their planted feet slide.
    #[arg(long)]
    pub bodies: bool,
    /// Record the bodies' motion states at --record-fps into FILE (a `.crowdrun`, see
    /// docs/recording.md), for `crowd render --replay`: steps on the CPU, with --bodies, and on
    /// to --seconds whether or not everyone has arrived.
    #[arg(long, value_parser = values::path, requires = "bodies")]
    pub record: Option<PathBuf>,
    /// Frames per second of the recording.
    #[arg(long, default_value_t = 30.0, requires = "record", allow_hyphen_values = true, value_parser = values::number(0.1, 1000.0, "frames per second"))]
    pub record_fps: f32,
    /// The gait of the bodies, over the scenario's.
    #[arg(long, value_parser = values::path)]
    pub gait: Option<PathBuf>,
    #[command(flatten)]
    pub import: ImportArgs,
    #[command(flatten)]
    pub gpu: GpuArgs,
}

/// Bodies whose feet are measured, at most.
const FOOT_SAMPLE: usize = 32;
/// Steps the GPU runs between checks that every agent has arrived.
const ARRIVAL_CHECK_EVERY: usize = 128;

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// The CPU reference, one thread.
    Cpu,
    /// The whole step as compute passes on the GPU, its state kept there between steps.
    Gpu,
}

pub fn run(args: &SimulateArgs) -> Result<()> {
    asset::output::check_outputs(&[
        ("--metrics", args.metrics.as_deref()),
        ("--trace", args.trace.as_deref()),
        ("--trajectories", args.trajectories.as_deref()),
        ("--measurements", args.measurements.as_deref()),
        ("--record", args.record.as_deref()),
    ])?;
    if args.record.is_some() && args.backend == Backend::Gpu {
        bail!("--record steps on the CPU, the reference every replay is checked against: drop --backend gpu");
    }
    if args.gait.is_some() && !args.bodies {
        bail!("--gait is the gait of the bodies: add --bodies, or drop --gait");
    }
    let path = asset::scenario_path(&args.scenario);
    let file = asset::scenario::load_with(&path, &args.set)?;
    if args.measurements.is_some() && file.measures.is_empty() {
        bail!(
            "--measurements: {} has no <measure> areas or lines to write",
            path.display()
        );
    }
    let scenario = match args.agents {
        Some(n) => file.scenario.with_agents(n),
        None => file.scenario,
    };
    if let Some(seconds) = args.seconds {
        asset::scenario::check_steps(seconds, scenario.dt)
            .map_err(|why| anyhow!("--seconds: {}: {why}", path.display()))?;
    }
    let ctx = match args.backend {
        Backend::Cpu => None,
        Backend::Gpu => Some(GpuContext::new(&args.gpu.options())?),
    };
    if let Some(ctx) = &ctx {
        // The device's limits before anything is placed.
        check_simulation_fits(ctx, scenario.groups.iter().map(|g| g.count).sum())?;
    }
    let mut sim =
        Simulation::new(&scenario, args.seed).map_err(|e| asset::scenario::invalid(&path, e))?;
    if args.backend == Backend::Gpu && args.threads.is_some() {
        bail!("--threads is for the CPU backend; the GPU backend steps on the GPU");
    }
    if args.backend == Backend::Cpu {
        let threads = match args.threads {
            None | Some(0) => std::thread::available_parallelism().map_or(1, |n| n.get()),
            Some(n) => n,
        };
        sim.set_threads(threads)
            .map_err(|e| anyhow!("--threads {threads}: cannot start the threads: {e}"))?;
    }
    let mut recording = None;
    if args.bodies {
        let gait = args
            .gait
            .clone()
            .or(file.gait.clone())
            .unwrap_or_else(|| PathBuf::from(asset::SHIPPED_GAIT));
        let set = asset::gait::load(&gait, &args.import.options())?;
        sim.with_bodies(set.skeleton, set.clips, set.gait)?;
        super::args::note_body_steps(&path, scenario.dt, sim.dt());
        if let Some(out) = &args.record {
            recording = Some(super::args::start_recording(
                out,
                &super::args::RecordedScenario {
                    name: &args.scenario,
                    agents: args.agents,
                    overrides: &args.set,
                    seed: args.seed,
                    gait: &gait,
                },
                &sim,
                args.record_fps,
            )?);
        }
    }
    asset::output::stop_on_signals();
    let mut feet = FeetRecord::default();
    let gpu = match ctx {
        None => None,
        Some(ctx) => {
            let bodies = sim
                .bodies()
                .map(|walkers| MotionPass::new(&ctx, walkers, false))
                .transpose()?;
            let pass = SimulationPass::new(&ctx, &sim, bodies.as_ref())?;
            Some((ctx, pass, bodies))
        }
    };
    let seconds = args.seconds.unwrap_or(scenario.seconds);
    let steps = (f64::from(seconds) / f64::from(sim.dt())).round().max(1.0) as usize;
    // The trace goes to its file as it is made, under a temporary name until complete.
    let mut trace = match &args.trace {
        Some(path) => {
            let mut file = asset::output::OutputFile::create(path)?;
            writeln!(file, "step,agent,x,z,vx,vz").map_err(|e| file.error("the trace", e))?;
            Some(file)
        }
        None => None,
    };
    let tracing = |step: usize| args.trace.is_some() && step % args.trace_every == 0;
    let mut measured = Measurements::new(file.measures.clone(), sim.dt(), &sim.positions)
        .with_period(sim.period());
    let mut trajectories = match &args.trajectories {
        Some(path) => Some(Trajectories::create(path, &scenario.name, &sim)?),
        None => None,
    };
    // What is read after every step, which the GPU backend then reads back every step.
    let every_step = sim.bodies().is_some() || !measured.is_empty() || trajectories.is_some();
    let stop = |step: usize| -> Result<()> {
        if asset::output::interrupted() {
            bail!("interrupted at step {step} of {steps}; no output was written");
        }
        Ok(())
    };
    let started = Instant::now();
    match &gpu {
        // The whole step on the GPU, read back only for the trace, the check that all have
        // arrived (between runs of steps), the bodies' feet (each step) and the metrics.
        Some((ctx, pass, bodies)) => {
            // Runs between checks grow from one step, so that a crowd that arrives early does
            // not run on for long.
            let longest = match (every_step, &args.trace) {
                (true, _) => 1,
                (false, Some(_)) => args.trace_every,
                (false, None) => ARRIVAL_CHECK_EVERY,
            };
            let mut run = 1;
            let mut step = 0;
            while step < steps {
                stop(step)?;
                if tracing(step) {
                    if !every_step {
                        pass.download(ctx, &mut sim, None)?;
                    }
                    record(&sim, step, trace.as_mut())?;
                }
                // Runs end on the trace's steps.
                let count = run.min(longest - step % longest).min(steps - step);
                run = (2 * run).min(longest);
                pass.run(ctx, count, bodies.as_ref())?;
                step += count;
                if every_step {
                    pass.download(ctx, &mut sim, bodies.as_ref())?;
                    feet.record(&sim);
                    measured.record(&sim.positions, &sim.velocities);
                    if let Some(t) = &mut trajectories {
                        t.add(&sim)?;
                    }
                }
                if pass.finished(ctx)? {
                    break;
                }
            }
            pass.download(ctx, &mut sim, bodies.as_ref())?;
        }
        None => {
            // A recording's frame f holds the bodies after the steps that reach f / fps, as
            // a render of the scenario steps them.
            let mut next_frame = 0usize;
            let mut record_frames = |sim: &Simulation| -> Result<()> {
                if let Some(writer) = &mut recording {
                    let due = |f: usize| steps_to(sim, f as f32 / args.record_fps);
                    while due(next_frame) == sim.steps {
                        writer.push(sim.bodies().expect("recorded with bodies").states())?;
                        next_frame += 1;
                    }
                }
                Ok(())
            };
            for step in 0..steps {
                stop(step)?;
                if tracing(step) {
                    record(&sim, step, trace.as_mut())?;
                }
                record_frames(&sim)?;
                sim.step();
                feet.record(&sim);
                measured.record(&sim.positions, &sim.velocities);
                if let Some(t) = &mut trajectories {
                    t.add(&sim)?;
                }
                if sim.finished() && args.record.is_none() {
                    break;
                }
            }
            record_frames(&sim)?;
        }
    }
    let elapsed = started.elapsed().as_secs_f64();
    record(&sim, sim.steps, trace.as_mut())?;
    let metrics = sim.metrics();
    // The feet are posed and measured inside the loop: the time per step is the simulation's
    // with them, so it is reported as measured only without bodies.
    let ms_per_step = elapsed * 1e3 / metrics.steps.max(1) as f64;
    let foot_p95 = feet.planted_p95(sim.dt());
    let device = match &gpu {
        None if sim.threads() == 1 => "CPU, one thread".to_string(),
        None => format!("CPU, {} threads", sim.threads()),
        Some((ctx, _, _)) => ctx.device_name(),
    };
    print_metrics(
        &scenario.name,
        &metrics,
        ms_per_step,
        foot_p95,
        args.bodies,
        &device,
    )?;
    print_measures(&measured)?;
    if let Some((ctx, pass, bodies)) = gpu {
        drop((pass, bodies));
        check_validation(&ctx)?;
    }
    if let Some(out) = &args.metrics {
        let backend = match args.backend {
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
        };
        let mut value = json(&metrics, ms_per_step, foot_p95, backend, &device);
        value["measures"] = measures_json(&measured);
        let text = value.to_string();
        asset::output::write_file(out, text.as_bytes())?;
        say!("metrics     {}", out.display());
    }
    if let (Some(file), Some(out)) = (trace, &args.trace) {
        file.commit()?;
        say!("trace       {}", out.display());
    }
    if let (Some(t), Some(out)) = (trajectories, &args.trajectories) {
        t.file.commit()?;
        say!("trajectories {} ({} frames)", out.display(), sim.steps + 1);
    }
    if let Some(out) = &args.measurements {
        asset::output::write_file(out, measures_csv(&measured).as_bytes())?;
        say!("measurements {}", out.display());
    }
    if let (Some(writer), Some(out)) = (recording, &args.record) {
        let bytes = writer.finish()?;
        say!(
            "recording   {} ({:.1} MB, {} bytes an agent a frame)",
            out.display(),
            bytes as f64 / 1e6,
            asset::recording::STATE_BYTES
        );
    }
    Ok(())
}

/// The trajectory file PedPy reads, frame by frame as the run goes.
struct Trajectories {
    file: asset::output::OutputFile,
}

impl Trajectories {
    /// The header (frame rate, unit, columns) and the first frame, the agents where they start.
    fn create(path: &std::path::Path, name: &str, sim: &Simulation) -> Result<Trajectories> {
        let mut file = asset::output::OutputFile::create(path)?;
        write!(
            file,
            "# crowd simulate {name}: every agent at every step\n# framerate: {} fps\n# x/m y/m z/m (crowd's x and z)\n# id frame x y z\n",
            1.0 / f64::from(sim.dt())
        )
        .map_err(|e| file.error("the trajectories", e))?;
        let mut t = Trajectories { file };
        t.add(sim)?;
        Ok(t)
    }

    /// The agents' positions at the frame of `sim`'s step count.
    fn add(&mut self, sim: &Simulation) -> Result<()> {
        for (i, p) in sim.positions.iter().enumerate() {
            writeln!(self.file, "{i} {} {} {} 0", sim.steps, p.x, p.y)
                .map_err(|e| self.file.error("the trajectories", e))?;
        }
        Ok(())
    }
}

/// A line per measure, over the whole run.
fn print_measures(measured: &Measurements) -> Result<()> {
    for (k, (m, value)) in measured
        .measures()
        .iter()
        .zip(measured.totals())
        .enumerate()
    {
        match (m, value) {
            (_, MeasureValue::Area { density, speed }) => say!(
                "measure     {}: {density:.3} per m^2, speed {}",
                m.name(),
                speed.map_or("none".to_string(), |v| format!("{v:.3} m/s"))
            ),
            (Measure::Line { from, to, .. }, MeasureValue::Line { left, right, flow }) => {
                let width = f64::from((*to - *from).length());
                say!(
                    "measure     {}: {} crossings ({left} to the left, {right} to the right), {flow:.3} per s, {:.3} per m and s{}",
                    m.name(),
                    left + right,
                    flow / width,
                    crossing_flow(measured.crossing_times(k)).map_or(String::new(), |f| format!(
                        "; while crossing {f:.3} per s, {:.3} per m and s",
                        f / width
                    ))
                )
            }
            _ => unreachable!("a line's value is a line's"),
        }
    }
    Ok(())
}

/// A line's flow while agents cross it, as the bottleneck experiments measure a door's:
/// the crossings after the first over the time from the first to the last, per second.
fn crossing_flow(times: &[f32]) -> Option<f64> {
    match times {
        [first, .., last] if last > first => {
            Some((times.len() - 1) as f64 / f64::from(last - first))
        }
        _ => None,
    }
}

fn measures_json(measured: &Measurements) -> serde_json::Value {
    let values = measured.measures().iter().zip(measured.totals());
    serde_json::Value::Array(
        values
            .enumerate()
            .map(|(k, (m, value))| match (m, value) {
                (_, MeasureValue::Area { density, speed }) => serde_json::json!({
                    "name": m.name(), "kind": "area", "density": density, "speed": speed,
                }),
                (Measure::Line { from, to, .. }, MeasureValue::Line { left, right, flow }) => {
                    let width = f64::from((*to - *from).length());
                    let times = measured.crossing_times(k);
                    let crossing = crossing_flow(times);
                    serde_json::json!({
                        "name": m.name(), "kind": "line", "left": left, "right": right,
                        "flow": flow, "flow_per_metre": flow / width,
                        "first_crossing_s": times.first(), "last_crossing_s": times.last(),
                        "crossing_flow": crossing,
                        "crossing_flow_per_metre": crossing.map(|f| f / width),
                    })
                }
                _ => unreachable!("a line's value is a line's"),
            })
            .collect(),
    )
}

/// Second by second: an area's density and speed, a line's crossings and flow.
fn measures_csv(measured: &Measurements) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("time");
    for m in measured.measures() {
        let name = m.name().replace([',', '"', '\n'], " ");
        match m {
            Measure::Area { .. } => {
                let _ = write!(s, ",{name} density,{name} speed");
            }
            Measure::Line { .. } => {
                let _ = write!(s, ",{name} crossings,{name} flow");
            }
        }
    }
    s.push('\n');
    for second in measured.seconds() {
        let _ = write!(s, "{}", second.time);
        for value in &second.values {
            let _ = match value {
                MeasureValue::Area { density, speed } => write!(
                    s,
                    ",{density},{}",
                    speed.map_or(String::new(), |v| v.to_string())
                ),
                MeasureValue::Line { left, right, flow } => write!(s, ",{},{flow}", left + right),
            };
        }
        s.push('\n');
    }
    s
}

/// Adds the agents' positions and velocities at `step` to the trace, if there is one.
fn record(
    sim: &Simulation,
    step: usize,
    out: Option<&mut asset::output::OutputFile>,
) -> Result<()> {
    let Some(out) = out else {
        return Ok(());
    };
    for (i, (p, v)) in sim.positions.iter().zip(&sim.velocities).enumerate() {
        writeln!(out, "{step},{i},{},{},{},{}", p.x, p.y, v.x, v.y)
            .map_err(|e| out.error("the trace", e))?;
    }
    Ok(())
}

fn print_metrics(
    name: &str,
    m: &Metrics,
    ms_per_step: f64,
    foot: Option<f32>,
    bodies: bool,
    device: &str,
) -> Result<()> {
    say!(
        "scenario    {name}: {} agents{}, {} steps of {} s ({:.1} s), on {device}",
        m.agents,
        if bodies {
            " with bodies on the gait"
        } else {
            ""
        },
        m.steps,
        m.dt,
        m.steps as f32 * m.dt
    );
    say!(
        "reached     {:.1}% {}(stuck: {})",
        100.0 * m.reached,
        if m.wandering {
            "reached a goal "
        } else {
            "at their goals "
        },
        m.stuck
    );
    say!(
        "collisions  {:.5} per agent per step deeper than 1 cm, deepest {:.3} m (radius {} m); obstacle penetrations {}",
        m.collisions_per_agent_step, m.max_penetration_m, m.radius, m.obstacle_penetrations
    );
    let ratio = |r: Option<f32>| r.map_or("none".to_string(), |r| format!("{r:.3}"));
    say!(
        "detours     time ratio {}, path ratio {} (over legs completed)",
        ratio(m.time_ratio),
        ratio(m.path_ratio)
    );
    if let Some(p95) = foot {
        say!("feet        planted foot speed {p95:.3} m/s at the 95th percentile (first {FOOT_SAMPLE} bodies)");
    }
    say!(
        "speed       {ms_per_step:.3} ms per step, {:.2} us per agent per step{}",
        ms_per_step * 1e3 / m.agents.max(1) as f64,
        if bodies {
            " (bodies and their posed feet included)"
        } else {
            ""
        }
    );
    Ok(())
}

/// The ankles of the first bodies, step by step.
#[derive(Default)]
struct FeetRecord {
    /// Per body and foot, the ankle's world position at each step.
    tracks: Vec<Vec<glam::Vec3>>,
    world: Vec<glam::Mat4>,
    scratch: Option<crowd::sim::motion::GaitScratch>,
}

impl FeetRecord {
    fn record(&mut self, sim: &Simulation) {
        let Some(walkers) = sim.bodies() else {
            return;
        };
        let Some((left, right)) = walkers.skeleton().feet() else {
            return;
        };
        let count = walkers.len().min(FOOT_SAMPLE);
        if self.tracks.is_empty() {
            self.tracks = vec![Vec::new(); 2 * count];
            self.world = vec![glam::Mat4::IDENTITY; walkers.skeleton().len()];
        }
        let scratch = self
            .scratch
            .get_or_insert_with(|| crowd::sim::motion::GaitScratch::new(walkers.skeleton()));
        for i in 0..count {
            walkers.pose(i, scratch, &mut self.world);
            self.tracks[2 * i].push(self.world[left].w_axis.truncate());
            self.tracks[2 * i + 1].push(self.world[right].w_axis.truncate());
        }
    }

    /// The 95th percentile of the ground speed of planted ankles (on the ground, within 1.5 cm
    /// of their lowest, the 2nd percentile of their heights, on the frames either side too),
    /// as `crowd gait` measures it.
    fn planted_p95(&self, dt: f32) -> Option<f32> {
        let mut speeds = Vec::new();
        for track in &self.tracks {
            if track.len() < 2 {
                continue;
            }
            let mut heights: Vec<f32> = track.iter().map(|p| p.y).collect();
            heights.sort_by(f32::total_cmp);
            let low = heights[heights.len() / 50];
            for k in 1..track.len() {
                let (a, b) = (track[k - 1], track[k]);
                if super::gait::planted(a.y, b.y, track.get(k + 1).map(|p| p.y), low) {
                    speeds.push(glam::Vec2::new(b.x - a.x, b.z - a.z).length() / dt);
                }
            }
        }
        if speeds.is_empty() {
            return None;
        }
        speeds.sort_by(f32::total_cmp);
        Some(speeds[((speeds.len() - 1) as f32 * 0.95).round() as usize])
    }
}

fn json(
    m: &Metrics,
    ms_per_step: f64,
    foot_p95: Option<f32>,
    backend: &str,
    device: &str,
) -> serde_json::Value {
    serde_json::json!({
        "agents": m.agents,
        "steps": m.steps,
        "dt": m.dt,
        "radius": m.radius,
        "reached": m.reached,
        "reached_means": if m.wandering { "reached a goal" } else { "at the final goal" },
        "stuck": m.stuck,
        "collisions_per_agent_step": m.collisions_per_agent_step,
        "max_penetration_m": m.max_penetration_m,
        "obstacle_penetrations": m.obstacle_penetrations,
        "time_ratio": m.time_ratio,
        "path_ratio": m.path_ratio,
        "planted_foot_speed_p95": foot_p95,
        "ms_per_step": ms_per_step,
        "backend": backend,
        "device": device,
    })
}
