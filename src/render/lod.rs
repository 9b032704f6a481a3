//! Levels of detail for drawing a crowd: the boxes of one body at each level, the sphere a
//! body stays within, and the rule the cull pass (shaders/cull.wgsl) applies to each agent:
//! the sphere against the view frustum, its projected size in pixels, and a level chosen from
//! that size with hysteresis. Plain data and arithmetic; the tests hold the GPU to it.

use glam::{Mat4, Quat, Vec3, Vec4};

use crate::anim::clip::Clip;
use crate::anim::crowd::Crowd;
use crate::anim::skeleton::Skeleton;
use crate::anim::skinning::SkinnedMesh;
use crate::render::impostor::{ImpostorAtlas, PosedMesh, IMPOSTOR_POSES};
use crate::render::scene::BodyPart;
use crate::sim::walkers::Walkers;

/// How much of a body is drawn. The codes are the cull pass's (a test checks them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Level {
    /// Every bone box.
    Near = 0,
    /// A few merged boxes: torso, head, upper and lower limbs.
    Middle = 1,
    /// Two impostor quads (trunk and legs) turned to the camera, in the body's colours; a
    /// mesh's impostor from the character.
    Far = 2,
    /// Nothing: smaller than `far_pixels`.
    Hidden = 3,
}

impl Level {
    /// The levels that draw something, finest first.
    pub const DRAWN: [Level; 3] = [Level::Near, Level::Middle, Level::Far];

    pub fn code(self) -> u32 {
        self as u32
    }

    pub fn from_code(code: u32) -> Option<Level> {
        [Level::Near, Level::Middle, Level::Far, Level::Hidden]
            .get(code as usize)
            .copied()
    }

    pub fn name(self) -> &'static str {
        match self {
            Level::Near => "near",
            Level::Middle => "middle",
            Level::Far => "far",
            Level::Hidden => "hidden",
        }
    }
}

/// An impostor holds several poses only where some pose's ankles are this share of the body's
/// height from the first pose's.
const POSES_APART: f32 = 0.05;

/// The cull pass's "no level yet" code: an agent's first frame has no hysteresis.
pub const NO_LEVEL: u32 = u32::MAX;

/// Thresholds on an agent's projected size: the height on screen, in pixels, of its bounding
/// sphere's diameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LodSettings {
    /// At least this many pixels: every bone box.
    pub near_pixels: f32,
    /// At least this many: merged boxes.
    pub middle_pixels: f32,
    /// At least this many: two impostor quads; below, nothing.
    pub far_pixels: f32,
    /// An agent changes level only once its size is this fraction past the threshold between
    /// them, so that agents near a threshold do not flicker as the camera moves.
    pub hysteresis: f32,
}

impl Default for LodSettings {
    fn default() -> LodSettings {
        LodSettings {
            near_pixels: 64.0,
            middle_pixels: 20.0,
            far_pixels: 1.5,
            hysteresis: 0.1,
        }
    }
}

impl LodSettings {
    /// A skinned mesh's: the full mesh from 64 px, the middle level's simplified mesh from 40,
    /// impostors from the character below. Under 40 px the impostor's silhouette, baked in the
    /// nearest of 16 views and 4 poses, differs from the mesh's by a few pixels of a swinging
    /// limb, and the 20-40 px bodies that made up most of a crowd's skinned vertices cost a
    /// quad each.
    pub const MESH: LodSettings = LodSettings {
        near_pixels: 64.0,
        middle_pixels: 40.0,
        far_pixels: 1.5,
        hysteresis: 0.1,
    };

    /// Every agent in view drawn with every box: the picture without levels of detail.
    pub const ALL_NEAR: LodSettings = LodSettings {
        near_pixels: 0.0,
        middle_pixels: 0.0,
        far_pixels: 0.0,
        hysteresis: 0.0,
    };

    /// What is wrong with these settings, if anything.
    pub fn check(&self) -> Result<(), String> {
        let (n, m, f) = (self.near_pixels, self.middle_pixels, self.far_pixels);
        if !(n.is_finite() && m.is_finite() && f.is_finite() && f >= 0.0) {
            return Err(format!(
                "level-of-detail thresholds {n}, {m}, {f} px: give finite sizes of 0 px or more"
            ));
        }
        if !(n >= m && m >= f) {
            return Err(format!(
                "level-of-detail thresholds {n}, {m}, {f} px: give them largest first (near, middle, far)"
            ));
        }
        if !(0.0..0.5).contains(&self.hysteresis) {
            return Err(format!(
                "level-of-detail hysteresis {}: give a fraction from 0 to below 0.5",
                self.hysteresis
            ));
        }
        Ok(())
    }

    /// The level of an agent `pixels` tall, without hysteresis.
    pub fn level_of(&self, pixels: f32) -> Level {
        if pixels >= self.near_pixels {
            Level::Near
        } else if pixels >= self.middle_pixels {
            Level::Middle
        } else if pixels >= self.far_pixels {
            Level::Far
        } else {
            Level::Hidden
        }
    }

    /// The level of an agent `pixels` tall that had `previous` last frame: it moves to a
    /// finer level only when it is `hysteresis` past that level's threshold, and to a coarser
    /// one only when it is `hysteresis` below the threshold it fell under.
    pub fn choose(&self, previous: Option<Level>, pixels: f32) -> Level {
        let Some(previous) = previous else {
            return self.level_of(pixels);
        };
        let finest = self.level_of(pixels / (1.0 + self.hysteresis));
        let coarsest = self.level_of(pixels / (1.0 - self.hysteresis));
        previous.clamp(coarsest, finest)
    }
}

/// A box drawn for a body, in the space of the joint that carries it (as a [`BoneBox`] is).
///
/// [`BoneBox`]: crate::anim::skeleton::BoneBox
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LodBox {
    pub joint: usize,
    pub center: Vec3,
    pub size: Vec3,
    pub rotation: Quat,
    pub color: [f32; 4],
}

/// The boxes that draw one body at each level, and the radius about its first root joint that
/// every box of every pose stays within.
#[derive(Debug, Clone)]
pub struct BodyBoxes {
    levels: [Vec<LodBox>; 3],
    radius: f32,
    joint_count: usize,
    /// Each joint's reach from joint 0 and scale (Skeleton::joint_reach), for a mesh's bound.
    joint_reach: Vec<(f32, f32)>,
    max_scale: f32,
    /// The joints' model matrices in the poses a mesh's impostors show (the first clip's,
    /// evenly over it), and the skeleton's ankles.
    poses: Vec<Vec<Mat4>>,
    feet: Option<(usize, usize)>,
    mesh: Option<SkinnedMesh>,
    impostor: Option<ImpostorAtlas>,
}

impl BodyBoxes {
    /// The boxes of `skeleton`'s bodies playing `clips`, agents scaled up to `max_scale`.
    ///
    /// Middle: a bone merges into its parent's box when both are the same body part and no
    /// child of it is (hands into forearms, feet into shins, head into neck), and the torso's
    /// bones all merge into one box.
    /// Far: one box around the legs and one around the trunk, carried by joint 0 with the
    /// model's axes at rest, drawn as quads of their height and greater width. Merged boxes enclose their bones in the rest pose.
    pub fn new(skeleton: &Skeleton, clips: &[Clip], max_scale: f32) -> BodyBoxes {
        let joints = skeleton.joints();
        let mut model: Vec<Mat4> = Vec::with_capacity(joints.len());
        for j in joints {
            let local = j.rest.to_mat4();
            model.push(j.parent.map_or(local, |p| model[p] * local));
        }
        let part = |j: usize| BodyPart::of_joint(&joints[j].name);
        let near: Vec<LodBox> = joints
            .iter()
            .enumerate()
            .filter_map(|(j, joint)| {
                joint.bone.map(|b| LodBox {
                    joint: j,
                    center: b.center,
                    size: b.size,
                    rotation: b.rotation,
                    color: part(j).color(),
                })
            })
            .collect();
        let boxed = |j: usize| joints[j].bone.is_some();
        let has_same_part_child = |j: usize| {
            (0..joints.len()).any(|c| joints[c].parent == Some(j) && boxed(c) && part(c) == part(j))
        };
        let merged_into = |j: usize| {
            joints[j].parent.filter(|&p| {
                boxed(p)
                    && part(p) == part(j)
                    && (part(j) == BodyPart::Torso || !has_same_part_child(j))
            })
        };
        let carrier_of = |mut j: usize| {
            while let Some(p) = merged_into(j) {
                j = p;
            }
            j
        };
        let middle = near
            .iter()
            .filter(|b| merged_into(b.joint).is_none())
            .map(|carrier| {
                let members = near.iter().filter(|m| carrier_of(m.joint) == carrier.joint);
                let color = mean_color(members.clone());
                enclosing_box(&model, carrier.joint, carrier.rotation, members, color)
            })
            .collect();
        // Far: the legs, and the trunk (torso and head; the arms when there is neither). Each
        // box takes the mean colour of the parts it stands for, by their area, as a few
        // pixels of them would look.
        let is_leg = |b: &&LodBox| matches!(part(b.joint), BodyPart::LeftLeg | BodyPart::RightLeg);
        let is_trunk = |b: &&LodBox| matches!(part(b.joint), BodyPart::Torso | BodyPart::Head);
        let upper: Vec<&LodBox> = near.iter().filter(|b| !is_leg(b)).collect();
        let trunk: Vec<&LodBox> = upper.iter().copied().filter(is_trunk).collect();
        let lower: Vec<&LodBox> = near.iter().filter(is_leg).collect();
        let far = [
            (if trunk.is_empty() { &upper } else { &trunk }, &upper),
            (&lower, &lower),
        ]
        .into_iter()
        .filter(|(shape, _)| !shape.is_empty())
        .map(|(shape, colored)| {
            let color = mean_color(colored.iter().copied());
            // Axes of the model at rest, whatever way joint 0 turns (an imported root often
            // turns Z up to Y): the impostor stands its box's height along y.
            let model_axes = model[0].to_scale_rotation_translation().1.inverse();
            enclosing_box(&model, 0, model_axes, shape.iter().copied(), color)
        })
        .collect();

        let mut max_offset: Vec<f32> = joints.iter().map(|j| j.rest.translation.length()).collect();
        let mut max_joint_scale: Vec<f32> = joints
            .iter()
            .map(|j| j.rest.scale.abs().max_element())
            .collect();
        for clip in clips {
            let (offsets, scales, _) = clip.joint_extremes();
            for j in 0..joints.len() {
                max_offset[j] = max_offset[j].max(offsets[j]);
                max_joint_scale[j] = max_joint_scale[j].max(scales[j]);
            }
        }
        let radius = skeleton.reach_from_root(&max_offset, &max_joint_scale) * max_scale;
        BodyBoxes {
            levels: [near, middle, far],
            radius,
            joint_count: joints.len(),
            joint_reach: skeleton.joint_reach(&max_offset, &max_joint_scale),
            max_scale,
            // A mesh's impostors show it in its first clip: its bind pose may hold the arms
            // out.
            poses: match clips.first() {
                Some(clip) => {
                    let times: Vec<f32> = (0..IMPOSTOR_POSES)
                        .map(|p| clip.duration() * p as f32 / IMPOSTOR_POSES as f32)
                        .collect();
                    crate::anim::poses::model_poses(skeleton, clip, &times)
                }
                None => vec![model],
            },
            feet: skeleton.feet(),
            mesh: None,
            impostor: None,
        }
    }

    /// These bodies drawn as `mesh` skinned at the near and middle levels and as impostors
    /// from it at the far level ([`ImpostorAtlas`]); the radius grows to hold every vertex of
    /// every pose (each lies within its joints' reach plus its distance from them).
    pub fn with_mesh(mut self, mesh: SkinnedMesh) -> BodyBoxes {
        let impostor = self.bake_impostor(&mesh);
        // The quad, carried by joint 0 turned to the model's axes at rest (y up).
        let model_axes = self.model_axes();
        self.levels[Level::Far as usize] = vec![LodBox {
            joint: 0,
            center: model_axes * impostor.center,
            size: Vec3::new(impostor.size.x, impostor.size.y, impostor.size.x),
            rotation: model_axes,
            color: [1.0; 4],
        }];
        for (v, p) in mesh.positions.iter().enumerate() {
            for k in 0..4 {
                if mesh.weights[v][k] > 0.0 {
                    let j = mesh.joints[v][k] as usize;
                    let (reach, scale) = self.joint_reach[j];
                    let from_joint = mesh.inverse_bind[j].transform_point3(*p).length();
                    self.radius = self
                        .radius
                        .max((reach + scale * from_joint) * self.max_scale);
                }
            }
        }
        self.impostor = Some(impostor);
        self.mesh = Some(mesh);
        self
    }

    /// The rotation from joint 0's frame in the first pose to the model's axes: an imported
    /// root often turns Z up to Y.
    fn model_axes(&self) -> Quat {
        self.poses[0][0].to_scale_rotation_translation().1.inverse()
    }

    /// The mesh's impostor atlas: each pose skinned into joint 0's frame turned to the model's
    /// axes (the frame the far quad is carried in), coloured by its texture.
    fn bake_impostor(&self, mesh: &SkinnedMesh) -> ImpostorAtlas {
        let model_axes = self.model_axes();
        let posed: Vec<(PosedMesh, [Vec3; 2])> = self
            .poses
            .iter()
            .map(|pose| {
                let frame = (pose[0] * Mat4::from_quat(model_axes)).inverse();
                let in_frame: Vec<Mat4> = pose.iter().map(|m| frame * *m).collect();
                let (positions, normals) = crate::anim::skinning::skin(mesh, &in_frame)
                    .expect("a loaded mesh has a matrix for each of its joints");
                let ankle = |j: usize| in_frame[j].w_axis.truncate();
                let ankles = self
                    .feet
                    .map_or([Vec3::ZERO; 2], |(l, r)| [ankle(l), ankle(r)]);
                (PosedMesh { positions, normals }, ankles)
            })
            .collect();
        // The ankles tell the poses apart only where they move between them (a walk's do; the
        // Fox's first clip stands): otherwise one pose, and the draw never picks a wrong one.
        let mut posed = posed;
        let first = posed[0].1;
        let height = posed[0]
            .0
            .positions
            .iter()
            .map(|p| p.y)
            .fold(f32::NEG_INFINITY, f32::max)
            - posed[0]
                .0
                .positions
                .iter()
                .map(|p| p.y)
                .fold(f32::INFINITY, f32::min);
        let apart = |a: &[Vec3; 2]| (a[0] - first[0]).length().max((a[1] - first[1]).length());
        if posed
            .iter()
            .all(|(_, ankles)| apart(ankles) < POSES_APART * height)
        {
            posed.truncate(1);
        }
        ImpostorAtlas::bake(mesh, &posed, |uv| {
            mesh.texture.as_ref().map_or([255; 4], |t| t.texel(uv))
        })
    }

    /// The atlas a mesh's far level draws, if any.
    pub fn impostor(&self) -> Option<&ImpostorAtlas> {
        self.impostor.as_ref()
    }

    /// The skeleton's ankles (left, right), which pick an impostor's pose.
    pub fn feet(&self) -> Option<(usize, usize)> {
        self.feet
    }

    /// The skinned mesh the near and middle levels draw, if any.
    pub fn mesh(&self) -> Option<&SkinnedMesh> {
        self.mesh.as_ref()
    }

    /// The bodies of a crowd playing clips.
    pub fn of_crowd(crowd: &Crowd) -> BodyBoxes {
        let max_scale = crowd.agents().iter().map(|a| a.scale).fold(1.0, f32::max);
        BodyBoxes::new(crowd.skeleton(), crowd.clips(), max_scale)
    }

    /// The bodies of a walking crowd (full size).
    pub fn of_walkers(walkers: &Walkers) -> BodyBoxes {
        BodyBoxes::new(walkers.skeleton(), walkers.clips(), 1.0)
    }

    /// The boxes of a drawn level.
    pub fn level(&self, level: Level) -> &[LodBox] {
        match level {
            Level::Hidden => &[],
            drawn => &self.levels[drawn as usize],
        }
    }

    /// Joints of the skeleton, so of each body's world matrices.
    pub fn joint_count(&self) -> usize {
        self.joint_count
    }

    /// Metres about joint 0 within which every box of every agent stays.
    pub fn radius(&self) -> f32 {
        self.radius
    }
}

/// The mean colour of boxes, weighted by their surface.
fn mean_color<'a>(boxes: impl Iterator<Item = &'a LodBox>) -> [f32; 4] {
    let (mut sum, mut weight) = (Vec4::ZERO, 0.0);
    for b in boxes {
        let s = b.size;
        let area = s.x * s.y + s.y * s.z + s.z * s.x;
        sum += Vec4::from(b.color) * area;
        weight += area;
    }
    (sum / weight).to_array()
}

/// The box, in the frame of joint `carrier` turned by `rotation`, around the corners of
/// `members` in the rest pose (`model`: the joints' rest model matrices).
fn enclosing_box<'a>(
    model: &[Mat4],
    carrier: usize,
    rotation: Quat,
    members: impl Iterator<Item = &'a LodBox>,
    color: [f32; 4],
) -> LodBox {
    let frame = (model[carrier] * Mat4::from_quat(rotation)).inverse();
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for m in members {
        for c in 0..8 {
            let sign = Vec3::new(
                if c & 1 == 0 { -0.5 } else { 0.5 },
                if c & 2 == 0 { -0.5 } else { 0.5 },
                if c & 4 == 0 { -0.5 } else { 0.5 },
            );
            let joint_space = m.center + m.rotation * (sign * m.size);
            let p = (frame * model[m.joint]).transform_point3(joint_space);
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    LodBox {
        joint: carrier,
        center: rotation * ((lo + hi) / 2.0),
        size: hi - lo,
        rotation,
        color,
    }
}

/// The six planes of the view frustum of `view_proj` (Vulkan clip space: x and y in -w..w,
/// depth 0..w) as (normal, distance) with unit normals pointing inwards.
pub fn frustum_planes(view_proj: Mat4) -> [Vec4; 6] {
    let row = |i: usize| view_proj.row(i);
    let (x, y, z, w) = (row(0), row(1), row(2), row(3));
    [w + x, w - x, w + y, w - y, z, w - z].map(|p| p / p.truncate().length())
}

/// Whether a sphere is at least partly inside the frustum of `planes`.
pub fn sphere_in_frustum(planes: &[Vec4; 6], center: Vec3, radius: f32) -> bool {
    planes
        .iter()
        .all(|p| p.truncate().dot(center) + p.w >= -radius)
}

/// The height on screen, in pixels, of a sphere's diameter: `pixels_per_unit` pixels for
/// one metre at one metre from the eye ([`crate::render::scene::Camera::pixels_per_unit`]),
/// divided by its depth in view. A sphere the eye is in is as large as can be.
pub fn projected_pixels(view_proj: Mat4, center: Vec3, radius: f32, pixels_per_unit: f32) -> f32 {
    let depth = view_proj.row(3).dot(center.extend(1.0));
    2.0 * radius * pixels_per_unit / depth.max(1e-3)
}
