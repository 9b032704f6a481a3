//! `crowd inspect`: a summary of a skeleton, clip, gait or scenario file.

use std::path::Path;

use anyhow::Result;

use super::args::ImportArgs;
use super::values;
use crowd::anim::skeleton::Skeleton;
use crowd::asset;
use crowd::asset::keyframes::KeyframeFile;

/// Summarise a skeleton, clip, gait or scenario file.
#[derive(clap::Args)]
pub struct InspectArgs {
    /// A keyframe file (skeleton, clip or gait), a .glb/.gltf/.bvh file, a scenario file, or
    /// a shipped clip's or scenario's name (walk, run, ..., circle, plaza, ...).
    #[arg(value_parser = values::name_or_path)]
    pub file: String,
    #[command(flatten)]
    pub import: ImportArgs,
}

pub fn run(args: &InspectArgs) -> Result<()> {
    if asset::SHIPPED_SCENARIOS.contains(&args.file.as_str())
        || args.file.ends_with(".scenario.xml")
    {
        let path = &asset::scenario_path(&args.file);
        return print_scenario(path, &asset::scenario::load(path)?);
    }
    let path = &asset::clip_path(&args.file);
    let import = &args.import.options();
    if path.to_string_lossy().ends_with(".gait.xml") {
        return print_gait(path, &asset::gait::load(path, import)?);
    }
    let is_skeleton = asset::ClipFormat::of(path) == asset::ClipFormat::Keyframes
        && matches!(asset::load_keyframe_file(path)?, KeyframeFile::Skeleton(_));
    match is_skeleton {
        true => print_skeleton(path, &asset::load_skeleton(path)?),
        false => {
            let (skeleton, clip) = asset::load_clip_with(path, None, import)?;
            let height = match asset::first_key_height(&skeleton, &clip) {
                Some(h) => format!("{h:.2} m from lowest to highest bone at the first key"),
                None => "no bone boxes".to_string(),
            };
            say!("clip        {} ({})", clip.name(), path.display());
            say!(
                "skeleton    {} ({} joints, {height})",
                skeleton.name(),
                skeleton.len(),
            );
            say!("keys        {}", clip.key_count());
            say!("duration    {:.3} s", clip.duration());
            say!("loop        {}", if clip.looping() { "yes" } else { "no" });
            say!("ground      {:.2} m/s", clip.ground_speed());
            if asset::ClipFormat::of(path) != asset::ClipFormat::Keyframes {
                let mut in_place = clip.clone();
                crowd::anim::locomotion::make_in_place(&mut in_place, &skeleton)
                    .map_err(|why| anyhow::anyhow!("{}: {why}", path.display()))?;
                say!(
                    "in a crowd  loops in place at {:.2} m/s",
                    in_place.ground_speed()
                );
            }
            let times: Vec<String> = clip
                .key_times()
                .iter()
                .take(12)
                .map(|t| format!("{t:.3}"))
                .collect();
            let more = if clip.key_count() > 12 { " ..." } else { "" };
            say!("key times   {}{more}", times.join(" "));
            let mut modes: Vec<(&str, Vec<&str>)> = Vec::new();
            for (joint, mode) in skeleton.joints().iter().zip(clip.interpolation()) {
                match modes.iter_mut().find(|(m, _)| *m == mode.name()) {
                    Some((_, joints)) => joints.push(&joint.name),
                    None => modes.push((mode.name(), vec![&joint.name])),
                }
            }
            for (mode, joints) in modes {
                say!("{mode:<11} {}", joints.join(" "));
            }
            Ok(())
        }
    }
}

fn print_skeleton(path: &Path, skeleton: &Skeleton) -> Result<()> {
    let rest = crowd::anim::sampling::rest_model(skeleton);
    let height = skeleton.bone_corners(&rest).map(|c| c.y).reduce(f32::max);
    say!("skeleton    {} ({})", skeleton.name(), path.display());
    say!("joints      {}", skeleton.len());
    match height {
        Some(h) => say!("height      {h:.3} m (top of the highest bone box in the rest pose)"),
        None => say!("height      - (no bone boxes)"),
    }
    say!();
    say!(
        "{:>3}  {:<12} {:<12} {:>22}  bone size",
        "#",
        "joint",
        "parent",
        "offset"
    );
    for (i, j) in skeleton.joints().iter().enumerate() {
        let parent = j.parent.map_or("-", |p| skeleton.joints()[p].name.as_str());
        let t = j.rest.translation;
        let bone = j.bone.map_or("-".to_string(), |b| {
            format!("{:.2} x {:.2} x {:.2}", b.size.x, b.size.y, b.size.z)
        });
        say!(
            "{i:>3}  {:<12} {:<12} {:>22}  {bone}",
            j.name,
            parent,
            format!("({:.2}, {:.2}, {:.2})", t.x, t.y, t.z)
        );
    }
    Ok(())
}

/// A scenario's groups, obstacles and timing.
fn print_scenario(path: &Path, file: &asset::scenario::ScenarioFile) -> Result<()> {
    use crowd::sim::scenario::{Goals, Placement};
    let s = &file.scenario;
    let agents: usize = s.groups.iter().map(|g| g.count).sum();
    say!("scenario    {} ({})", s.name, path.display());
    say!(
        "agents      {agents} in {} group{}",
        s.groups.len(),
        if s.groups.len() == 1 { "" } else { "s" }
    );
    say!(
        "time        {} s in steps of {} s ({:.0} steps), ending early when all have arrived",
        s.seconds,
        s.dt,
        (s.seconds / s.dt).round()
    );
    let a = &s.avoidance;
    say!(
        "avoidance   {} neighbours within {} m, horizons {} s (agents) and {} s (obstacles), margin {} m",
        a.max_neighbors, a.neighbor_dist, a.time_horizon, a.time_horizon_obst, a.margin
    );
    for (i, g) in s.groups.iter().enumerate() {
        let start = match &g.placement {
            Placement::Circle { center, radius } => {
                format!(
                    "on a circle of {radius} m about ({}, {})",
                    center.x, center.y
                )
            }
            Placement::Rectangle { min, max } => format!(
                "in rows from ({}, {}) to ({}, {})",
                min.x, min.y, max.x, max.y
            ),
            Placement::Hexagonal { min, max } => format!(
                "packed hexagonally from ({}, {}) to ({}, {})",
                min.x, min.y, max.x, max.y
            ),
            Placement::Rings { center, spacing } => format!(
                "on rings {spacing} m apart about ({}, {})",
                center.x, center.y
            ),
            Placement::Random { min, max } => format!(
                "at random from ({}, {}) to ({}, {})",
                min.x, min.y, max.x, max.y
            ),
        };
        let goal = match &g.goals {
            Goals::Antipode { center } => {
                format!("to the point opposite about ({}, {})", center.x, center.y)
            }
            Goals::Point(p) => format!("to ({}, {})", p.x, p.y),
            Goals::Shift(by) => format!("each by ({}, {})", by.x, by.y),
            Goals::Waypoints(points) => format!("through {} waypoints", points.len()),
            Goals::Heading(d) => format!("along ({:.2}, {:.2}) for ever", d.x, d.y),
            Goals::Wander {
                min, max, stand, ..
            } => format!(
                "wandering from ({}, {}) to ({}, {}), {:.0}% standing a while",
                min.x,
                min.y,
                max.x,
                max.y,
                100.0 * stand
            ),
        };
        say!(
            "group {:<5} {} agents {start}, {goal}; {} +- {} m/s, radius {} m",
            i + 1,
            g.count,
            g.speed,
            g.speed_spread,
            g.radius
        );
    }
    let walls = s.obstacles.iter().filter(|o| o.len() == 2).count();
    say!(
        "obstacles   {} polygons and {walls} walls, {} points",
        s.obstacles.len() - walls,
        s.obstacles.iter().map(Vec::len).sum::<usize>()
    );
    if let Some(p) = s.period {
        say!(
            "periodic    along x from {} to {} m: agents leaving one end enter the other",
            p.start,
            p.start + p.length
        );
    }
    if s.avoidance.model == crowd::sim::scenario::CrowdModel::Pedestrian {
        say!(
            "model       pedestrians: slowed by the density ahead (Weidmann's fundamental diagram)"
        );
    }
    if s.avoidance.keep_right == crowd::sim::scenario::KeepRight::Oncoming {
        say!("keep right  only when meeting someone");
    }
    if let Some(gait) = &file.gait {
        say!("gait        {}", gait.display());
    }
    Ok(())
}

/// A gait's clips and what a few speeds make of them.
fn print_gait(path: &Path, set: &asset::gait::GaitSet) -> Result<()> {
    let gait = &set.gait;
    say!("gait        {}", path.display());
    say!(
        "skeleton    {} ({} joints)",
        set.skeleton.name(),
        set.skeleton.len()
    );
    for c in gait.clips() {
        let clip = &set.clips[c.clip];
        let sync = c.sync.map_or("no footfalls (in place)".to_string(), |s| {
            format!(
                "left foot down {:.3} s, right {:.3} s",
                s.left_down, s.right_down
            )
        });
        say!(
            "clip        {:<10} {:>5.2} m/s, cycle {:.3} s, {sync}",
            clip.name(),
            c.speed,
            c.duration
        );
    }
    say!("max speed   {:.2} m/s", gait.max_speed());
    say!();
    say!(
        "{:>9}  {:>9}  layers (clip weight x rate)",
        "speed",
        "cycle"
    );
    let steps = 8;
    for i in 0..=steps {
        let v = gait.max_speed() * i as f32 / steps as f32;
        let blend = gait.blend_at(v);
        let layers: Vec<String> = blend
            .layers
            .iter()
            .flatten()
            .map(|l| {
                let clip = &set.clips[gait.clips()[l.gait_clip].clip];
                format!("{} {:.2} x {:.2}", clip.name(), l.weight, l.rate)
            })
            .collect();
        say!(
            "{:>5.2} m/s  {:>7.3} s  {}",
            blend.speed,
            blend.cycle,
            layers.join(", ")
        );
    }
    Ok(())
}
