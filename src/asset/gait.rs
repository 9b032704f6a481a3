//! Gait files (`*.gait.xml`): which clips make up a gait, at what ground speed each plays, and
//! when their feet come down.
//!
//! ```xml
//! <gait name="humanoid" min-rate="0.3" max-rate="1.3">
//!   <clip file="idle.clip.xml"/>
//!   <clip file="walk.clip.xml" speed="1.07"/>
//!   <clip file="run.clip.xml" left-foot-down="0.36" right-foot-down="0"/>
//! </gait>
//! ```
//!
//! A clip's `speed` defaults to its ground speed (for imported clips, the speed they loop in
//! place at, as `crowd inspect` reports it); its footfalls, in clip-local seconds, default to
//! those found from its feet.

use std::path::Path;

use super::dom::{Document, Element};
use super::import::ImportOptions;
use super::{files, load_crowd_clips};
use crate::anim::clip::Clip;
use crate::anim::gait::{find_stance, find_sync_points, Gait, GaitError, SyncPoints};
use crate::anim::skeleton::Skeleton;
use crate::error::{short, Error, Result};

/// Default rates: a walk slows to 30% before it blends into standing (slower, a foot that
/// swings with part of its weight scrapes the ground), a run speeds up by 30%.
const DEFAULT_MIN_RATE: f32 = 0.3;
const DEFAULT_MAX_RATE: f32 = 1.3;

/// The most clips a gait may have: a handful cover every speed, and each costs a load.
const MAX_CLIPS: usize = 16;

/// A gait and the clips it plays, of one skeleton.
pub struct GaitSet {
    pub skeleton: Skeleton,
    pub clips: Vec<Clip>,
    pub gait: Gait,
}

/// A gait of clips named as `--clips` names them (shipped names or files), each at its ground
/// speed with the footfalls found from its feet, and the default rates.
pub fn of_clips<S: AsRef<str>>(names: &[S], options: &ImportOptions) -> Result<GaitSet> {
    let (skeleton, clips) = load_crowd_clips(names, options)?;
    let mut members = Vec::with_capacity(clips.len());
    for (i, clip) in clips.iter().enumerate() {
        let speed = travel_speed(clip);
        let sync = if speed > 0.0 && clip.looping() {
            let s = find_sync_points(&skeleton, clip).map_err(|why| {
                Error::Invalid(format!(
                    "no sync point found in clip '{}': {why}; name its footfalls in a gait file",
                    clip.name()
                ))
            })?;
            Some(s)
        } else {
            None
        };
        let stance = sync.map_or(0.0, |s| find_stance(&skeleton, clip, &s));
        members.push((i, speed, sync, stance));
    }
    let gait = Gait::new(&clips, members, DEFAULT_MIN_RATE, DEFAULT_MAX_RATE)
        .map_err(|e| Error::Invalid(e.to_string()))?;
    Ok(GaitSet {
        skeleton,
        clips,
        gait,
    })
}

/// The speed a clip covers by default: its ground speed, or 0 (in place) for a clip that
/// drifts slower than a moving clip may go.
fn travel_speed(clip: &Clip) -> f32 {
    let speed = clip.ground_speed();
    if speed < crate::anim::gait::MIN_MOVING_SPEED {
        0.0
    } else {
        speed
    }
}

pub fn load(path: &Path, options: &ImportOptions) -> Result<GaitSet> {
    parse(&super::read_text(path)?, path, options)
}

pub fn parse(text: &str, path: &Path, options: &ImportOptions) -> Result<GaitSet> {
    let doc = Document::parse(text, path)?;
    let root = &doc.root;
    if root.name != "gait" {
        return Err(doc.error(
            root.pos,
            format!("expected a <gait> file, found <{}>", short(&root.name)),
        ));
    }
    root.check_attrs(&doc, &["name", "min-rate", "max-rate"])?;
    let rate = |name: &str, default: f32| match root.attr(name) {
        Some(a) => a.f32(&doc),
        None => Ok(default),
    };
    let (min_rate, max_rate) = (
        rate("min-rate", DEFAULT_MIN_RATE)?,
        rate("max-rate", DEFAULT_MAX_RATE)?,
    );
    let mut elements: Vec<&Element> = Vec::new();
    for el in &root.children {
        if el.name != "clip" {
            return Err(doc.error(
                el.pos,
                format!(
                    "unknown element <{}> in <gait>; expected <clip>",
                    short(&el.name)
                ),
            ));
        }
        el.check_attrs(
            &doc,
            &["file", "speed", "left-foot-down", "right-foot-down"],
        )?;
        elements.push(el);
    }
    if elements.is_empty() {
        return Err(doc.error(
            root.pos,
            "the gait has no <clip>: add the clips it moves with",
        ));
    }
    if elements.len() > MAX_CLIPS {
        return Err(doc.error(
            elements[MAX_CLIPS].pos,
            format!("a gait has at most {MAX_CLIPS} clips"),
        ));
    }
    // Clip files are named relative to the gait file's folder, inside it.
    let mut names = Vec::with_capacity(elements.len());
    for el in &elements {
        let file = el.required(&doc, "file")?;
        let resolved = files::resolve(path, &file.value)
            .map_err(|why| doc.error(file.pos, format!("file: {why}")))?;
        names.push(resolved.to_string_lossy().into_owned());
    }
    let (skeleton, clips) = load_crowd_clips(&names, options).map_err(|e| match e {
        Error::Io { file, reason } => {
            let at = names
                .iter()
                .position(|n| Path::new(n) == file)
                .map_or(root.pos, |i| {
                    elements[i]
                        .required(&doc, "file")
                        .map_or(root.pos, |a| a.pos)
                });
            doc.error(
                at,
                format!(
                    "cannot read the clip {}: {reason}; fix the 'file' attribute",
                    file.display()
                ),
            )
        }
        other => other,
    })?;

    let mut members = Vec::with_capacity(elements.len());
    for (i, el) in elements.iter().enumerate() {
        let clip = &clips[i];
        let speed = match el.attr("speed") {
            Some(a) => {
                let v = a.f32(&doc)?;
                if !(0.0..=crate::anim::clip::MAX_GROUND_SPEED).contains(&v) {
                    return Err(doc.error(a.pos, format!("speed {v} must be from 0 to 100 m/s")));
                }
                v
            }
            None => travel_speed(clip),
        };
        let declared = match (el.attr("left-foot-down"), el.attr("right-foot-down")) {
            (Some(l), Some(r)) => {
                let at = |a: &super::dom::Attr| -> Result<f32> {
                    let t = a.f32(&doc)?;
                    if !(clip.key_times()[0]..=clip.duration()).contains(&t) {
                        return Err(doc.error(
                            a.pos,
                            format!(
                                "'{}' {t} s is outside the clip's {} s",
                                a.name,
                                clip.duration()
                            ),
                        ));
                    }
                    Ok(t)
                };
                Some(SyncPoints {
                    left_down: at(l)?,
                    right_down: at(r)?,
                })
            }
            (None, None) => None,
            (Some(a), None) | (None, Some(a)) => {
                return Err(doc.error(
                    a.pos,
                    "give both left-foot-down and right-foot-down, or neither to find them",
                ))
            }
        };
        let sync = match declared {
            Some(s) => Some(s),
            None if speed > 0.0 && clip.looping() => Some(
                find_sync_points(&skeleton, clip).map_err(|why| {
                    doc.error(
                        el.pos,
                        format!(
                            "no sync point found in clip '{}': {why}; declare left-foot-down and right-foot-down (seconds) on this <clip>",
                            clip.name()
                        ),
                    )
                })?,
            ),
            None => None,
        };
        let stance = sync.map_or(0.0, |s| find_stance(&skeleton, clip, &s));
        members.push((i, speed, sync, stance));
    }
    let gait = Gait::new(&clips, members, min_rate, max_rate).map_err(|e| {
        // Point at the clip the error names, the later one where it names two.
        let named = match &e {
            GaitError::SameSpeed { second: c, .. }
            | GaitError::NotCyclic { clip: c, .. }
            | GaitError::NoSync { clip: c, .. }
            | GaitError::BadSpeed { clip: c, .. } => clips.iter().position(|k| k.name() == c),
            _ => None,
        };
        let pos = match (&e, named) {
            (GaitError::Rates { min, .. }, _) => {
                let bad = if (crate::anim::gait::MIN_RATE..=1.0).contains(min) {
                    "max-rate"
                } else {
                    "min-rate"
                };
                root.attr(bad).map_or(root.pos, |a| a.pos)
            }
            (_, Some(i)) => elements[i].pos,
            _ => root.pos,
        };
        doc.error(pos, e.to_string())
    })?;
    Ok(GaitSet {
        skeleton,
        clips,
        gait,
    })
}
