//! Files: the keyframe XML, glTF and BVH formats (each only produces the plain model;
//! nothing downstream knows which format a clip came from), finding and loading them, and the
//! files crowd writes. The shipped humanoid and clips are compiled into the binary, so `crowd`
//! works from any folder; a file on disk of the same path takes precedence.

mod bones;
pub mod bvh;
mod dom;
pub mod export;
pub mod files;
pub mod gait;
pub mod gltf;
mod gltf_data;
pub mod gltf_export;
pub mod import;
pub mod join;
pub mod keyframes;
pub mod mesh;
pub mod output;
pub mod poses_json;
pub mod recording;
pub mod scenario;
pub mod sweep;
pub mod usd_export;
pub mod video;

use std::path::{Path, PathBuf};

use crate::anim::clip::Clip;
use crate::anim::skeleton::Skeleton;
use crate::asset::import::ImportOptions;
use crate::error::{Error, Result};
use keyframes::KeyframeFile;

/// The shipped keyframe files, by their path in the repository.
pub const SHIPPED_FILES: &[(&str, &str)] = &[
    (
        "keyframes/humanoid.skeleton.xml",
        include_str!("../../keyframes/humanoid.skeleton.xml"),
    ),
    (
        "keyframes/walk.clip.xml",
        include_str!("../../keyframes/walk.clip.xml"),
    ),
    (
        "keyframes/run.clip.xml",
        include_str!("../../keyframes/run.clip.xml"),
    ),
    (
        "keyframes/greet.clip.xml",
        include_str!("../../keyframes/greet.clip.xml"),
    ),
    (
        "keyframes/box.clip.xml",
        include_str!("../../keyframes/box.clip.xml"),
    ),
    (
        "keyframes/jump.clip.xml",
        include_str!("../../keyframes/jump.clip.xml"),
    ),
    (
        "keyframes/idle.clip.xml",
        include_str!("../../keyframes/idle.clip.xml"),
    ),
    (
        "keyframes/humanoid.gait.xml",
        include_str!("../../keyframes/humanoid.gait.xml"),
    ),
    (
        "scenarios/circle.scenario.xml",
        include_str!("../../scenarios/circle.scenario.xml"),
    ),
    (
        "scenarios/circle-rvo2.scenario.xml",
        include_str!("../../scenarios/circle-rvo2.scenario.xml"),
    ),
    (
        "scenarios/disk-rvo2.scenario.xml",
        include_str!("../../scenarios/disk-rvo2.scenario.xml"),
    ),
    (
        "scenarios/blocks.scenario.xml",
        include_str!("../../scenarios/blocks.scenario.xml"),
    ),
    (
        "scenarios/crossing.scenario.xml",
        include_str!("../../scenarios/crossing.scenario.xml"),
    ),
    (
        "scenarios/corridor.scenario.xml",
        include_str!("../../scenarios/corridor.scenario.xml"),
    ),
    (
        "scenarios/bottleneck.scenario.xml",
        include_str!("../../scenarios/bottleneck.scenario.xml"),
    ),
    (
        "scenarios/plaza.scenario.xml",
        include_str!("../../scenarios/plaza.scenario.xml"),
    ),
];

/// The shipped scenarios, by name (`scenarios/NAME.scenario.xml`).
pub const SHIPPED_SCENARIOS: &[&str] = &[
    "circle",
    "circle-rvo2",
    "disk-rvo2",
    "blocks",
    "crossing",
    "corridor",
    "bottleneck",
    "plaza",
    "one-way",
    "periodic",
    "counterflow",
];

/// The file of a shipped scenario's name, or the path as given.
pub fn scenario_path(name_or_path: &str) -> PathBuf {
    if SHIPPED_SCENARIOS.contains(&name_or_path) {
        PathBuf::from(format!("scenarios/{name_or_path}.scenario.xml"))
    } else {
        PathBuf::from(name_or_path)
    }
}

/// The shipped humanoid's gait: idle, walk and run.
pub const SHIPPED_GAIT: &str = "keyframes/humanoid.gait.xml";

/// Names of the shipped clips, each `keyframes/<name>.clip.xml`.
pub const SHIPPED_CLIPS: &[&str] = &["walk", "run", "greet", "box", "jump", "idle"];

/// The path a clip argument stands for: a shipped clip's name, or a file path.
pub fn clip_path(name_or_path: &str) -> PathBuf {
    if SHIPPED_CLIPS.contains(&name_or_path) {
        PathBuf::from(format!("keyframes/{name_or_path}.clip.xml"))
    } else {
        PathBuf::from(name_or_path)
    }
}

/// Reads a text file from disk or, where there is no such file, from the shipped files.
pub fn read_text(path: &Path) -> Result<String> {
    match files::read_text(path) {
        Err(Error::Io { file, reason }) => shipped(path)
            .map(str::to_string)
            .ok_or(Error::Io { file, reason }),
        other => other,
    }
}

fn shipped(path: &Path) -> Option<&'static str> {
    let normal: PathBuf = path.components().collect();
    SHIPPED_FILES
        .iter()
        .find(|(name, _)| Path::new(name) == normal)
        .map(|(_, text)| *text)
}

pub fn load_skeleton(path: &Path) -> Result<Skeleton> {
    keyframes::parse_skeleton(&read_text(path)?, path)
}

/// Loads a keyframe file of either kind.
pub fn load_keyframe_file(path: &Path) -> Result<KeyframeFile> {
    keyframes::parse(&read_text(path)?, path)
}

/// The kinds of file a clip can come from, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClipFormat {
    Keyframes,
    Gltf,
    Bvh,
}

impl ClipFormat {
    pub fn of(path: &Path) -> ClipFormat {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("glb" | "gltf") => ClipFormat::Gltf,
            Some("bvh") => ClipFormat::Bvh,
            _ => ClipFormat::Keyframes,
        }
    }
}

/// Loads a clip and its skeleton: the one given, or the one the clip names.
pub fn load_clip(path: &Path, skeleton: Option<&Skeleton>) -> Result<(Skeleton, Clip)> {
    load_clip_with(path, skeleton, &ImportOptions::default())
}

/// Loads a clip of any format. `skeleton` replaces the skeleton a keyframe clip names; glTF and
/// BVH files carry their own.
pub fn load_clip_with(
    path: &Path,
    skeleton: Option<&Skeleton>,
    options: &ImportOptions,
) -> Result<(Skeleton, Clip)> {
    match ClipFormat::of(path) {
        ClipFormat::Gltf => gltf::load(path, options),
        ClipFormat::Bvh => bvh::load(path, options),
        ClipFormat::Keyframes => load_keyframe_clip(path, skeleton),
    }
}

fn load_keyframe_clip(path: &Path, skeleton: Option<&Skeleton>) -> Result<(Skeleton, Clip)> {
    let doc = keyframes::parse_clip(&read_text(path)?, path)?;
    let skeleton = match skeleton {
        Some(s) => s.clone(),
        None => {
            let skeleton_path = doc.skeleton_path()?;
            let text = read_text(&skeleton_path).map_err(|e| match e {
                Error::Io { reason, .. } => doc.skeleton_error(format!(
                    "cannot read the skeleton file {}: {reason}; fix the 'skeleton' attribute or pass --skeleton FILE",
                    skeleton_path.display()
                )),
                other => other,
            })?;
            keyframes::parse_skeleton(&text, &skeleton_path)?
        }
    };
    let clip = doc.build(&skeleton)?;
    Ok((skeleton, clip))
}

/// Loads the clips a crowd plays (shipped names or paths) with default import options.
pub fn load_clips<S: AsRef<str>>(names: &[S]) -> Result<(Skeleton, Vec<Clip>)> {
    load_crowd_clips(names, &ImportOptions::default())
}

/// Loads the clips a crowd plays; they share the first clip's skeleton. Imported motion (glTF,
/// BVH) is made to loop in place: its root's travel becomes the clip's ground speed, pointing
/// along +Z (see [`crate::anim::locomotion::make_in_place`]).
pub fn load_crowd_clips<S: AsRef<str>>(
    names: &[S],
    options: &ImportOptions,
) -> Result<(Skeleton, Vec<Clip>)> {
    if names.is_empty() || names.iter().any(|n| n.as_ref().trim().is_empty()) {
        return Err(Error::Invalid(format!(
            "name one or more clips: shipped ones ({}) or clip files",
            SHIPPED_CLIPS.join(", ")
        )));
    }
    let mut skeleton: Option<Skeleton> = None;
    let mut clips = Vec::with_capacity(names.len());
    for name in names {
        let path = clip_path(name.as_ref());
        // Each clip with its own skeleton, compared below: a keyframe clip built on another
        // clip's skeleton would only report its joints as unknown.
        let (mut own, mut clip) = load_clip_with(&path, None, options)?;
        if ClipFormat::of(&path) != ClipFormat::Keyframes {
            let height = first_key_height(&own, &clip).unwrap_or(0.0);
            if options.scale.is_none() && height > MAX_HUMAN_HEIGHT {
                eprintln!(
                    "note: {} is {height:.0} units tall, too tall for metres: taking it to be in centimetres (--scale 0.01); pass --scale to choose",
                    path.display()
                );
                let centimetres = ImportOptions {
                    scale: Some(0.01),
                    ..options.clone()
                };
                (own, clip) = load_clip_with(&path, None, &centimetres)?;
            }
            crate::anim::locomotion::make_in_place(&mut clip, &own)
                .map_err(|why| Error::in_file(&path, why))?;
        }
        match &skeleton {
            None => skeleton = Some(own),
            Some(first) if !same_joints(first, &own) => {
                return Err(Error::in_file(
                    &path,
                    format!("this clip animates skeleton '{}', the crowd's first clip '{}': a crowd plays clips of one skeleton", own.name(), first.name()),
                ))
            }
            Some(_) => {}
        }
        clips.push(clip);
    }
    Ok((skeleton.expect("at least one clip"), clips))
}

/// Taller than this (in file units at scale 1), a crowd member is not in metres.
const MAX_HUMAN_HEIGHT: f32 = 10.0;

/// From the lowest to the highest bone box at the clip's first key; `None` for a skeleton
/// with no bone boxes.
pub fn first_key_height(skeleton: &Skeleton, clip: &Clip) -> Option<f32> {
    let first = &crate::anim::poses::model_poses(skeleton, clip, &[clip.key_times()[0]])[0];
    skeleton
        .bone_corners(first)
        .map(|c| (c.y, c.y))
        .reduce(|(lo, hi), (y, _)| (lo.min(y), hi.max(y)))
        .map(|(low, high)| high - low)
}

fn same_joints(a: &Skeleton, b: &Skeleton) -> bool {
    a.len() == b.len()
        && a.joints()
            .iter()
            .zip(b.joints())
            .all(|(x, y)| x.name == y.name && x.parent == y.parent)
}
