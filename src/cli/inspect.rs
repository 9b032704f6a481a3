//! `crowd inspect`: a summary of a skeleton or clip file.

use std::path::Path;

use anyhow::Result;

use super::args::ImportArgs;
use super::values;
use crowd::anim::skeleton::Skeleton;
use crowd::asset;
use crowd::asset::keyframes::KeyframeFile;

/// Summarise a skeleton or clip file.
#[derive(clap::Args)]
pub struct InspectArgs {
    /// A keyframe file (skeleton, clip or gait), a .glb/.gltf/.bvh file, or a shipped clip's
    /// name (walk, run, greet, box, jump, idle).
    #[arg(value_parser = values::name_or_path)]
    pub file: String,
    #[command(flatten)]
    pub import: ImportArgs,
}

pub fn run(args: &InspectArgs) -> Result<()> {
    let path = &asset::clip_path(&args.file);
    let import = &args.import.options();
    if path.to_string_lossy().ends_with(".gait.xml") {
        return print_gait(path, &asset::gait::load(path, import)?);
    }
    let is_skeleton = asset::ClipFormat::of(path) == asset::ClipFormat::Keyframes
        && matches!(asset::load_keyframe_file(path)?, KeyframeFile::Skeleton(_));
    match is_skeleton {
        true => {
            print_skeleton(path, &asset::load_skeleton(path)?);
            Ok(())
        }
        false => {
            let (skeleton, clip) = asset::load_clip_with(path, None, import)?;
            let height = match asset::first_key_height(&skeleton, &clip) {
                Some(h) => format!("{h:.2} m from lowest to highest bone at the first key"),
                None => "no bone boxes".to_string(),
            };
            println!("clip        {} ({})", clip.name(), path.display());
            println!(
                "skeleton    {} ({} joints, {height})",
                skeleton.name(),
                skeleton.len(),
            );
            println!("keys        {}", clip.key_count());
            println!("duration    {:.3} s", clip.duration());
            println!("loop        {}", if clip.looping() { "yes" } else { "no" });
            println!("ground      {:.2} m/s", clip.ground_speed());
            if asset::ClipFormat::of(path) != asset::ClipFormat::Keyframes {
                let mut in_place = clip.clone();
                crowd::sim::locomotion::make_in_place(&mut in_place, &skeleton)
                    .map_err(|why| anyhow::anyhow!("{}: {why}", path.display()))?;
                println!(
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
            println!("key times   {}{more}", times.join(" "));
            let mut modes: Vec<(&str, Vec<&str>)> = Vec::new();
            for (joint, mode) in skeleton.joints().iter().zip(clip.interpolation()) {
                match modes.iter_mut().find(|(m, _)| *m == mode.name()) {
                    Some((_, joints)) => joints.push(&joint.name),
                    None => modes.push((mode.name(), vec![&joint.name])),
                }
            }
            for (mode, joints) in modes {
                println!("{mode:<11} {}", joints.join(" "));
            }
            Ok(())
        }
    }
}

fn print_skeleton(path: &Path, skeleton: &Skeleton) {
    let rest = crowd::anim::sampling::rest_model(skeleton);
    let height = skeleton.bone_corners(&rest).map(|c| c.y).reduce(f32::max);
    println!("skeleton    {} ({})", skeleton.name(), path.display());
    println!("joints      {}", skeleton.len());
    match height {
        Some(h) => println!("height      {h:.3} m (top of the highest bone box in the rest pose)"),
        None => println!("height      - (no bone boxes)"),
    }
    println!();
    println!(
        "{:>3}  {:<12} {:<12} {:>22}  bone size",
        "#", "joint", "parent", "offset"
    );
    for (i, j) in skeleton.joints().iter().enumerate() {
        let parent = j.parent.map_or("-", |p| skeleton.joints()[p].name.as_str());
        let t = j.rest.translation;
        let bone = j.bone.map_or("-".to_string(), |b| {
            format!("{:.2} x {:.2} x {:.2}", b.size.x, b.size.y, b.size.z)
        });
        println!(
            "{i:>3}  {:<12} {:<12} {:>22}  {bone}",
            j.name,
            parent,
            format!("({:.2}, {:.2}, {:.2})", t.x, t.y, t.z)
        );
    }
}

/// A gait's clips and what a few speeds make of them.
fn print_gait(path: &Path, set: &asset::gait::GaitSet) -> Result<()> {
    let gait = &set.gait;
    println!("gait        {}", path.display());
    println!(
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
        println!(
            "clip        {:<10} {:>5.2} m/s, cycle {:.3} s, {sync}",
            clip.name(),
            c.speed,
            c.duration
        );
    }
    println!("max speed   {:.2} m/s", gait.max_speed());
    println!();
    println!(
        "{:>9}  {:>9}  layers (clip weight x rate)",
        "speed", "cycle"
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
        println!(
            "{:>5.2} m/s  {:>7.3} s  {}",
            blend.speed,
            blend.cycle,
            layers.join(", ")
        );
    }
    Ok(())
}
