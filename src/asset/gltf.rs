//! glTF 2.0 (`.glb`, `.gltf`): the first skin's joints as the skeleton, one animation as the clip.
//!
//! - Nodes above the skeleton's root are folded into the root (they must be rotations, uniform
//!   scales and translations), so each joint's model matrix is its node's world matrix in the
//!   scene, as a glTF viewer computes it.
//! - Channels have key times of their own; the clip's timeline is their union, and every channel
//!   is evaluated at every time of it. For LINEAR (lerp, slerp) and STEP that leaves the curves
//!   exactly as they were. CUBICSPLINE channels are sampled 8 times per key interval.
//! - Before a channel's first key its first key holds, after its last key its last key.

use std::collections::HashMap;
use std::path::Path;

use glam::{Mat4, Quat, Vec3, Vec4};
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::animation::{Interpolation as GltfInterpolation, Property};
use gltf::json::validation::Checked;
use gltf::json::Root;

use super::bones::derive_bone_boxes;
use super::files;
use super::gltf_data::{Data, Expect};
use super::import::{ImportOptions, Similarity};
use crate::anim::clip::{self, Clip};
use crate::anim::interp::{slerp, Interpolation};
use crate::anim::skeleton::{JointDesc, Skeleton};
use crate::anim::transform::Transform;
use crate::error::{short, Error, Result};

/// Channels times key times that an import may evaluate: a bound on its time.
const MAX_CHANNEL_SAMPLES: usize = 1 << 26;

/// Samples per key interval of a CUBICSPLINE channel.
const CUBIC_SAMPLES: usize = 8;

/// Key times: scalar floats. Translations and scales: float vectors. Rotations: float or
/// normalised integer quaternions (glTF 2.0, section 3.11).
const TIMES: Expect = Expect::floats(Type::Scalar);
const VECTORS: Expect = Expect::floats(Type::Vec3);
const ROTATIONS: Expect = Expect {
    ty: Type::Vec4,
    normalized_ints: &[
        ComponentType::I8,
        ComponentType::U8,
        ComponentType::I16,
        ComponentType::U16,
    ],
    plain_ints: &[],
};

pub fn load(path: &Path, options: &ImportOptions) -> Result<(Skeleton, Clip)> {
    parse(&files::read_bytes(path)?, path, options)
}

/// Reads a `.glb` or `.gltf` file's bytes; `path` places the buffer files it names and names
/// the file in messages.
pub fn parse(bytes: &[u8], path: &Path, options: &ImportOptions) -> Result<(Skeleton, Clip)> {
    let fail = |message: String| Error::in_file(path, message);
    // The crate's own validation indexes arrays unchecked (a mesh attribute naming a missing
    // accessor panics there); every index crowd follows is checked below instead.
    let gltf = gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| {
        fail(format!(
            "not a readable glTF 2.0 file ({e}); is it truncated or of another format?"
        ))
    })?;
    let root = gltf.document.as_json();
    let data = Data::load(path, root, gltf.blob.as_deref()).map_err(fail)?;
    import(path, root, &data, options).map_err(fail)
}

fn import(
    path: &Path,
    root: &Root,
    data: &Data,
    options: &ImportOptions,
) -> std::result::Result<(Skeleton, Clip), String> {
    let skin = root
        .skins
        .first()
        .ok_or("the file has no skin: crowd animates skinned skeletons")?;
    let node_count = root.nodes.len();
    let names = node_names(root);
    let parent = node_parents(root, &names)?;
    let mut joints: Vec<usize> = Vec::with_capacity(skin.joints.len());
    let mut is_joint = vec![false; node_count];
    for j in &skin.joints {
        let j = j.value();
        if j >= node_count {
            return Err(format!(
                "skin 0 names node {j} as a joint; the file has {node_count} nodes"
            ));
        }
        if std::mem::replace(&mut is_joint[j], true) {
            return Err(format!(
                "skin 0 lists node '{}' twice among its joints",
                names[j]
            ));
        }
        joints.push(j);
    }
    if joints.is_empty() {
        return Err("skin 0 has no joints; a skin needs at least one".into());
    }
    let roots: Vec<usize> = joints
        .iter()
        .copied()
        .filter(|&j| parent[j].is_none_or(|p| !is_joint[p]))
        .collect();
    let [skeleton_root] = roots[..] else {
        let shown: Vec<&str> = roots.iter().take(8).map(|&r| names[r].as_str()).collect();
        return Err(format!(
            "the skin's joints have {} roots ({}{}); crowd needs one",
            roots.len(),
            shown.join(", "),
            if roots.len() > shown.len() {
                ", ..."
            } else {
                ""
            }
        ));
    };

    // Nodes above the root, then the import's up axis, fold into the root. The import's unit
    // scale applies to every translation, so that joint orientations stay orthonormal. The
    // parents were checked to form no cycle, so the climb ends.
    let mut above = Mat4::IDENTITY;
    let mut at = parent[skeleton_root];
    while let Some(p) = at {
        above = node_transform(root, p, &names)?.to_mat4() * above;
        at = parent[p];
    }
    let unit = options.scale.unwrap_or(1.0);
    let base = Similarity::from_mat4(Mat4::from_quat(options.up_rotation()) * above)
        .filter(|s| s.scale.is_finite() && s.translation.is_finite())
        .ok_or_else(|| {
            format!(
                "the nodes above the skeleton root '{}' shear, scale unevenly or hold numbers too large, which crowd cannot fold into the root",
                names[skeleton_root]
            )
        })?;
    // A node's own transform, in file units, to the joint's local transform in the clip.
    let to_joint = |node: usize, t: Transform| {
        let t = if node == skeleton_root {
            base.apply(&t)
        } else {
            t
        };
        Transform {
            translation: t.translation * unit,
            ..t
        }
    };

    let mut descs = Vec::with_capacity(joints.len());
    let mut file_rest_of = HashMap::with_capacity(joints.len());
    for &j in &joints {
        let rest = node_transform(root, j, &names)?;
        file_rest_of.insert(j, rest);
        descs.push(JointDesc {
            name: names[j].clone(),
            parent: (j != skeleton_root)
                .then(|| names[parent[j].expect("a non-root joint has a parent")].clone()),
            rest: to_joint(j, rest),
            bone: None,
        });
    }
    let skeleton_name = skin
        .name
        .as_deref()
        .filter(|n| !n.is_empty())
        .map_or_else(|| file_stem(path), str::to_string);
    let mut skeleton = Skeleton::new(skeleton_name, descs).map_err(|e| e.to_string())?;
    derive_bone_boxes(&mut skeleton, &[]).map_err(|e| e.to_string())?;
    // Skeleton index of each joint node.
    let index_of: HashMap<usize, usize> = joints
        .iter()
        .map(|&j| {
            let index = skeleton
                .find(&names[j])
                .expect("every joint is in the skeleton");
            (j, index)
        })
        .collect();

    let (animation_index, animation) = pick_animation(root, options.animation.as_deref())?;
    let animation_name = animation
        .name
        .as_deref()
        .filter(|n| !n.is_empty())
        .map_or_else(|| format!("animation_{animation_index}"), str::to_string);
    let mut channels: Vec<(usize, Channel)> = Vec::new();
    for (c, channel) in animation.channels.iter().enumerate() {
        // Channels are numbered from 1 for people.
        let number = c + 1;
        let node = channel.target.node.value();
        if node >= node_count {
            return Err(format!(
                "animation '{animation_name}' channel {number} targets node {node}; the file has {node_count} nodes"
            ));
        }
        let what = format!(
            "animation '{animation_name}' channel {number} (node '{}')",
            names[node]
        );
        let Some(&joint) = index_of.get(&node) else {
            return Err(format!(
                "{what} targets a node that is not a joint of the skin"
            ));
        };
        let property = match channel.target.path {
            Checked::Valid(p) => p,
            Checked::Invalid => {
                return Err(format!(
                    "{what}: its target path is not one of translation, rotation, scale, weights"
                ))
            }
        };
        let sampler = animation
            .samplers
            .get(channel.sampler.value())
            .ok_or_else(|| {
                format!(
                    "{what} uses sampler {}, which the animation does not have",
                    channel.sampler.value()
                )
            })?;
        let mode = match sampler.interpolation {
            Checked::Valid(m) => m,
            Checked::Invalid => {
                return Err(format!(
                    "{what}: its interpolation is not LINEAR, STEP or CUBICSPLINE"
                ))
            }
        };
        let expect = match property {
            Property::Translation | Property::Scale => VECTORS,
            Property::Rotation => ROTATIONS,
            // Morph target weights do not move joints.
            Property::MorphTargetWeights => continue,
        };
        let times = data
            .read(sampler.input.value(), TIMES)
            .map_err(|why| format!("{what}: key times: {why}"))?;
        let flat = data
            .read(sampler.output.value(), expect)
            .map_err(|why| format!("{what}: values: {why}"))?;
        let values: Vec<Vec4> = match expect.ty {
            Type::Vec3 => flat
                .chunks_exact(3)
                .map(|v| Vec3::from_slice(v).extend(0.0))
                .collect(),
            _ => flat.chunks_exact(4).map(Vec4::from_slice).collect(),
        };
        let ch =
            Channel::new(property, mode, times, values).map_err(|why| format!("{what}: {why}"))?;
        channels.push((joint, ch));
    }
    if channels.is_empty() {
        return Err(format!("animation '{animation_name}' moves no joint"));
    }

    let mut times: Vec<f32> = channels.iter().flat_map(|(_, c)| c.timeline()).collect();
    times.sort_by(f32::total_cmp);
    times.dedup();
    clip::check_size(times.len(), skeleton.len())
        .map_err(|e| format!("animation '{animation_name}': {e}"))?;
    // Every channel is evaluated at every time of the merged timeline.
    if times.len().saturating_mul(channels.len()) > MAX_CHANNEL_SAMPLES {
        return Err(format!(
            "animation '{animation_name}' has {} channels over {} key times, more than the {MAX_CHANNEL_SAMPLES} channel samples crowd evaluates; resample it",
            channels.len(),
            times.len()
        ));
    }
    // Channels act on the nodes' own transforms, in file units, before the root is folded.
    let mut node_of = vec![0; skeleton.len()];
    for (&node, &i) in &index_of {
        node_of[i] = node;
    }
    let file_rest: Vec<Transform> = node_of.iter().map(|n| file_rest_of[n]).collect();
    let keys = times
        .iter()
        .map(|&t| {
            let mut pose = file_rest.clone();
            for (joint, ch) in &channels {
                ch.apply(t, &mut pose[*joint]);
            }
            let pose = pose
                .iter()
                .zip(&node_of)
                .map(|(p, &n)| to_joint(n, *p))
                .collect();
            (t, pose)
        })
        .collect();

    // A joint whose every channel is STEP steps; the rest interpolate (LINEAR and the dense
    // samples of CUBICSPLINE).
    let modes = (0..skeleton.len())
        .map(|j| {
            let mut mine = channels
                .iter()
                .filter(|(k, _)| *k == j)
                .map(|(_, c)| c.mode)
                .peekable();
            let has_channels = mine.peek().is_some();
            if has_channels && mine.all(|m| m == GltfInterpolation::Step) {
                Interpolation::Step
            } else {
                Interpolation::Slerp
            }
        })
        .collect();
    let clip = Clip::new(animation_name, skeleton.name(), false, 0.0, modes, keys)
        .map_err(|e| e.to_string())?;
    clip.check_reach(&skeleton).map_err(|e| e.to_string())?;
    Ok((skeleton, clip))
}

fn file_stem(path: &Path) -> String {
    path.file_stem()
        .map_or_else(|| "gltf".into(), |s| s.to_string_lossy().into_owned())
}

/// Each node's parent, checking that children exist, that no node has two parents and that
/// the parents form no cycle (glTF nodes must form disjoint trees).
fn node_parents(root: &Root, names: &[String]) -> std::result::Result<Vec<Option<usize>>, String> {
    let count = root.nodes.len();
    let mut parent = vec![None; count];
    for (p, node) in root.nodes.iter().enumerate() {
        for child in node.children.iter().flatten() {
            let c = child.value();
            if c >= count {
                return Err(format!(
                    "node '{}' names child {c}; the file has {count} nodes",
                    names[p]
                ));
            }
            if c == p {
                return Err(format!("node '{}' lists itself as its own child", names[p]));
            }
            if let Some(other) = parent[c].replace(p) {
                return Err(format!(
                    "node '{}' is a child of both '{}' and '{}'; glTF nodes have one parent",
                    names[c], names[other], names[p]
                ));
            }
        }
    }
    // With one parent each, a climb that lasts more steps than there are nodes is a cycle.
    let mut depth_known = vec![false; count];
    for start in 0..count {
        let mut path = Vec::new();
        let mut at = Some(start);
        while let Some(n) = at {
            if depth_known[n] {
                break;
            }
            if path.len() > count {
                return Err(format!(
                    "node '{}' is its own ancestor: the node hierarchy has a cycle",
                    names[n]
                ));
            }
            path.push(n);
            at = parent[n];
        }
        for n in path {
            depth_known[n] = true;
        }
    }
    Ok(parent)
}

/// A node's transform, from its matrix or its translation, rotation and scale.
fn node_transform(
    root: &Root,
    index: usize,
    names: &[String],
) -> std::result::Result<Transform, String> {
    let node = &root.nodes[index];
    let t = match node.matrix {
        Some(m) => {
            let (scale, rotation, translation) =
                Mat4::from_cols_array(&m).to_scale_rotation_translation();
            Transform {
                translation,
                rotation: rotation.normalize(),
                scale,
            }
        }
        None => Transform {
            translation: Vec3::from(node.translation.unwrap_or([0.0; 3])),
            rotation: Quat::from_array(node.rotation.map_or([0.0, 0.0, 0.0, 1.0], |r| r.0))
                .normalize(),
            scale: Vec3::from(node.scale.unwrap_or([1.0; 3])),
        },
    };
    if !(t.translation.is_finite() && t.rotation.is_finite() && t.scale.is_finite()) {
        return Err(format!(
            "node '{}' has a transform that is not finite (a zero-length rotation, a singular matrix or a number out of range)",
            names[index]
        ));
    }
    Ok(t)
}

/// Node names, or `node_<index>` where a name is empty or used by more than one node. Long
/// names are shortened for messages.
fn node_names(root: &Root) -> Vec<String> {
    let mut count: HashMap<&str, usize> = HashMap::new();
    for n in &root.nodes {
        *count.entry(n.name.as_deref().unwrap_or("")).or_default() += 1;
    }
    root.nodes
        .iter()
        .enumerate()
        .map(|(i, n)| match n.name.as_deref() {
            Some(name) if !name.is_empty() && count[name] == 1 && name.len() <= 200 => {
                name.to_string()
            }
            _ => format!("node_{i}"),
        })
        .collect()
}

/// By name, else by index; the first animation when none is asked for.
fn pick_animation<'a>(
    root: &'a Root,
    wanted: Option<&str>,
) -> std::result::Result<(usize, &'a gltf::json::Animation), String> {
    let list = || {
        let shown: Vec<String> = root
            .animations
            .iter()
            .enumerate()
            .take(20)
            .map(|(i, a)| format!("{i} ({})", a.name.as_deref().unwrap_or("unnamed")))
            .collect();
        shown.join(", ")
    };
    let animations = || root.animations.iter().enumerate();
    match wanted {
        None => animations()
            .next()
            .ok_or_else(|| "the file has no animation".to_string()),
        Some(w) => animations()
            .find(|(_, a)| a.name.as_deref() == Some(w))
            .or_else(|| w.parse::<usize>().ok().and_then(|i| animations().nth(i)))
            .ok_or_else(|| format!("no animation '{}'; the file has: {}", short(w), list())),
    }
}

/// One animation channel: key times and values (with in- and out-tangents for CUBICSPLINE).
struct Channel {
    property: Property,
    mode: GltfInterpolation,
    times: Vec<f32>,
    values: Vec<Vec4>,
}

impl Channel {
    fn new(
        property: Property,
        mode: GltfInterpolation,
        times: Vec<f32>,
        values: Vec<Vec4>,
    ) -> std::result::Result<Channel, String> {
        if times.is_empty() {
            return Err("it has no keys".into());
        }
        if let Some(t) = times.iter().find(|t| !t.is_finite()) {
            return Err(format!("key time {t} is not a finite number"));
        }
        if let Some(w) = times.windows(2).find(|w| w[1] < w[0]) {
            return Err(format!("key times go backwards ({} after {})", w[1], w[0]));
        }
        let per_key = if mode == GltfInterpolation::CubicSpline {
            3
        } else {
            1
        };
        if values.len() != times.len() * per_key {
            return Err(format!("{} values for {} keys", values.len(), times.len()));
        }
        if values.iter().any(|v| !v.is_finite()) {
            return Err("a value is not a finite number".into());
        }
        Ok(Channel {
            property,
            mode,
            times,
            values,
        })
    }

    /// The times this channel needs on the clip's timeline.
    fn timeline(&self) -> Vec<f32> {
        if self.mode != GltfInterpolation::CubicSpline {
            return self.times.clone();
        }
        let mut out = vec![self.times[0]];
        for w in self.times.windows(2) {
            out.extend(
                (1..=CUBIC_SAMPLES).map(|s| w[0] + (w[1] - w[0]) * s as f32 / CUBIC_SAMPLES as f32),
            );
        }
        out
    }

    fn value(&self, k: usize) -> Vec4 {
        match self.mode {
            GltfInterpolation::CubicSpline => self.values[3 * k + 1],
            _ => self.values[k],
        }
    }

    /// The channel's value at time `t`, as the glTF spec defines its interpolation.
    fn sample(&self, t: f32) -> Vec4 {
        let last = self.times.len() - 1;
        if t <= self.times[0] {
            return self.value(0);
        }
        if t >= self.times[last] {
            return self.value(last);
        }
        let k = self.times.partition_point(|&x| x <= t) - 1;
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let u = (t - t0) / (t1 - t0);
        let rotation = self.property == Property::Rotation;
        match self.mode {
            GltfInterpolation::Step => self.value(k),
            GltfInterpolation::Linear if rotation => Vec4::from(slerp(
                Quat::from_vec4(self.value(k)).normalize(),
                Quat::from_vec4(self.value(k + 1)).normalize(),
                u,
            )),
            GltfInterpolation::Linear => self.value(k).lerp(self.value(k + 1), u),
            GltfInterpolation::CubicSpline => {
                let dt = t1 - t0;
                let (u2, u3) = (u * u, u * u * u);
                let v0 = self.values[3 * k + 1];
                let b0 = self.values[3 * k + 2]; // out-tangent of key k
                let a1 = self.values[3 * (k + 1)]; // in-tangent of key k + 1
                let v1 = self.values[3 * (k + 1) + 1];
                let p = v0 * (2.0 * u3 - 3.0 * u2 + 1.0)
                    + b0 * dt * (u3 - 2.0 * u2 + u)
                    + v1 * (-2.0 * u3 + 3.0 * u2)
                    + a1 * dt * (u3 - u2);
                if rotation {
                    p.normalize()
                } else {
                    p
                }
            }
        }
    }

    /// Sets the channel's part of a transform to its value at `t`.
    fn apply(&self, t: f32, target: &mut Transform) {
        let v = self.sample(t);
        match self.property {
            Property::Translation => target.translation = v.truncate(),
            Property::Rotation => target.rotation = Quat::from_vec4(v).normalize(),
            Property::Scale => target.scale = v.truncate(),
            Property::MorphTargetWeights => {}
        }
    }
}
