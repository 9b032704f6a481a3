//! Finding and loading keyframe files. The shipped humanoid and clips are compiled into the
//! binary, so `crowd` works from any folder; a file on disk of the same path takes precedence.

use std::path::{Path, PathBuf};

use crate::clip::Clip;
use crate::error::{Error, Result};
use crate::format::keyframes::{self, KeyframeFile};
use crate::skeleton::Skeleton;

/// The shipped keyframe files, by their path in the repository.
pub const SHIPPED_FILES: &[(&str, &str)] = &[
    (
        "keyframes/humanoid.skeleton.xml",
        include_str!("../keyframes/humanoid.skeleton.xml"),
    ),
    (
        "keyframes/walk.clip.xml",
        include_str!("../keyframes/walk.clip.xml"),
    ),
    (
        "keyframes/run.clip.xml",
        include_str!("../keyframes/run.clip.xml"),
    ),
    (
        "keyframes/greet.clip.xml",
        include_str!("../keyframes/greet.clip.xml"),
    ),
    (
        "keyframes/box.clip.xml",
        include_str!("../keyframes/box.clip.xml"),
    ),
    (
        "keyframes/jump.clip.xml",
        include_str!("../keyframes/jump.clip.xml"),
    ),
];

/// Names of the shipped clips, each `keyframes/<name>.clip.xml`.
pub const SHIPPED_CLIPS: &[&str] = &["walk", "run", "greet", "box", "jump"];

/// The path a clip argument stands for: a shipped clip's name, or a file path.
pub fn clip_path(name_or_path: &str) -> PathBuf {
    if SHIPPED_CLIPS.contains(&name_or_path) {
        PathBuf::from(format!("keyframes/{name_or_path}.clip.xml"))
    } else {
        PathBuf::from(name_or_path)
    }
}

/// Reads a text file from disk or, failing that, from the shipped files.
pub fn read_text(path: &Path) -> Result<String> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(text),
        Err(reason) => shipped(path).map(str::to_string).ok_or(Error::Io {
            file: path.to_path_buf(),
            reason,
        }),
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

/// Loads a clip and its skeleton: the one given, or the one the clip names.
pub fn load_clip(path: &Path, skeleton: Option<&Skeleton>) -> Result<(Skeleton, Clip)> {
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

/// Loads the clips a crowd plays (shipped names or paths); they share the first clip's skeleton.
pub fn load_clips<S: AsRef<str>>(names: &[S]) -> Result<(Skeleton, Vec<Clip>)> {
    if names.is_empty() || names.iter().any(|n| n.as_ref().trim().is_empty()) {
        return Err(Error::Invalid(format!(
            "name one or more clips: shipped ones ({}) or clip files",
            SHIPPED_CLIPS.join(", ")
        )));
    }
    let (first, rest) = names.split_first().expect("checked above");
    let (skeleton, clip) = load_clip(&clip_path(first.as_ref()), None)?;
    let mut clips = vec![clip];
    for name in rest {
        clips.push(load_clip(&clip_path(name.as_ref()), Some(&skeleton))?.1);
    }
    Ok((skeleton, clips))
}
