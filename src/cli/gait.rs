//! `crowd gait`: one body whose desired speed ramps up and back down, through the gait's
//! clips; per speed band the clips' weights, the cadence, the stride and how fast a foot on
//! the ground moves (it should not: a planted foot that moves slides).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use glam::{Mat4, Vec2, Vec3};
use plotters::prelude::*;

use super::args::ImportArgs;
use super::values;
use crowd::asset;
use crowd::asset::gait::GaitSet;
use crowd::sim::motion::{looks_for_steps, pose, Feet, GaitScratch, MotionLimits, MotionState};

/// A foot counts as on the ground within this height of its lowest, metres.
const GROUND_BAND: f32 = 0.015;

/// Whether a foot is planted on a frame where its height is `this` (its lowest over the run
/// `low`): on the ground then and on the frames before and after it (where there is one
/// after). A swing foot skims the ground for a frame or two just before its heel strikes,
/// moving at two or three times the body's speed: that is a step landing, not a slide.
pub fn planted(before: f32, this: f32, after: Option<f32>, low: f32) -> bool {
    let down = |y: f32| y <= low + GROUND_BAND;
    down(before) && down(this) && after.is_none_or(down)
}
/// Width of the speed bands of the table, m/s.
const BAND: f32 = 0.5;

/// Walk one body through a gait while its desired speed ramps, and measure its feet.
#[derive(clap::Args)]
pub struct GaitArgs {
    /// The gait file (default: the shipped humanoid's idle, walk and run).
    #[arg(long, default_value = asset::SHIPPED_GAIT, value_parser = values::path, conflicts_with = "clips")]
    pub gait: PathBuf,
    /// Or the gait's clips, comma-separated (shipped names or files), each at its ground
    /// speed, e.g. idle,walk,run.
    #[arg(long, value_delimiter = ',')]
    pub clips: Option<Vec<String>>,
    /// Desired speed from FROM to TO m/s over SECONDS, then back.
    #[arg(long, default_value = "0:4:20", value_parser = parse_ramp)]
    pub ramp: (f32, f32, f32),
    /// Frames (steps) per second.
    #[arg(long, default_value_t = 60.0, allow_hyphen_values = true, value_parser = values::number(10.0, 1000.0, "steps per second"))]
    pub fps: f32,
    /// Per frame: time, speed, weights and every joint's world matrix, as JSON.
    #[arg(long, value_parser = values::path)]
    pub json: Option<PathBuf>,
    /// Per frame: time, desired and actual speed, phase, weights, foot heights and speeds.
    #[arg(long, value_parser = values::path)]
    pub csv: Option<PathBuf>,
    /// A chart of speed and weights against time (PNG).
    #[arg(long, value_parser = values::path)]
    pub plot: Option<PathBuf>,
    /// Leave the feet as the clips put them: no foot locking (to compare).
    #[arg(long)]
    pub no_foot_lock: bool,
    /// Blend the clips by weight only, each at its own time, without a common gait phase:
    /// the baseline of blend spaces (to compare; implies --no-foot-lock, whose contacts
    /// follow the phase).
    #[arg(long)]
    pub no_phase_sync: bool,
    #[command(flatten)]
    pub import: ImportArgs,
}

fn parse_ramp(s: &str) -> Result<(f32, f32, f32), String> {
    let parts: Vec<&str> = s.split(':').collect();
    let number = |p: &str, lo: f32, hi: f32| {
        p.trim()
            .parse::<f32>()
            .ok()
            .filter(|v| (lo..=hi).contains(v))
    };
    match parts[..] {
        [a, b, c] => match (
            number(a, 0.0, 100.0),
            number(b, 0.0, 100.0),
            number(c, 0.1, 3600.0),
        ) {
            (Some(a), Some(b), Some(c)) => Ok((a, b, c)),
            _ => Err("give FROM:TO:SECONDS with speeds from 0 to 100 m/s and 0.1 to 3600 s".into()),
        },
        _ => Err(format!(
            "{} is not FROM:TO:SECONDS, e.g. 0:4:20",
            crowd::error::quoted(s)
        )),
    }
}

/// The most frames a run makes: at 60 steps a second, a ramp of 2.3 hours each way.
const MAX_FRAMES: f64 = 1_000_000.0;

/// One step of the run: what the table, the CSV and the chart need (the joints' matrices go
/// to the JSON file as they are made, and are not kept).
struct Frame {
    time: f32,
    desired: f32,
    state: MotionState,
    /// Weight per gait clip.
    weights: Vec<f32>,
    cycle: f32,
    /// The left and right ankles' world positions.
    feet: [Vec3; 2],
}

/// The largest move of a joint between two frames beyond the body's travel: (distance,
/// joint, time).
#[derive(Default)]
struct Jump(f32, usize, f32);

pub fn run(args: &GaitArgs) -> Result<()> {
    asset::output::check_outputs(&[
        ("--json", args.json.as_deref()),
        ("--csv", args.csv.as_deref()),
        ("--plot", args.plot.as_deref()),
    ])?;
    let frames_asked = 2.0 * f64::from(args.ramp.2) * f64::from(args.fps) + 1.0;
    if frames_asked > MAX_FRAMES {
        bail!(
            "--ramp over {} s each way at --fps {} makes {frames_asked:.0} frames; crowd gait runs at most {MAX_FRAMES}: shorten the ramp or lower --fps",
            args.ramp.2,
            args.fps
        );
    }
    let set = match &args.clips {
        Some(names) => asset::gait::of_clips(names, &args.import.options()).context("--clips")?,
        None => asset::gait::load(&args.gait, &args.import.options())?,
    };
    let source = match &args.clips {
        Some(names) => names.join(","),
        None => args.gait.display().to_string(),
    };
    let (lock, sync) = (
        !(args.no_foot_lock || args.no_phase_sync),
        !args.no_phase_sync,
    );
    let feet = set
        .skeleton
        .feet()
        .ok_or_else(|| anyhow::anyhow!("{source}: the skeleton has no feet to measure"))?;
    let names: Vec<&str> = set
        .gait
        .clips()
        .iter()
        .map(|c| set.clips[c.clip].name())
        .collect();
    asset::output::stop_on_signals();
    let mut json = args
        .json
        .as_deref()
        .map(|path| JsonFrames::create(path, &set))
        .transpose()?;
    let mut jump = Jump::default();
    let mut last: Option<(Vec<Mat4>, Vec2)> = None;
    let frames = simulate(
        &set,
        args.ramp,
        args.fps,
        lock,
        sync,
        feet,
        |frame, world| {
            if asset::output::interrupted() {
                bail!("interrupted; no output was written");
            }
            if let Some(json) = &mut json {
                json.add(frame, world, &names)?;
            }
            if let Some((before, position)) = &last {
                jump.add(
                    before,
                    world,
                    (frame.state.position - *position).length(),
                    frame.time,
                );
            }
            last = Some((world.to_vec(), frame.state.position));
            Ok(())
        },
    )?;
    let foot_speeds = planted_foot_speeds(&frames, args.fps);

    say!(
        "gait        {} ({}), desired speed {} to {} m/s over {} s and back, {} steps a second, {}",
        source,
        names.join(", "),
        args.ramp.0,
        args.ramp.1,
        args.ramp.2,
        args.fps,
        match (lock, sync) {
            (true, _) => "phase-synchronised, planted feet locked (two-bone IK)",
            (false, true) => "phase-synchronised, feet not locked",
            (false, false) => "clips blended by weight without phase sync, feet not locked",
        }
    );
    say!();
    say_raw!("{}", table(&frames, &foot_speeds, &names));
    let all: Vec<f32> = foot_speeds.iter().flatten().copied().collect();
    let (mean, p95) = mean_and_p95(&all);
    say!();
    say!("planted foot speed over the run: mean {mean:.3} m/s, 95th percentile {p95:.3} m/s ({} samples)", all.len());
    let travel: f32 = frames
        .windows(2)
        .map(|w| (w[1].state.position - w[0].state.position).length())
        .sum();
    let integral: f32 = frames
        .iter()
        .skip(1)
        .map(|f| f.state.speed / args.fps)
        .sum();
    say!("travel      {travel:.3} m (integral of the speed: {integral:.3} m)");
    let Jump(jump, joint, at) = jump;
    let (alone, clip) = largest_jump_alone(&set, args.fps);
    say!(
        "largest move {:.1} cm of a joint between two frames beyond the travel ({} at {at:.2} s); the clips played alone at their fastest: {:.1} cm ({clip})",
        jump * 100.0,
        set.skeleton.joints()[joint].name,
        alone * 100.0
    );

    if let (Some(json), Some(path)) = (json, &args.json) {
        json.finish()?;
        say!("json        {}", path.display());
    }
    if let Some(path) = &args.csv {
        let mut file = asset::output::OutputFile::create(path)?;
        write_csv(&mut file, &frames, &foot_speeds, &names).map_err(|e| file.error("CSV", e))?;
        file.commit()?;
        say!("csv         {}", path.display());
    }
    if let Some(path) = &args.plot {
        plot(path, &frames, &names)?;
        say!("chart       {}", path.display());
    }
    Ok(())
}

/// The body from standing, desired speed ramping up then down, one frame a step; `each`
/// sees every frame with its joints' world matrices as it is made.
fn simulate(
    set: &GaitSet,
    (from, to, seconds): (f32, f32, f32),
    fps: f32,
    lock: bool,
    sync: bool,
    (left, right): (usize, usize),
    mut each: impl FnMut(&Frame, &[Mat4]) -> Result<()>,
) -> Result<Vec<Frame>> {
    let dt = 1.0 / fps;
    let steps = (2.0 * seconds * fps).round() as usize;
    let limits = MotionLimits::default();
    let mut scratch = GaitScratch::new(&set.skeleton);
    scratch.phase_sync = sync;
    let mut state = MotionState::at(Vec2::ZERO, 0.0);
    let mut frames = Vec::with_capacity(steps + 1);
    let mut world = vec![Mat4::IDENTITY; set.skeleton.len()];
    for i in 0..=steps {
        let time = i as f32 * dt;
        let along = if time <= seconds {
            time / seconds
        } else {
            2.0 - time / seconds
        };
        let desired = from + (to - from) * along.clamp(0.0, 1.0);
        let before = state;
        if i > 0 {
            state = state.step(Vec2::new(0.0, desired), &set.gait, &limits, dt);
        }
        let (skeleton, clips, gait) = (&set.skeleton, &set.clips, &set.gait);
        let feet = if lock {
            let looks = looks_for_steps(0, i as u64);
            state = state.lock_feet(&before, skeleton, clips, gait, dt, looks, &mut scratch);
            Feet::Held
        } else {
            Feet::Free
        };
        pose(
            skeleton,
            clips,
            gait,
            &state,
            feet,
            &mut scratch,
            &mut world,
        );
        let blend = state.blend(&set.gait);
        let mut weights = vec![0.0; set.gait.clips().len()];
        for l in blend.layers.iter().flatten() {
            weights[l.gait_clip] += l.weight;
        }
        let frame = Frame {
            time,
            desired,
            state,
            weights,
            cycle: blend.cycle,
            feet: [
                world[left].w_axis.truncate(),
                world[right].w_axis.truncate(),
            ],
        };
        each(&frame, &world)?;
        frames.push(frame);
    }
    Ok(frames)
}

/// Per frame (from the second), the ground speed of each foot [`planted`] on it.
fn planted_foot_speeds(frames: &[Frame], fps: f32) -> Vec<Vec<f32>> {
    // The ground: each foot's lowest height, taken as the 2nd percentile of its heights over
    // the run so that a rare dip below the ground does not set it.
    let lowest = |foot: usize| {
        let mut heights: Vec<f32> = frames.iter().map(|f| f.feet[foot].y).collect();
        heights.sort_by(f32::total_cmp);
        heights[heights.len() / 50]
    };
    let low = [lowest(0), lowest(1)];
    let mut out = vec![Vec::new()];
    for k in 1..frames.len() {
        let mut speeds = Vec::new();
        for (foot, low) in low.iter().enumerate() {
            let (a, b) = (frames[k - 1].feet[foot], frames[k].feet[foot]);
            let after = frames.get(k + 1).map(|f| f.feet[foot].y);
            if planted(a.y, b.y, after, *low) {
                speeds.push(Vec2::new(b.x - a.x, b.z - a.z).length() * fps);
            }
        }
        out.push(speeds);
    }
    out
}

impl Jump {
    /// Takes the moves of the joints from `before` to `after`, a frame at `time` in which
    /// the body travelled `travel`: the jump a blend, a transition or a foot lock would add.
    fn add(&mut self, before: &[Mat4], after: &[Mat4], travel: f32, time: f32) {
        for (j, (a, b)) in before.iter().zip(after).enumerate() {
            let moved = (b.w_axis - a.w_axis).truncate().length() - travel;
            if moved > self.0 {
                *self = Jump(moved, j, time);
            }
        }
    }
}

/// The same for each clip played alone, in place, over one cycle, at the fastest rate it plays
/// alone in the gait (the fastest clip at the gait's maximum rate, the others at 1): what the
/// clips themselves move a joint in a frame. (Distance, clip.)
fn largest_jump_alone(set: &GaitSet, fps: f32) -> (f32, String) {
    let gait = &set.gait;
    let fastest = gait.clips().len() - 1;
    let mut worst = (0.0, String::new());
    for (i, c) in gait.clips().iter().enumerate() {
        let clip = &set.clips[c.clip];
        let rate = if i == fastest {
            gait.max_speed() / c.speed.max(1e-6)
        } else {
            1.0
        };
        let rate = if c.speed > 0.0 { rate } else { 1.0 };
        let steps = (c.duration / rate * fps).ceil() as usize + 1;
        let times: Vec<f32> = (0..=steps).map(|k| k as f32 / fps * rate).collect();
        let frames = crowd::anim::poses::model_poses(&set.skeleton, clip, &times);
        for w in frames.windows(2) {
            for (a, b) in w[0].iter().zip(&w[1]) {
                let moved = (b.w_axis - a.w_axis).truncate().length();
                if moved > worst.0 {
                    worst = (moved, clip.name().to_string());
                }
            }
        }
    }
    worst
}

fn mean_and_p95(v: &[f32]) -> (f32, f32) {
    if v.is_empty() {
        return (0.0, 0.0);
    }
    let mut sorted = v.to_vec();
    sorted.sort_by(f32::total_cmp);
    let mean = sorted.iter().sum::<f32>() / sorted.len() as f32;
    (
        mean,
        sorted[((sorted.len() - 1) as f32 * 0.95).round() as usize],
    )
}

fn table(frames: &[Frame], foot_speeds: &[Vec<f32>], names: &[&str]) -> String {
    let mut s = format!(
        "{:>11}  {:<32} {:>9} {:>8}  {:>16}\n",
        "speed", "clips (mean weight)", "cadence", "stride", "planted foot m/s"
    );
    let top = frames.iter().map(|f| f.state.speed).fold(0.0, f32::max);
    let bands = (top / BAND).floor() as usize + 1;
    for b in 0..bands {
        let (lo, hi) = (b as f32 * BAND, (b + 1) as f32 * BAND);
        let members: Vec<usize> = (0..frames.len())
            .filter(|&i| (lo..hi).contains(&frames[i].state.speed))
            .collect();
        if members.is_empty() {
            continue;
        }
        let n = members.len() as f32;
        let weights: Vec<String> = (0..names.len())
            .filter_map(|c| {
                let w = members.iter().map(|&i| frames[i].weights[c]).sum::<f32>() / n;
                (w >= 0.005).then(|| format!("{} {w:.2}", names[c]))
            })
            .collect();
        let cycle = members.iter().map(|&i| frames[i].cycle).sum::<f32>() / n;
        let speed = members.iter().map(|&i| frames[i].state.speed).sum::<f32>() / n;
        let (cadence, stride) = if cycle > 0.0 && speed > 0.01 {
            (
                format!("{:.0}/min", 120.0 / cycle),
                format!("{:.2} m", speed * cycle),
            )
        } else {
            ("-".into(), "-".into())
        };
        let feet: Vec<f32> = members
            .iter()
            .flat_map(|&i| foot_speeds[i].iter().copied())
            .collect();
        let (mean, p95) = mean_and_p95(&feet);
        let _ = writeln!(
            s,
            "{lo:>4.1}-{hi:<3.1} m/s  {:<32} {cadence:>9} {stride:>8}  {mean:>6.3} / {p95:<6.3}",
            weights.join(", ")
        );
    }
    s + "(cadence in steps a minute; stride per gait cycle, two steps; planted foot: mean / 95th percentile)\n"
}

/// The JSON file of the frames, written as they are made.
struct JsonFrames {
    file: asset::output::OutputFile,
    first: bool,
}

impl JsonFrames {
    fn create(path: &std::path::Path, set: &GaitSet) -> Result<JsonFrames> {
        let mut file = asset::output::OutputFile::create(path)?;
        let joints: Vec<String> = set
            .skeleton
            .joints()
            .iter()
            .map(|j| serde_json::Value::from(j.name.as_str()).to_string())
            .collect();
        let parents: Vec<String> = set
            .skeleton
            .parent_indices()
            .iter()
            .map(i32::to_string)
            .collect();
        write!(
            file,
            "{{\n  \"joints\": [{}],\n  \"parents\": [{}],\n  \"frames\": [\n",
            joints.join(", "),
            parents.join(", ")
        )
        .map_err(|e| file.error("JSON", e))?;
        Ok(JsonFrames { file, first: true })
    }

    fn add(&mut self, f: &Frame, world: &[Mat4], names: &[&str]) -> Result<()> {
        let weights: Vec<String> = names
            .iter()
            .zip(&f.weights)
            .map(|(n, w)| format!("{}: {w}", serde_json::Value::from(*n)))
            .collect();
        let world: Vec<String> = world
            .iter()
            .map(|m| {
                let v: Vec<String> = m.to_cols_array().iter().map(|x| format!("{x}")).collect();
                format!("[{}]", v.join(", "))
            })
            .collect();
        let separator = if self.first { "" } else { ",\n" };
        self.first = false;
        write!(
            self.file,
            "{separator}    {{\"time\": {}, \"speed\": {}, \"weights\": {{{}}}, \"world\": [{}]}}",
            f.time,
            f.state.speed,
            weights.join(", "),
            world.join(", "),
        )
        .map_err(|e| self.file.error("JSON", e))?;
        Ok(())
    }

    fn finish(mut self) -> Result<()> {
        writeln!(self.file, "\n  ]\n}}").map_err(|e| self.file.error("JSON", e))?;
        Ok(self.file.commit()?)
    }
}

fn write_csv(
    out: &mut impl std::io::Write,
    frames: &[Frame],
    foot_speeds: &[Vec<f32>],
    names: &[&str],
) -> std::io::Result<()> {
    write!(out, "time,desired_speed,speed,phase,cycle")?;
    for n in names {
        write!(out, ",weight_{n}")?;
    }
    writeln!(out, ",left_foot_y,right_foot_y,planted_foot_speeds")?;
    for (f, feet) in frames.iter().zip(foot_speeds) {
        write!(
            out,
            "{},{},{},{},{}",
            f.time, f.desired, f.state.speed, f.state.phase, f.cycle
        )?;
        for w in &f.weights {
            write!(out, ",{w}")?;
        }
        let speeds: Vec<String> = feet.iter().map(|v| format!("{v:.4}")).collect();
        writeln!(out, ",{},{},{}", f.feet[0].y, f.feet[1].y, speeds.join(" "))?;
    }
    Ok(())
}

fn plot(path: &std::path::Path, frames: &[Frame], names: &[&str]) -> Result<()> {
    const SIZE: (u32, u32) = (1100, 700);
    let mut rgb = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    draw(&mut rgb, SIZE, frames, names)
        .map_err(|e| anyhow::anyhow!("{}: cannot draw the chart: {e}", path.display()))?;
    Ok(asset::output::write_png_rgb(path, SIZE.0, SIZE.1, &rgb)?)
}

fn draw(
    rgb: &mut [u8],
    size: (u32, u32),
    frames: &[Frame],
    names: &[&str],
) -> std::result::Result<(), String> {
    super::chart::register_font();
    let root = BitMapBackend::with_buffer(rgb, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (top, bottom) = root.split_vertically(size.1 / 2);
    let line = |value: &dyn Fn(&Frame) -> f32| -> Vec<(f32, f32)> {
        frames.iter().map(|f| (f.time, value(f))).collect()
    };
    let max_speed = frames
        .iter()
        .map(|f| f.desired.max(f.state.speed))
        .fold(0.5, f32::max)
        * 1.1;
    let speeds = vec![
        ("desired".to_string(), BLACK.mix(0.4), line(&|f| f.desired)),
        (
            "actual".to_string(),
            Palette99::pick(0).to_rgba(),
            line(&|f| f.state.speed),
        ),
    ];
    line_chart(&top, "crowd gait: speed", "m/s", max_speed, speeds)?;
    let weights = names
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let color = Palette99::pick(c + 1).to_rgba();
            (name.to_string(), color, line(&|f| f.weights[c]))
        })
        .collect();
    line_chart(&bottom, "clip weights", "weight", 1.05, weights)?;
    root.present().map_err(|e| e.to_string())
}

/// A line of a chart: its label, colour and (time, value) points.
type Series = (String, RGBAColor, Vec<(f32, f32)>);

/// One chart of lines against time, from 0 to `top` on the y axis, with a legend.
fn line_chart(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    caption: &str,
    y_desc: &str,
    top: f32,
    series: Vec<Series>,
) -> std::result::Result<(), String> {
    let end = series
        .iter()
        .flat_map(|(_, _, points)| points.last())
        .map(|p| p.0)
        .fold(1e-3, f32::max);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(0f32..end, 0f32..top)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("seconds")
        .y_desc(y_desc)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    for (label, color, points) in series {
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    super::chart::legend(&mut chart, 14, SeriesLabelPosition::UpperRight)
}
