//! BVH motion capture: HIERARCHY (ROOT, JOINT, End Site, OFFSET, CHANNELS of any count and
//! order) and MOTION (Frames, Frame Time, one line of channel values per frame).
//!
//! Euler channels compose in the order listed, `R = R1 * R2 * R3`, in degrees; position channels
//! add to the joint's OFFSET. Every frame becomes a key.

use std::collections::HashMap;
use std::path::Path;

use glam::{Quat, Vec3};

use super::bones::derive_bone_boxes;
use super::import::{ImportOptions, Similarity};
use crate::anim::clip::Clip;
use crate::anim::interp::Interpolation;
use crate::anim::sampling::rest_model;
use crate::anim::skeleton::{JointDesc, Skeleton};
use crate::anim::transform::Transform;
use crate::error::{short, Error, Result, TextIndex, TextPos};

/// JOINTs nested deeper than this are refused (real skeletons nest a few dozen deep).
pub const MAX_DEPTH: usize = 1000;

/// CMU's BVH files are in units of 1/0.45 inch (mocap.cs.cmu.edu FAQ).
pub const CMU_UNITS_TO_METRES: f32 = 0.056444;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ChannelKind {
    Position(usize),
    Rotation(usize),
}

struct BvhJoint {
    name: String,
    parent: Option<usize>,
    offset: Vec3,
    channels: Vec<ChannelKind>,
    end_site: Option<Vec3>,
    pos: TextPos,
}

/// Whitespace-separated words with their places; braces are words of their own.
struct Words<'a> {
    text: &'a str,
    index: TextIndex<'a>,
    at: usize,
    file: &'a Path,
}

impl<'a> Words<'a> {
    fn next(&mut self) -> Option<(&'a str, TextPos)> {
        let bytes = self.text.as_bytes();
        while self.at < bytes.len() && bytes[self.at].is_ascii_whitespace() {
            self.at += 1;
        }
        if self.at >= bytes.len() {
            return None;
        }
        let start = self.at;
        if bytes[start] == b'{' || bytes[start] == b'}' {
            self.at += 1;
        } else {
            while self.at < bytes.len()
                && !bytes[self.at].is_ascii_whitespace()
                && bytes[self.at] != b'{'
                && bytes[self.at] != b'}'
            {
                self.at += 1;
            }
        }
        Some((&self.text[start..self.at], self.index.pos(start)))
    }

    fn error(&self, pos: TextPos, message: impl Into<String>) -> Error {
        Error::at(self.file, pos, message)
    }

    fn end(&self) -> TextPos {
        self.index.end()
    }

    fn expect(&mut self, word: &str) -> Result<TextPos> {
        match self.next() {
            Some((w, pos)) if w == word => Ok(pos),
            Some((w, pos)) => {
                Err(self.error(pos, format!("expected '{word}', found {}", quoted_word(w))))
            }
            None => Err(self.error(
                self.end(),
                format!("the file ends where '{word}' was expected"),
            )),
        }
    }

    fn word(&mut self, what: &str) -> Result<(&'a str, TextPos)> {
        self.next().ok_or_else(|| {
            self.error(
                self.end(),
                format!("the file ends where {what} was expected"),
            )
        })
    }

    fn number(&mut self, what: &str) -> Result<f32> {
        let (w, pos) = self.word(what)?;
        parse_number(w).ok_or_else(|| {
            self.error(
                pos,
                format!("{what}: {} is not a finite number", quoted_word(w)),
            )
        })
    }
}

fn parse_number(w: &str) -> Option<f32> {
    w.parse::<f32>().ok().filter(|v| v.is_finite())
}

pub fn load(path: &Path, options: &ImportOptions) -> Result<(Skeleton, Clip)> {
    parse(&super::files::read_text(path)?, path, options)
}

pub fn parse(text: &str, file: &Path, options: &ImportOptions) -> Result<(Skeleton, Clip)> {
    let mut words = Words {
        text,
        index: TextIndex::new(text),
        at: 0,
        file,
    };
    words.expect("HIERARCHY")?;
    let mut joints: Vec<BvhJoint> = Vec::new();
    let root_pos = words.expect("ROOT")?;
    parse_hierarchy(&mut words, &mut joints, root_pos)?;
    match words.word("MOTION")? {
        ("MOTION", _) => {}
        ("ROOT", pos) => {
            return Err(words.error(pos, "a second ROOT: crowd reads one skeleton per file"))
        }
        (w, pos) => {
            return Err(words.error(
                pos,
                format!(
                    "expected 'MOTION' after the hierarchy, found {}",
                    quoted_word(w)
                ),
            ))
        }
    }
    words.expect("Frames:")?;
    let (frames_word, frames_pos) = words.word("the frame count")?;
    let frames: usize = frames_word.parse().map_err(|_| {
        words.error(
            frames_pos,
            format!("Frames: {} is not a whole number", quoted_word(frames_word)),
        )
    })?;
    words.expect("Frame")?;
    words.expect("Time:")?;
    let (dt_word, dt_pos) = words.word("the frame time")?;
    let frame_time = parse_number(dt_word).filter(|&d| d > 0.0).ok_or_else(|| {
        words.error(
            dt_pos,
            format!(
                "Frame Time: {} must be a positive number of seconds",
                quoted_word(dt_word)
            ),
        )
    })?;
    if frames == 0 {
        return Err(words.error(frames_pos, "Frames: 0: the clip needs at least one frame"));
    }

    // One line of values per frame, each as many as the hierarchy has channels.
    let channel_count: usize = joints.iter().map(|j| j.channels.len()).sum();
    let rest_of_text = &text[words.at..];
    let first_line = words.index.pos(words.at).line;
    // The declared count is not trusted for the allocation: a line holds at most half its
    // length in values.
    let mut values: Vec<f32> = Vec::with_capacity(
        frames
            .saturating_mul(channel_count)
            .min(rest_of_text.len() / 2),
    );
    let mut frame_lines = 0;
    for (i, line) in rest_of_text.lines().enumerate() {
        let line_no = first_line + i;
        if line.trim().is_empty() {
            continue;
        }
        frame_lines += 1;
        if frame_lines > frames {
            continue;
        }
        let mut count = 0;
        let mut col = 0;
        for w in line.split_whitespace() {
            col = line[col..].find(w).map_or(col, |c| c + col);
            let v = parse_number(w).ok_or_else(|| {
                Error::at(
                    file,
                    TextPos {
                        line: line_no,
                        col: col + 1,
                    },
                    format!("{} is not a finite number", quoted_word(w)),
                )
            })?;
            values.push(v);
            count += 1;
            col += w.len();
        }
        if count != channel_count {
            return Err(Error::at(
                file,
                TextPos { line: line_no, col: 1 },
                format!("frame {frame_lines} has {count} values; the hierarchy has {channel_count} channels"),
            ));
        }
    }
    if frame_lines != frames {
        return Err(words.error(
            frames_pos,
            format!("Frames: {frames}, but the file holds {frame_lines} lines of frame data"),
        ));
    }

    // The skeleton at rest, in file units, then scaled and turned upright.
    let descs: Vec<JointDesc> = joints
        .iter()
        .map(|j| JointDesc {
            name: j.name.clone(),
            parent: j.parent.map(|p| joints[p].name.clone()),
            rest: Transform::from_translation_rotation(j.offset, Quat::IDENTITY),
            bone: None,
        })
        .collect();
    let name = file
        .file_stem()
        .map_or_else(|| "bvh".into(), |s| s.to_string_lossy().into_owned());
    let unscaled = Skeleton::new(&name, descs.clone())
        .map_err(|e| words.error(joints[e.joint_index().unwrap_or(0)].pos, e.to_string()))?;
    let scale = options
        .scale
        .unwrap_or_else(|| guess_scale(&unscaled, options));
    let upright = Similarity {
        rotation: options.up_rotation(),
        scale: 1.0,
        translation: Vec3::ZERO,
    };
    // Every offset and position scales to metres; the root also turns the file's up axis to +Y.
    let scaled = |j: usize, t: Transform| {
        let t = Transform {
            translation: t.translation * scale,
            ..t
        };
        if joints[j].parent.is_none() {
            upright.apply(&t)
        } else {
            t
        }
    };
    let descs = descs
        .into_iter()
        .enumerate()
        .map(|(j, d)| JointDesc {
            rest: scaled(j, d.rest),
            ..d
        })
        .collect();
    let mut skeleton =
        Skeleton::new(&name, descs).map_err(|e| Error::in_file(file, e.to_string()))?;
    let file_index: HashMap<&str, usize> = joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.as_str(), i))
        .collect();
    let order: Vec<usize> = skeleton
        .joints()
        .iter()
        .map(|sj| file_index[sj.name.as_str()])
        .collect();
    let end_sites: Vec<Option<Vec3>> = order
        .iter()
        .map(|&j| joints[j].end_site.map(|e| e * scale))
        .collect();
    derive_bone_boxes(&mut skeleton, &end_sites)
        .map_err(|e| Error::in_file(file, e.to_string()))?;

    let keys = (0..frames)
        .map(|f| {
            let mut v = &values[f * channel_count..(f + 1) * channel_count];
            let mut file_pose = Vec::with_capacity(joints.len());
            for j in &joints {
                let (mine, rest) = v.split_at(j.channels.len());
                v = rest;
                let mut translation = j.offset;
                let mut rotation = Quat::IDENTITY;
                for (kind, &value) in j.channels.iter().zip(mine) {
                    match *kind {
                        ChannelKind::Position(axis) => translation[axis] += value,
                        ChannelKind::Rotation(axis) => {
                            rotation *= Quat::from_axis_angle(Vec3::AXES[axis], value.to_radians())
                        }
                    }
                }
                file_pose.push(Transform::from_translation_rotation(translation, rotation));
            }
            let pose = order.iter().map(|&j| scaled(j, file_pose[j])).collect();
            (f as f32 * frame_time, pose)
        })
        .collect();
    let modes = vec![Interpolation::Slerp; skeleton.len()];
    let clip = Clip::new(&name, &name, false, 0.0, modes, keys)
        .map_err(|e| Error::in_file(file, e.to_string()))?;
    clip.check_reach(&skeleton)
        .map_err(|e| Error::in_file(file, e.to_string()))?;
    Ok((skeleton, clip))
}

/// Metres per unit from the rest pose's height: centimetres above 100 units, CMU units above
/// 10, metres otherwise.
fn guess_scale(skeleton: &Skeleton, options: &ImportOptions) -> f32 {
    let up = options.up_rotation();
    let heights: Vec<f32> = rest_model(skeleton)
        .iter()
        .map(|m| (up * m.w_axis.truncate()).y)
        .collect();
    let height = heights.iter().fold(f32::MIN, |a, &b| a.max(b))
        - heights.iter().fold(f32::MAX, |a, &b| a.min(b));
    if height > 100.0 {
        0.01
    } else if height > 10.0 {
        CMU_UNITS_TO_METRES
    } else {
        1.0
    }
}

/// The joint tree from ROOT to its closing brace, read with a stack of open joints rather than
/// by recursion, so that nesting depth costs no call stack.
fn parse_hierarchy(words: &mut Words, joints: &mut Vec<BvhJoint>, root_pos: TextPos) -> Result<()> {
    let mut names: HashMap<String, usize> = HashMap::new();
    // Open joints, innermost last, each with whether its OFFSET was seen.
    let mut open: Vec<(usize, bool)> = Vec::new();
    open_joint(words, joints, &mut names, None, root_pos)?;
    open.push((0, false));
    while let Some(&(index, _)) = open.last() {
        let (w, at) = words.word("'}' closing the joint")?;
        match w {
            "OFFSET" => {
                let x = words.number("OFFSET")?;
                let y = words.number("OFFSET")?;
                let z = words.number("OFFSET")?;
                joints[index].offset = Vec3::new(x, y, z);
                open.last_mut().expect("a joint is open").1 = true;
            }
            "CHANNELS" => {
                let (n_word, n_pos) = words.word("the channel count")?;
                let n: usize = n_word
                    .parse()
                    .ok()
                    .filter(|&n| n <= 6)
                    .ok_or_else(|| words.error(n_pos, format!("CHANNELS: {} is not a whole number from 0 to 6", quoted_word(n_word))))?;
                for _ in 0..n {
                    let (c, c_pos) = words.word("a channel name")?;
                    let kind = match c {
                        "Xposition" => ChannelKind::Position(0),
                        "Yposition" => ChannelKind::Position(1),
                        "Zposition" => ChannelKind::Position(2),
                        "Xrotation" => ChannelKind::Rotation(0),
                        "Yrotation" => ChannelKind::Rotation(1),
                        "Zrotation" => ChannelKind::Rotation(2),
                        other => {
                            return Err(words.error(
                                c_pos,
                                format!("unknown channel {} (CHANNELS {n} lists {n} of Xposition .. Zrotation)", quoted_word(other)),
                            ))
                        }
                    };
                    joints[index].channels.push(kind);
                }
            }
            "JOINT" => {
                if open.len() == MAX_DEPTH {
                    return Err(words.error(
                        at,
                        format!("JOINTs nested more than {MAX_DEPTH} deep; is the file generated wrongly?"),
                    ));
                }
                let child = open_joint(words, joints, &mut names, Some(index), at)?;
                open.push((child, false));
            }
            "End" => {
                words.expect("Site")?;
                words.expect("{")?;
                words.expect("OFFSET")?;
                let x = words.number("OFFSET")?;
                let y = words.number("OFFSET")?;
                let z = words.number("OFFSET")?;
                words.expect("}")?;
                joints[index].end_site = Some(Vec3::new(x, y, z));
            }
            "}" => {
                let (_, seen_offset) = open.pop().expect("a joint is open");
                if !seen_offset {
                    return Err(words.error(
                        joints[index].pos,
                        format!("joint '{}' has no OFFSET", joints[index].name),
                    ));
                }
            }
            other => {
                return Err(words.error(
                    at,
                    format!(
                        "unexpected {} in joint '{}'; expected OFFSET, CHANNELS, JOINT, End Site or '}}'",
                        quoted_word(other),
                        joints[index].name
                    ),
                ))
            }
        }
    }
    Ok(())
}

/// Reads a joint's name and opening brace and adds the joint; returns its index.
fn open_joint(
    words: &mut Words,
    joints: &mut Vec<BvhJoint>,
    names: &mut HashMap<String, usize>,
    parent: Option<usize>,
    pos: TextPos,
) -> Result<usize> {
    let (name, name_pos) = words.word("a joint name")?;
    if name == "{" {
        return Err(words.error(name_pos, "the joint has no name"));
    }
    if let Some(line) = names.get(name) {
        return Err(words.error(
            name_pos,
            format!(
                "joint name {} is used twice (first at line {line}); rename one",
                quoted_word(name)
            ),
        ));
    }
    names.insert(name.to_string(), name_pos.line);
    words.expect("{")?;
    joints.push(BvhJoint {
        name: name.to_string(),
        parent,
        offset: Vec3::ZERO,
        channels: Vec::new(),
        end_site: None,
        pos,
    });
    Ok(joints.len() - 1)
}

/// A word of the file in quotes for a message, cut short if long.
fn quoted_word(w: &str) -> String {
    format!("'{}'", short(w))
}
