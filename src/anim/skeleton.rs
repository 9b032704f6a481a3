//! Skeletons: named joints in a tree, each with a rest transform relative to its parent and a
//! bone box for drawing.

use std::collections::HashMap;

use glam::{Mat4, Quat, Vec3};

use crate::anim::transform::Transform;

/// No joint or bone box may lie farther than this from the model's origin, in the file's
/// units, at rest or in any pose: 100 km in metres, 1 km in centimetres, and far below where
/// f32 arithmetic overflows or loses the millimetres.
pub const MAX_REACH: f32 = 1e5;
/// The longest joint name, in characters.
const MAX_NAME: usize = 256;
/// The largest scale a joint may accumulate from the root down.
const MAX_SCALE: f32 = 1e4;

/// The cuboid drawn for a joint, in the joint's own space: a box of `size` turned by
/// `rotation` and centred on `center`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoneBox {
    pub center: Vec3,
    /// Full edge lengths along the box's own x, y and z axes.
    pub size: Vec3,
    /// The box's axes in the joint's space (identity for boxes given in joint axes).
    pub rotation: Quat,
}

impl BoneBox {
    /// Where corner `sign` (each component -0.5 or 0.5) of the box lies in the joint's space.
    pub fn corner(&self, sign: Vec3) -> Vec3 {
        self.center + self.rotation * (sign * self.size)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    /// Index of the parent joint, always lower than this joint's own index; `None` for the root.
    pub parent: Option<usize>,
    /// Rest pose relative to the parent: the pose a clip gives a joint it does not mention.
    pub rest: Transform,
    pub bone: Option<BoneBox>,
}

/// A joint as a file or an importer describes it: the parent by name, in any order.
#[derive(Debug, Clone, PartialEq)]
pub struct JointDesc {
    pub name: String,
    pub parent: Option<String>,
    pub rest: Transform,
    pub bone: Option<BoneBox>,
}

/// Why a list of joints does not make a skeleton. Indices refer to the list as given, so a
/// loader can point at the offending line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SkeletonError {
    #[error("the skeleton has no joints")]
    Empty,
    #[error("a joint name of {length} characters is longer than the {MAX_NAME} crowd takes")]
    NameTooLong { length: usize, index: usize },
    #[error("joint name '{name}' is used twice")]
    DuplicateName { name: String, index: usize },
    #[error("joint '{joint}' names parent '{parent}', which is not a joint of this skeleton")]
    MissingParent {
        joint: String,
        parent: String,
        index: usize,
    },
    #[error("joint '{joint}' is its own parent")]
    SelfParent { joint: String, index: usize },
    #[error("two roots, '{first}' and '{second}': give every joint but one a parent")]
    TwoRoots {
        first: String,
        second: String,
        index: usize,
    },
    #[error("no root joint: every joint has a parent, so the parents form a cycle")]
    NoRoot,
    #[error("the parents form a cycle: {}", cycle.join(" -> "))]
    Cycle { cycle: Vec<String>, index: usize },
    #[error("joint '{joint}' lies farther than {MAX_REACH} units from the skeleton's origin, or its scale grows past {MAX_SCALE}: are the offsets in the right units?")]
    OutOfReach { joint: String, index: usize },
    #[error("joint '{joint}' has a {what} that is not a finite number")]
    NotFinite {
        joint: String,
        what: &'static str,
        index: usize,
    },
}

impl SkeletonError {
    /// The index, in the list given to [`Skeleton::new`], of the joint to point at.
    pub fn joint_index(&self) -> Option<usize> {
        match self {
            SkeletonError::Empty | SkeletonError::NoRoot => None,
            SkeletonError::DuplicateName { index, .. }
            | SkeletonError::NameTooLong { index, .. }
            | SkeletonError::MissingParent { index, .. }
            | SkeletonError::SelfParent { index, .. }
            | SkeletonError::TwoRoots { index, .. }
            | SkeletonError::Cycle { index, .. }
            | SkeletonError::OutOfReach { index, .. }
            | SkeletonError::NotFinite { index, .. } => Some(*index),
        }
    }
}

/// A checked skeleton: made only by [`Skeleton::new`], which orders the joints parents first
/// and checks names, parents and reach; changed only by methods that keep that so.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    name: String,
    /// Parents first: every joint comes after its parent.
    joints: Vec<Joint>,
    /// Found once: animation asks for them every frame.
    feet: Option<(usize, usize)>,
}

impl Skeleton {
    /// Checks the joints (unique names, existing parents, one root, no cycle, finite numbers)
    /// and orders them parents first, keeping the given order among siblings.
    pub fn new(name: impl Into<String>, descs: Vec<JointDesc>) -> Result<Skeleton, SkeletonError> {
        if descs.is_empty() {
            return Err(SkeletonError::Empty);
        }
        let mut by_name = HashMap::with_capacity(descs.len());
        for (index, d) in descs.iter().enumerate() {
            if d.name.chars().count() > MAX_NAME {
                return Err(SkeletonError::NameTooLong {
                    length: d.name.chars().count(),
                    index,
                });
            }
            if by_name.insert(d.name.as_str(), index).is_some() {
                return Err(SkeletonError::DuplicateName {
                    name: d.name.clone(),
                    index,
                });
            }
            let finite = [
                ("rest offset", d.rest.translation.is_finite()),
                ("rest rotation", d.rest.rotation.is_finite()),
                ("rest scale", d.rest.scale.is_finite()),
                (
                    "bone box",
                    d.bone
                        .is_none_or(|b| b.center.is_finite() && b.size.is_finite()),
                ),
            ];
            if let Some((what, _)) = finite.iter().find(|(_, ok)| !ok) {
                return Err(SkeletonError::NotFinite {
                    joint: d.name.clone(),
                    what,
                    index,
                });
            }
        }

        let mut parent_of = Vec::with_capacity(descs.len());
        let mut root: Option<usize> = None;
        for (index, d) in descs.iter().enumerate() {
            let parent = match &d.parent {
                None => {
                    if let Some(first) = root {
                        return Err(SkeletonError::TwoRoots {
                            first: descs[first].name.clone(),
                            second: d.name.clone(),
                            index,
                        });
                    }
                    root = Some(index);
                    None
                }
                Some(p) if *p == d.name => {
                    return Err(SkeletonError::SelfParent {
                        joint: d.name.clone(),
                        index,
                    })
                }
                Some(p) => match by_name.get(p.as_str()) {
                    Some(&pi) => Some(pi),
                    None => {
                        return Err(SkeletonError::MissingParent {
                            joint: d.name.clone(),
                            parent: p.clone(),
                            index,
                        })
                    }
                },
            };
            parent_of.push(parent);
        }
        let Some(root) = root else {
            return Err(SkeletonError::NoRoot);
        };

        // Depth-first from the root, children in the given order: a file already listed parents
        // first keeps its order. Joints never reached sit on a cycle (or hang from one).
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); descs.len()];
        for (i, p) in parent_of.iter().enumerate() {
            if let Some(p) = p {
                children[*p].push(i);
            }
        }
        let mut order = Vec::with_capacity(descs.len());
        let mut stack = vec![root];
        while let Some(j) = stack.pop() {
            order.push(j);
            stack.extend(children[j].iter().rev());
        }
        if order.len() < descs.len() {
            let mut reached = vec![false; descs.len()];
            order.iter().for_each(|&i| reached[i] = true);
            let start = (0..descs.len()).find(|&i| !reached[i]).unwrap_or(0);
            return Err(cycle_from(start, &parent_of, &descs));
        }

        let mut new_index = vec![0; descs.len()];
        for (new, &old) in order.iter().enumerate() {
            new_index[old] = new;
        }
        let joints = order
            .iter()
            .map(|&old| Joint {
                name: descs[old].name.clone(),
                parent: parent_of[old].map(|p| new_index[p]),
                rest: descs[old].rest,
                bone: descs[old].bone,
            })
            .collect();
        let mut skeleton = Skeleton {
            name: name.into(),
            joints,
            feet: None,
        };
        skeleton.feet = skeleton.find_feet();
        if let Some(j) = skeleton.first_out_of_rest_reach() {
            return Err(SkeletonError::OutOfReach {
                joint: skeleton.joints[j].name.clone(),
                index: order[j],
            });
        }
        Ok(skeleton)
    }

    /// The first joint (parents first) that may lie beyond [`MAX_REACH`] or scale beyond
    /// [`MAX_SCALE`], given for each joint the largest length of its offset and the largest
    /// scale it takes. Bounds the model-space position of every joint and bone box corner in
    /// every pose with those limits, interpolated or blended, since rotations keep lengths and
    /// lerp never leaves the range of its ends.
    pub fn first_out_of_reach(&self, max_offset: &[f32], max_scale: &[f32]) -> Option<usize> {
        let mut reach = vec![0.0f32; self.len()];
        let mut scale = vec![1.0f32; self.len()];
        for (j, joint) in self.joints.iter().enumerate() {
            let (parent_reach, parent_scale) =
                joint.parent.map_or((0.0, 1.0), |p| (reach[p], scale[p]));
            reach[j] = parent_reach + parent_scale * max_offset[j];
            scale[j] = parent_scale * max_scale[j];
            let bone = joint
                .bone
                .map_or(0.0, |b| b.center.length() + b.size.length());
            // Written so that NaN and infinity fail too.
            if !(reach[j] + scale[j] * bone <= MAX_REACH && scale[j] <= MAX_SCALE) {
                return Some(j);
            }
        }
        None
    }

    /// A radius about joint 0 (the first root) that every joint and bone box corner stays
    /// within in every pose, given the same per-joint bounds as
    /// [`Skeleton::first_out_of_reach`], in the units of the skeleton's model space. Another
    /// root hangs from the model's origin, as joint 0 does: it is within both offsets of it.
    pub fn reach_from_root(&self, max_offset: &[f32], max_scale: &[f32]) -> f32 {
        self.joint_reach(max_offset, max_scale)
            .iter()
            .zip(&self.joints)
            .map(|(&(reach, scale), joint)| {
                let bone = joint
                    .bone
                    .map_or(0.0, |b| b.center.length() + b.size.length() / 2.0);
                reach + scale * bone
            })
            .fold(0.0, f32::max)
    }

    /// For each joint, how far from joint 0 its origin may lie and how much its space may be
    /// scaled, in every pose, given the bounds of [`Skeleton::reach_from_root`]: a point `d`
    /// from a joint's origin in its space stays within `reach + scale * d` of joint 0.
    pub fn joint_reach(&self, max_offset: &[f32], max_scale: &[f32]) -> Vec<(f32, f32)> {
        let mut out: Vec<(f32, f32)> = Vec::with_capacity(self.len());
        for (j, joint) in self.joints.iter().enumerate() {
            out.push(match joint.parent {
                Some(p) => (out[p].0 + out[p].1 * max_offset[j], out[p].1 * max_scale[j]),
                None if j == 0 => (0.0, max_scale[0]),
                None => (max_offset[0] + max_offset[j], max_scale[j]),
            });
        }
        out
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// The joints, parents first: every joint comes after its parent.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Gives joints bone boxes (an importer derives them once the skeleton is made), as
    /// `(joint, box)` pairs. The boxes must keep the skeleton within reach; if one does not,
    /// none is set and the error names the first such joint.
    pub fn set_bones(&mut self, bones: &[(usize, BoneBox)]) -> Result<(), SkeletonError> {
        let finite =
            |b: &BoneBox| b.center.is_finite() && b.size.is_finite() && b.rotation.is_finite();
        let previous: Vec<Option<BoneBox>> = self.joints.iter().map(|j| j.bone).collect();
        for &(j, bone) in bones {
            self.joints[j].bone = Some(bone);
        }
        let not_finite = bones
            .iter()
            .filter(|(_, b)| !finite(b))
            .map(|&(j, _)| j)
            .min();
        // One reach check for all boxes: a box only adds to its own joint's reach.
        let first_bad = match (not_finite, self.first_out_of_rest_reach()) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        if let Some(j) = first_bad {
            for (joint, bone) in self.joints.iter_mut().zip(previous) {
                joint.bone = bone;
            }
            return Err(SkeletonError::OutOfReach {
                joint: self.joints[j].name.clone(),
                index: j,
            });
        }
        Ok(())
    }

    /// [`Skeleton::first_out_of_reach`] for the rest pose alone.
    fn first_out_of_rest_reach(&self) -> Option<usize> {
        let offsets: Vec<f32> = self
            .joints
            .iter()
            .map(|j| j.rest.translation.length())
            .collect();
        let scales: Vec<f32> = self
            .joints
            .iter()
            .map(|j| j.rest.scale.abs().max_element())
            .collect();
        self.first_out_of_reach(&offsets, &scales)
    }

    pub fn len(&self) -> usize {
        self.joints.len()
    }

    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    pub fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The left and right foot joints: by name (`l_ankle`, `LeftFoot`, `RightToeBase`...; an
    /// ankle before a foot before a toe), else the lowest joint of each side in the rest pose
    /// (`leg_joint_L_5`).
    pub fn feet(&self) -> Option<(usize, usize)> {
        self.feet
    }

    fn find_feet(&self) -> Option<(usize, usize)> {
        let side = |name: &str| {
            let n = name.to_lowercase();
            let has = |w: &[&str]| w.iter().any(|w| n.contains(w));
            let left = n.starts_with("l_") || n.starts_with("l.") || has(&["left", "_l", ".l"]);
            let right = n.starts_with("r_") || n.starts_with("r.") || has(&["right", "_r", ".r"]);
            let rank = ["ankle", "foot", "toe"].iter().position(|w| n.contains(w));
            (left, right, rank)
        };
        let rest = crate::anim::sampling::rest_model(self);
        let find = |want_left: bool| {
            let sided = || {
                self.joints.iter().enumerate().filter_map(move |(i, j)| {
                    let (l, r, rank) = side(&j.name);
                    (l != r && l == want_left).then_some((i, rank))
                })
            };
            let by_name = sided()
                .filter_map(|(i, rank)| rank.map(|r| (r, i)))
                .min()
                .map(|(_, i)| i);
            by_name.or_else(|| {
                sided()
                    .map(|(i, _)| i)
                    .min_by(|&a, &b| rest[a].w_axis.y.total_cmp(&rest[b].w_axis.y))
            })
        };
        Some((find(true)?, find(false)?))
    }

    /// The rest pose of every joint, in joint order.
    pub fn rest_pose(&self) -> Vec<Transform> {
        self.joints.iter().map(|j| j.rest).collect()
    }

    /// The eight corners of every bone box, placed by the joints' matrices (`model[j]` for
    /// joint `j`).
    pub fn bone_corners<'a>(&'a self, model: &'a [Mat4]) -> impl Iterator<Item = Vec3> + 'a {
        self.joints.iter().zip(model).flat_map(|(joint, m)| {
            joint.bone.into_iter().flat_map(move |b| {
                (0..8).map(move |c| {
                    let sign = Vec3::new(
                        if c & 1 == 0 { -0.5 } else { 0.5 },
                        if c & 2 == 0 { -0.5 } else { 0.5 },
                        if c & 4 == 0 { -0.5 } else { 0.5 },
                    );
                    m.transform_point3(b.corner(sign))
                })
            })
        })
    }

    /// Parent indices with -1 for the root, as the JSON output and the GPU layout store them.
    pub fn parent_indices(&self) -> Vec<i32> {
        self.joints
            .iter()
            .map(|j| j.parent.map_or(-1, |p| p as i32))
            .collect()
    }
}

/// Follows parents from a joint that the root never reaches until a joint repeats.
fn cycle_from(start: usize, parent_of: &[Option<usize>], descs: &[JointDesc]) -> SkeletonError {
    let mut path = vec![start];
    let mut at = start;
    while let Some(p) = parent_of[at] {
        if let Some(pos) = path.iter().position(|&i| i == p) {
            let mut cycle: Vec<String> =
                path[pos..].iter().map(|&i| descs[i].name.clone()).collect();
            cycle.push(descs[p].name.clone());
            return SkeletonError::Cycle {
                cycle,
                index: path[pos],
            };
        }
        path.push(p);
        at = p;
    }
    // Unreachable joints always lead into a cycle, since the only joint without a parent is the root.
    SkeletonError::NoRoot
}
