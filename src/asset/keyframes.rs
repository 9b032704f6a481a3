//! The keyframe XML format: skeleton files and clip files (see docs/keyframes.md).

use std::path::{Path, PathBuf};

use glam::{Quat, Vec3};

use super::dom::{Attr, Document, Element};
use super::files;
use crate::anim::clip::{self, Clip, ClipError, MAX_GROUND_SPEED};
use crate::anim::interp::Interpolation;
use crate::anim::skeleton::{BoneBox, JointDesc, Skeleton, SkeletonError};
use crate::anim::transform::Transform;
use crate::error::{quoted, short, Error, Result};

/// An Euler order: the axes in the order their rotations are composed, `q = q1 * q2 * q3`
/// (intrinsic rotations: about the first axis, then the turned second, then the turned third).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct EulerOrder([usize; 3]);

impl EulerOrder {
    const XYZ: EulerOrder = EulerOrder([0, 1, 2]);

    pub fn parse(s: &str) -> Option<EulerOrder> {
        let axes: Vec<usize> = s
            .chars()
            .map(|c| "xyz".find(c.to_ascii_lowercase()))
            .collect::<Option<_>>()?;
        match axes[..] {
            [a, b, c] if a != b && b != c && a != c => Some(EulerOrder([a, b, c])),
            _ => None,
        }
    }

    /// The rotation for angles in degrees about x, y and z.
    pub fn rotation(self, degrees: [f32; 3]) -> Quat {
        let axis = [Vec3::X, Vec3::Y, Vec3::Z];
        self.0.iter().fold(Quat::IDENTITY, |q, &a| {
            q * Quat::from_axis_angle(axis[a], degrees[a].to_radians())
        })
    }
}

/// What the first element of a keyframe file says it is.
pub enum KeyframeFile {
    Skeleton(Skeleton),
    Clip(ClipDocument),
}

/// Reads either kind of keyframe file.
pub fn parse(text: &str, file: &Path) -> Result<KeyframeFile> {
    let doc = Document::parse(text, file)?;
    match doc.root.name.as_str() {
        "skeleton" => Ok(KeyframeFile::Skeleton(skeleton_from(&doc)?)),
        "clip" => Ok(KeyframeFile::Clip(ClipDocument { doc })),
        other => Err(doc.error(
            doc.root.pos,
            format!(
                "<{}> is neither a <skeleton> nor a <clip> file",
                short(other)
            ),
        )),
    }
}

pub fn parse_skeleton(text: &str, file: &Path) -> Result<Skeleton> {
    let doc = Document::parse(text, file)?;
    expect_root(&doc, "skeleton")?;
    skeleton_from(&doc)
}

pub fn parse_clip(text: &str, file: &Path) -> Result<ClipDocument> {
    let doc = Document::parse(text, file)?;
    expect_root(&doc, "clip")?;
    Ok(ClipDocument { doc })
}

fn expect_root(doc: &Document, name: &str) -> Result<()> {
    if doc.root.name == name {
        Ok(())
    } else {
        Err(doc.error(
            doc.root.pos,
            format!(
                "expected a <{name}> file, found <{}>",
                short(&doc.root.name)
            ),
        ))
    }
}

fn skeleton_from(doc: &Document) -> Result<Skeleton> {
    let root = &doc.root;
    root.check_attrs(doc, &["name", "units", "up"])?;
    for (attr, expected) in [("units", "m"), ("up", "y")] {
        if let Some(a) = root.attr(attr) {
            if a.value != expected {
                return Err(doc.error(
                    a.pos,
                    format!("{attr}=\"{}\" is not supported; skeleton files are in {attr} \"{expected}\"", a.value),
                ));
            }
        }
    }
    let name = root.attr("name").map_or("skeleton", |a| a.value.as_str());
    let mut descs = Vec::new();
    let mut positions = Vec::new();
    for el in &root.children {
        if el.name != "joint" {
            return Err(unknown_element(doc, el, "<skeleton>", &["joint"]));
        }
        el.check_attrs(doc, &["name", "parent", "offset"])?;
        let joint_name = el.required(doc, "name")?.value.clone();
        let offset = match el.attr("offset") {
            Some(a) => Vec3::from(a.floats::<3>(doc)?),
            None => Vec3::ZERO,
        };
        let mut rotation = Quat::IDENTITY;
        let mut bone = None;
        for child in &el.children {
            match child.name.as_str() {
                "bone" => {
                    child.check_attrs(doc, &["center", "size"])?;
                    let size = Vec3::from(child.required(doc, "size")?.floats::<3>(doc)?);
                    if size.min_element() <= 0.0 {
                        return Err(
                            doc.error(child.pos, "bone size must be positive along every axis")
                        );
                    }
                    let center = match child.attr("center") {
                        Some(a) => Vec3::from(a.floats::<3>(doc)?),
                        None => Vec3::ZERO,
                    };
                    bone = Some(BoneBox {
                        center,
                        size,
                        rotation: Quat::IDENTITY,
                    });
                }
                "rest" => {
                    child.check_attrs(doc, &["x", "y", "z", "order", "quat"])?;
                    rotation = rotation_from(doc, child, EulerOrder::XYZ)?;
                }
                _ => return Err(unknown_element(doc, child, "<joint>", &["bone", "rest"])),
            }
        }
        descs.push(JointDesc {
            name: joint_name,
            parent: el.attr("parent").map(|a| a.value.clone()),
            rest: Transform::from_translation_rotation(offset, rotation),
            bone,
        });
        positions.push(el.pos);
    }
    Skeleton::new(name, descs).map_err(|e| skeleton_error(doc, &positions, e))
}

fn skeleton_error(doc: &Document, positions: &[crate::error::TextPos], e: SkeletonError) -> Error {
    let hint = match &e {
        SkeletonError::MissingParent { .. } => ": fix the parent's name or add that joint",
        SkeletonError::Cycle { .. } => ": change the parent of one of these joints",
        SkeletonError::NoRoot => ": one joint must have no parent",
        SkeletonError::DuplicateName { .. } => ": rename one of them",
        _ => "",
    };
    match e.joint_index() {
        Some(i) => doc.error(positions[i], format!("{e}{hint}")),
        None => Error::in_file(&doc.file, format!("{e}{hint}")),
    }
}

fn unknown_element(doc: &Document, el: &Element, inside: &str, known: &[&str]) -> Error {
    doc.error(
        el.pos,
        format!(
            "unknown element <{}> in {inside}; expected {}",
            short(&el.name),
            known
                .iter()
                .map(|k| format!("<{k}>"))
                .collect::<Vec<_>>()
                .join(" or ")
        ),
    )
}

/// A rotation given as `x`, `y`, `z` angles in degrees (with an optional `order`) or as
/// `quat="x y z w"`.
fn rotation_from(doc: &Document, el: &Element, default_order: EulerOrder) -> Result<Quat> {
    if let Some(q) = el.attr("quat") {
        if let Some(a) = ["x", "y", "z", "order"].iter().find_map(|n| el.attr(n)) {
            return Err(doc.error(a.pos, "give either angles or 'quat', not both"));
        }
        let [x, y, z, w] = q.floats::<4>(doc)?;
        let quat = Quat::from_xyzw(x, y, z, w);
        let len = quat.length();
        if len < 1e-6 {
            return Err(doc.error(
                q.pos,
                "the quaternion has zero length; give a rotation such as \"0 0 0 1\"",
            ));
        }
        return Ok(quat / len);
    }
    let order = match el.attr("order") {
        Some(a) => parse_order(doc, a)?,
        None => default_order,
    };
    let mut degrees = [0.0; 3];
    for (i, axis) in ["x", "y", "z"].iter().enumerate() {
        if let Some(a) = el.attr(axis) {
            degrees[i] = a.f32(doc)?;
        }
    }
    Ok(order.rotation(degrees))
}

fn parse_order(doc: &Document, a: &Attr) -> Result<EulerOrder> {
    EulerOrder::parse(&a.value).ok_or_else(|| {
        doc.error(
            a.pos,
            format!(
                "unknown Euler order {}; use three different axes such as xyz or zxy",
                quoted(&a.value)
            ),
        )
    })
}

fn parse_interpolation(doc: &Document, a: &Attr) -> Result<Interpolation> {
    Interpolation::from_name(&a.value).ok_or_else(|| {
        doc.error(
            a.pos,
            format!(
                "unknown interpolation {}; use slerp, nlerp or step",
                quoted(&a.value)
            ),
        )
    })
}

/// A parsed clip file that still needs its skeleton to become a [`Clip`].
pub struct ClipDocument {
    doc: Document,
}

impl ClipDocument {
    pub fn file(&self) -> &Path {
        &self.doc.file
    }

    /// The skeleton file named by the clip, relative to the clip's own folder (see
    /// [`files::resolve`] for what is refused).
    pub fn skeleton_path(&self) -> Result<PathBuf> {
        let a = self.doc.root.required(&self.doc, "skeleton")?;
        files::resolve(&self.doc.file, &a.value).map_err(|why| {
            self.doc
                .error(a.pos, format!("skeleton: {why}; or pass --skeleton FILE"))
        })
    }

    /// Where the `skeleton` attribute is, to report a missing skeleton file.
    pub fn skeleton_error(&self, message: impl Into<String>) -> Error {
        let pos = self
            .doc
            .root
            .attr("skeleton")
            .map_or(self.doc.root.pos, |a| a.pos);
        self.doc.error(pos, message)
    }

    pub fn build(&self, skeleton: &Skeleton) -> Result<Clip> {
        let doc = &self.doc;
        let root = &doc.root;
        root.check_attrs(
            doc,
            &[
                "name",
                "skeleton",
                "loop",
                "ground-speed",
                "interpolation",
                "order",
            ],
        )?;
        let name = root.attr("name").map_or_else(
            || {
                let stem = doc
                    .file
                    .file_stem()
                    .and_then(|s| s.to_str())
                    .unwrap_or("clip");
                stem.trim_end_matches(".clip").to_string()
            },
            |a| a.value.clone(),
        );
        let looping = match root.attr("loop") {
            Some(a) => a.bool(doc)?,
            None => false,
        };
        let ground_speed = match root.attr("ground-speed") {
            Some(a) => {
                let v = a.f32(doc)?;
                if !(0.0..=MAX_GROUND_SPEED).contains(&v) {
                    return Err(doc.error(
                        a.pos,
                        format!("ground-speed {v} must be from 0 to {MAX_GROUND_SPEED} m/s"),
                    ));
                }
                v
            }
            None => 0.0,
        };
        let clip_mode = match root.attr("interpolation") {
            Some(a) => parse_interpolation(doc, a)?,
            None => Interpolation::Slerp,
        };
        let order = match root.attr("order") {
            Some(a) => parse_order(doc, a)?,
            None => EulerOrder::XYZ,
        };
        let by_name: std::collections::HashMap<&str, usize> = skeleton
            .joints()
            .iter()
            .enumerate()
            .map(|(i, j)| (j.name.as_str(), i))
            .collect();
        let find_joint = |a: &Attr| {
            by_name.get(a.value.as_str()).copied().ok_or_else(|| {
                let shown: Vec<&str> = skeleton
                    .joints()
                    .iter()
                    .take(24)
                    .map(|j| j.name.as_str())
                    .collect();
                doc.error(
                    a.pos,
                    format!(
                        "unknown joint '{}': skeleton '{}' has {}{}",
                        short(&a.value),
                        skeleton.name(),
                        shown.join(", "),
                        if skeleton.len() > shown.len() {
                            format!(" and {} more", skeleton.len() - shown.len())
                        } else {
                            String::new()
                        }
                    ),
                )
            })
        };

        let mut interpolation = vec![clip_mode; skeleton.len()];
        let mut key_elements = Vec::new();
        for el in &root.children {
            match el.name.as_str() {
                "joint" => {
                    el.check_attrs(doc, &["name", "interpolation"])?;
                    let j = find_joint(el.required(doc, "name")?)?;
                    interpolation[j] =
                        parse_interpolation(doc, el.required(doc, "interpolation")?)?;
                }
                "key" => key_elements.push(el),
                _ => return Err(unknown_element(doc, el, "<clip>", &["joint", "key"])),
            }
        }
        if key_elements.is_empty() {
            return Err(doc.error(root.pos, "the clip has no <key>: add at least one"));
        }

        clip::check_size(key_elements.len(), skeleton.len())
            .map_err(|e| doc.error(root.pos, e.to_string()))?;
        let rest = skeleton.rest_pose();
        let mut keys = Vec::with_capacity(key_elements.len());
        let mut time = 0.0f32;
        for (k, el) in key_elements.iter().enumerate() {
            el.check_attrs(doc, &["duration"])?;
            let last = k + 1 == key_elements.len();
            let mut pose = rest.clone();
            let mut mentioned = vec![false; skeleton.len()];
            for child in &el.children {
                let kind = child.name.as_str();
                if kind != "rotate" && kind != "translate" {
                    return Err(unknown_element(
                        doc,
                        child,
                        "<key>",
                        &["rotate", "translate"],
                    ));
                }
                let joint_attr = child.required(doc, "joint")?;
                let j = find_joint(joint_attr)?;
                if kind == "rotate" {
                    child.check_attrs(doc, &["joint", "x", "y", "z", "order", "quat"])?;
                    if std::mem::replace(&mut mentioned[j], true) {
                        return Err(doc.error(
                            child.pos,
                            format!(
                                "joint '{}' is rotated twice in key {}",
                                short(&joint_attr.value),
                                k + 1
                            ),
                        ));
                    }
                    pose[j].rotation = rest[j].rotation * rotation_from(doc, child, order)?;
                } else {
                    child.check_attrs(doc, &["joint", "offset"])?;
                    let offset = Vec3::from(child.required(doc, "offset")?.floats::<3>(doc)?);
                    pose[j].translation = rest[j].translation + offset;
                }
            }
            keys.push((time, pose));
            match (el.attr("duration"), last) {
                (Some(a), false) => {
                    let d = a.f32(doc)?;
                    if d <= 0.0 {
                        return Err(doc.error(a.pos, format!("duration {d} must be more than 0 seconds")));
                    }
                    time += d;
                }
                (None, false) => {
                    return Err(doc.error(el.pos, format!("key {} needs a duration (seconds to the next key)", k + 1)))
                }
                (Some(a), true) => {
                    return Err(doc.error(
                        a.pos,
                        "the last key ends the clip and has no duration; to close a loop, repeat the first key at the end",
                    ))
                }
                (None, true) => {}
            }
        }

        let clip = Clip::new(name, skeleton.name(), looping, ground_speed, interpolation, keys)
            .map_err(|e| match e {
                ClipError::LoopNeedsTwoKeys => doc.error(
                    root.pos,
                    "a looping clip needs at least two keys; repeat the first key at the end to close the cycle",
                ),
                other => Error::in_file(&doc.file, other.to_string()),
            })?;
        clip.check_reach(skeleton)
            .map_err(|e| Error::in_file(&doc.file, e.to_string()))?;
        Ok(clip)
    }
}
