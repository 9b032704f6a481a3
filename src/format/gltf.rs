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

use base64::Engine;
use glam::{Quat, Vec3, Vec4};
use gltf::animation::{util::ReadOutputs, Interpolation as GltfInterpolation, Property};

use super::bones::derive_bone_boxes;
use super::import::{ImportOptions, Similarity};
use crate::clip::Clip;
use crate::error::{Error, Result};
use crate::interp::{slerp, Interpolation};
use crate::skeleton::{JointDesc, Skeleton};
use crate::transform::Transform;

/// Samples per key interval of a CUBICSPLINE channel.
const CUBIC_SAMPLES: usize = 8;

pub fn load(path: &Path, options: &ImportOptions) -> Result<(Skeleton, Clip)> {
    let bytes = std::fs::read(path).map_err(|reason| Error::Io {
        file: path.to_path_buf(),
        reason,
    })?;
    let fail = |message: String| Error::in_file(path, message);
    let gltf = gltf::Gltf::from_slice(&bytes).map_err(|e| {
        fail(format!(
            "not a readable glTF 2.0 file ({e}); is it truncated or of another format?"
        ))
    })?;
    let buffers = load_buffers(path, &gltf)?;
    let doc = &gltf.document;

    let skin = doc
        .skins()
        .next()
        .ok_or_else(|| fail("the file has no skin: crowd animates skinned skeletons".into()))?;
    let names = node_names(doc);
    let mut parent = vec![None; doc.nodes().count()];
    for node in doc.nodes() {
        for child in node.children() {
            parent[child.index()] = Some(node.index());
        }
    }
    let joints: Vec<usize> = skin.joints().map(|n| n.index()).collect();
    let roots: Vec<usize> = joints
        .iter()
        .copied()
        .filter(|&j| parent[j].is_none_or(|p| !joints.contains(&p)))
        .collect();
    let [root] = roots[..] else {
        return Err(fail(format!(
            "the skin's joints have {} roots ({}); crowd needs one",
            roots.len(),
            roots
                .iter()
                .map(|&r| names[r].as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    };

    // Nodes above the root, then the import's up axis, fold into the root. The import's unit
    // scale applies to every translation, so that joint orientations stay orthonormal.
    let mut above = glam::Mat4::IDENTITY;
    let mut at = parent[root];
    while let Some(p) = at {
        above = node_transform(&doc.nodes().nth(p).expect("parent index exists")).to_mat4() * above;
        at = parent[p];
    }
    let unit = options.scale.unwrap_or(1.0);
    let base = Similarity::from_mat4(glam::Mat4::from_quat(options.up_rotation()) * above).ok_or_else(|| {
        fail(format!(
            "the nodes above the skeleton root '{}' shear or scale unevenly, which crowd cannot fold into the root",
            names[root]
        ))
    })?;
    // A node's own transform, in file units, to the joint's local transform in the clip.
    let to_joint = |node: usize, t: Transform| {
        let t = if node == root { base.apply(&t) } else { t };
        Transform {
            translation: t.translation * unit,
            ..t
        }
    };

    let node_rest = |j: usize| node_transform(&doc.nodes().nth(j).expect("joint index exists"));
    let descs = joints
        .iter()
        .map(|&j| JointDesc {
            name: names[j].clone(),
            parent: (j != root)
                .then(|| names[parent[j].expect("non-root joints have a parent")].clone()),
            rest: to_joint(j, node_rest(j)),
            bone: None,
        })
        .collect();
    let skeleton_name = skin
        .name()
        .filter(|n| !n.is_empty())
        .map_or_else(|| file_stem(path), str::to_string);
    let mut skeleton = Skeleton::new(skeleton_name, descs).map_err(|e| fail(e.to_string()))?;
    derive_bone_boxes(&mut skeleton, &[]);
    // Skeleton index of each joint node.
    let index_of: HashMap<usize, usize> = joints
        .iter()
        .map(|&j| {
            (
                j,
                skeleton
                    .find(&names[j])
                    .expect("every joint is in the skeleton"),
            )
        })
        .collect();

    let animation = pick_animation(doc, options.animation.as_deref()).map_err(fail)?;
    let animation_name = animation.name().filter(|n| !n.is_empty()).map_or_else(
        || format!("animation_{}", animation.index()),
        str::to_string,
    );
    let mut channels: Vec<(usize, Channel)> = Vec::new();
    for (c, channel) in animation.channels().enumerate() {
        let node = channel.target().node().index();
        let Some(&joint) = index_of.get(&node) else {
            return Err(fail(format!(
                "animation '{animation_name}' channel {c} targets node '{}' (index {node}), which is not a joint of the skin",
                names[node]
            )));
        };
        let reader = channel.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let what = format!(
            "animation '{animation_name}' channel {c} (node '{}')",
            names[node]
        );
        let times: Vec<f32> = reader
            .read_inputs()
            .ok_or_else(|| fail(format!("{what}: its key times cannot be read")))?
            .collect();
        let values: Vec<Vec4> = match reader.read_outputs() {
            Some(ReadOutputs::Translations(it)) => it.map(|v| Vec3::from(v).extend(0.0)).collect(),
            Some(ReadOutputs::Scales(it)) => it.map(|v| Vec3::from(v).extend(0.0)).collect(),
            Some(ReadOutputs::Rotations(it)) => it.into_f32().map(Vec4::from).collect(),
            // Morph target weights do not move joints.
            Some(ReadOutputs::MorphTargetWeights(_)) => continue,
            None => return Err(fail(format!("{what}: its values cannot be read"))),
        };
        let property = channel.target().property();
        let mode = channel.sampler().interpolation();
        let ch = Channel::new(property, mode, times, values)
            .map_err(|why| fail(format!("{what}: {why}")))?;
        channels.push((joint, ch));
    }
    if channels.is_empty() {
        return Err(fail(format!("animation '{animation_name}' moves no joint")));
    }

    let mut times: Vec<f32> = channels.iter().flat_map(|(_, c)| c.timeline()).collect();
    times.sort_by(f32::total_cmp);
    times.dedup();
    // Channels act on the nodes' own transforms, in file units, before the root is folded.
    let mut node_of = vec![0; skeleton.len()];
    for (&node, &i) in &index_of {
        node_of[i] = node;
    }
    let file_rest: Vec<Transform> = node_of.iter().map(|&n| node_rest(n)).collect();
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
    let clip = Clip::new(
        animation_name,
        skeleton.name.clone(),
        false,
        0.0,
        modes,
        keys,
    )
    .map_err(|e| fail(e.to_string()))?;
    Ok((skeleton, clip))
}

fn file_stem(path: &Path) -> String {
    path.file_stem()
        .map_or_else(|| "gltf".into(), |s| s.to_string_lossy().into_owned())
}

fn node_transform(node: &gltf::Node) -> Transform {
    let (t, r, s) = node.transform().decomposed();
    Transform {
        translation: Vec3::from(t),
        rotation: Quat::from_array(r).normalize(),
        scale: Vec3::from(s),
    }
}

/// Node names, or `node_<index>` where a name is empty or used by more than one node.
fn node_names(doc: &gltf::Document) -> Vec<String> {
    let mut count: HashMap<&str, usize> = HashMap::new();
    for n in doc.nodes() {
        *count.entry(n.name().unwrap_or("")).or_default() += 1;
    }
    doc.nodes()
        .map(|n| match n.name() {
            Some(name) if !name.is_empty() && count[name] == 1 => name.to_string(),
            _ => format!("node_{}", n.index()),
        })
        .collect()
}

/// By name, else by index; the first animation when none is asked for.
fn pick_animation<'a>(
    doc: &'a gltf::Document,
    wanted: Option<&str>,
) -> std::result::Result<gltf::Animation<'a>, String> {
    let list = || {
        doc.animations()
            .map(|a| format!("{} ({})", a.index(), a.name().unwrap_or("unnamed")))
            .collect::<Vec<_>>()
            .join(", ")
    };
    match wanted {
        None => doc
            .animations()
            .next()
            .ok_or_else(|| "the file has no animation".to_string()),
        Some(w) => doc
            .animations()
            .find(|a| a.name() == Some(w))
            .or_else(|| {
                w.parse::<usize>()
                    .ok()
                    .and_then(|i| doc.animations().nth(i))
            })
            .ok_or_else(|| format!("no animation '{w}'; the file has: {}", list())),
    }
}

/// Buffer contents: the GLB's binary chunk, a base64 data URI, or a file beside the glTF.
fn load_buffers(path: &Path, gltf: &gltf::Gltf) -> Result<Vec<Vec<u8>>> {
    let fail = |message: String| Error::in_file(path, message);
    gltf.buffers()
        .map(|buffer| {
            let i = buffer.index();
            let data = match buffer.source() {
                gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| {
                    fail(format!(
                        "buffer {i} is the GLB binary chunk, which the file does not have"
                    ))
                })?,
                gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                    let (_, encoded) = uri.split_once(";base64,").ok_or_else(|| {
                        fail(format!("buffer {i}: only base64 data URIs are supported"))
                    })?;
                    base64::engine::general_purpose::STANDARD
                        .decode(encoded)
                        .map_err(|e| fail(format!("buffer {i}: bad base64 data: {e}")))?
                }
                gltf::buffer::Source::Uri(uri) => {
                    let file = path.parent().unwrap_or(Path::new("")).join(uri);
                    std::fs::read(&file).map_err(|e| {
                        fail(format!("buffer {i}: cannot read {}: {e}", file.display()))
                    })?
                }
            };
            if data.len() < buffer.length() {
                return Err(fail(format!(
                    "buffer {i} holds {} bytes, the file says {}: it is truncated",
                    data.len(),
                    buffer.length()
                )));
            }
            Ok(data)
        })
        .collect()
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
