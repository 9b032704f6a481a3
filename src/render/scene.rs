//! How a crowd looks: body-part colours, per-agent tints, ground colours, light and camera.
//! Plain data, no GPU types: the render pass uploads it, the tests use it to predict pixels.

use glam::{Mat4, Vec3, Vec4};

use crate::anim::crowd::Crowd;
use crate::anim::skeleton::Skeleton;

/// Colours are written to an 8-bit UNORM target as they are (no sRGB conversion).
pub const SKY: [f32; 4] = [0.62, 0.76, 0.92, 1.0];
pub const GROUND_LIGHT: [f32; 4] = [0.80, 0.78, 0.70, 1.0];
pub const GROUND_DARK: [f32; 4] = [0.38, 0.55, 0.36, 1.0];
pub const SURROUNDINGS: [f32; 4] = [0.24, 0.27, 0.24, 1.0];
/// The ambient share of the light; the rest comes from a light over the camera's shoulder
/// ([`Camera::light_direction`]), so the faces the camera sees are lit.
pub const AMBIENT: f32 = 0.4;

/// Obstacle walls: their colour, height and thickness (metres).
pub const WALL: [f32; 4] = [0.50, 0.55, 0.60, 1.0];
const WALL_HEIGHT: f32 = 1.2;
const WALL_THICKNESS: f32 = 0.2;

/// A box of an obstacle's wall, in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallBox {
    pub center: Vec3,
    /// Thickness, height, length.
    pub size: Vec3,
    /// Radians about +Y from +Z to the wall's length.
    pub yaw: f32,
}

/// The walls that draw obstacles (polygons, and two-point walls): one box per edge, on the
/// ground, centred on the edge.
pub fn wall_boxes(obstacles: &[Vec<glam::Vec2>]) -> Vec<WallBox> {
    let mut out = Vec::new();
    for polygon in obstacles {
        let n = polygon.len();
        let edges = if n == 2 { 1 } else { n };
        for k in 0..edges {
            let (a, b) = (polygon[k], polygon[(k + 1) % n]);
            let along = b - a;
            out.push(WallBox {
                center: Vec3::new((a.x + b.x) / 2.0, WALL_HEIGHT / 2.0, (a.y + b.y) / 2.0),
                size: Vec3::new(WALL_THICKNESS, WALL_HEIGHT, along.length() + WALL_THICKNESS),
                yaw: along.x.atan2(along.y),
            });
        }
    }
    out
}

/// A body part, from the joint's name, for its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyPart {
    Head,
    Torso,
    LeftArm,
    RightArm,
    LeftLeg,
    RightLeg,
}

impl BodyPart {
    /// Guesses the part from common joint names (`l_elbow`, `LeftForeArm`, `mixamorig:RightLeg`...).
    pub fn of_joint(name: &str) -> BodyPart {
        let n = name.to_lowercase();
        let has = |words: &[&str]| words.iter().any(|w| n.contains(w));
        let left = n.starts_with("l_") || n.starts_with("l.") || has(&["left", "_l", ".l"]);
        if has(&["head", "neck", "skull", "jaw"]) {
            BodyPart::Head
        } else if has(&[
            "shoulder", "clavicle", "arm", "elbow", "wrist", "hand", "finger", "thumb",
        ]) {
            if left {
                BodyPart::LeftArm
            } else {
                BodyPart::RightArm
            }
        } else if has(&[
            "hip", "thigh", "upleg", "knee", "leg", "shin", "ankle", "foot", "toe",
        ]) {
            if left {
                BodyPart::LeftLeg
            } else {
                BodyPart::RightLeg
            }
        } else {
            BodyPart::Torso
        }
    }

    pub fn color(self) -> [f32; 4] {
        match self {
            BodyPart::Head => [0.93, 0.74, 0.60, 1.0],
            BodyPart::Torso => [0.80, 0.22, 0.18, 1.0],
            BodyPart::LeftArm => [0.95, 0.62, 0.20, 1.0],
            BodyPart::RightArm => [0.85, 0.45, 0.12, 1.0],
            BodyPart::LeftLeg => [0.20, 0.30, 0.70, 1.0],
            BodyPart::RightLeg => [0.14, 0.20, 0.52, 1.0],
        }
    }
}

/// The drawn boxes of a skeleton: (joint index, its colour) for every joint with a bone box.
pub fn bone_colors(skeleton: &Skeleton) -> Vec<(usize, [f32; 4])> {
    skeleton
        .joints()
        .iter()
        .enumerate()
        .filter(|(_, j)| j.bone.is_some())
        .map(|(i, j)| (i, BodyPart::of_joint(&j.name).color()))
        .collect()
}

/// Per-agent colour multiplier, so that neighbours are told apart: each channel in 0.8..1,
/// from the agent's index (the same crowd always looks the same).
pub fn agent_tint(agent: usize) -> [f32; 4] {
    let mut h = (agent as u32).wrapping_mul(0x9E37_79B9) ^ 0x85EB_CA6B;
    let mut channel = || {
        h ^= h >> 15;
        h = h.wrapping_mul(0x2C1B_3C6D);
        h ^= h >> 12;
        0.8 + 0.2 * ((h & 0xFF) as f32 / 255.0)
    };
    [channel(), channel(), channel(), 1.0]
}

/// A perspective camera looking at a target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    /// Vertical field of view in radians.
    pub fov_y: f32,
}

/// How the user places the camera; every `None` is chosen to frame the scene.
#[derive(Debug, Clone, Copy, Default)]
pub struct CameraRig {
    /// Degrees about the vertical axis, 0 looking towards -Z from +Z; when following, relative
    /// to the agent's heading (0 is in front of it).
    pub orbit: Option<f32>,
    pub height: Option<f32>,
    pub distance: Option<f32>,
    /// Follow this agent (by index) rather than frame the whole crowd.
    pub follow: Option<usize>,
    /// Stand in the crowd looking along it rather than frame it from above.
    pub inside: bool,
}

/// The agent a camera follows: where its root is, which way it faces and how tall it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Followed {
    pub root: Vec3,
    /// Radians about +Y; 0 faces +Z.
    pub heading: f32,
    pub scale: f32,
}

impl CameraRig {
    /// The camera at crowd time `t`. A crowd of one is followed by default.
    pub fn camera(&self, crowd: &Crowd, t: f32) -> Camera {
        let follow = self.follow.or((crowd.agents().len() == 1).then_some(0));
        let followed = follow.map(|i| {
            // An index past the crowd follows its last agent.
            let i = i.min(crowd.agents().len() - 1);
            let a = crowd.agents()[i];
            Followed {
                root: crowd.placement(i, t).w_axis.truncate(),
                heading: a.heading,
                scale: a.scale,
            }
        });
        self.frame(crowd.ground_size(), followed)
    }

    /// The camera on `followed`, or framing a ground of side `ground_size`.
    pub fn frame(&self, ground_size: f32, followed: Option<Followed>) -> Camera {
        match followed {
            Some(a) => {
                let target = Vec3::new(a.root.x, 0.9 * a.scale, a.root.z);
                let orbit = a.heading + self.orbit.unwrap_or(-35.0).to_radians();
                let distance = self.distance.unwrap_or(4.2);
                let height = self.height.unwrap_or(1.5);
                Camera {
                    eye: target
                        + Vec3::new(
                            orbit.sin() * distance,
                            height - target.y,
                            orbit.cos() * distance,
                        ),
                    target,
                    fov_y: 40f32.to_radians(),
                }
            }
            None if self.inside => {
                let orbit = self.orbit.unwrap_or(30.0).to_radians();
                let toward_eye = Vec3::new(orbit.sin(), 0.0, orbit.cos());
                let distance = self.distance.unwrap_or(0.45 * ground_size);
                Camera {
                    eye: toward_eye * distance + Vec3::Y * self.height.unwrap_or(2.5),
                    target: -toward_eye * distance + Vec3::Y,
                    fov_y: 50f32.to_radians(),
                }
            }
            None => {
                let orbit = self.orbit.unwrap_or(30.0).to_radians();
                let distance = self.distance.unwrap_or(0.9 * ground_size);
                let height = self.height.unwrap_or(0.5 * ground_size);
                Camera {
                    eye: Vec3::new(orbit.sin() * distance, height, orbit.cos() * distance),
                    target: Vec3::ZERO,
                    fov_y: 50f32.to_radians(),
                }
            }
        }
    }
}

impl Camera {
    /// Unit direction towards the light: above the camera, a little to its left.
    pub fn light_direction(&self) -> Vec3 {
        let back = (self.eye - self.target).normalize();
        let left = Vec3::Y.cross(back).normalize_or_zero();
        (back + Vec3::Y * 1.2 + left * 0.5).normalize()
    }

    /// Pixels on an image `height` pixels tall of one metre seen face-on from one metre away.
    pub fn pixels_per_unit(&self, height: u32) -> f32 {
        height as f32 / 2.0 / (self.fov_y / 2.0).tan()
    }

    /// World to Vulkan clip space (y down, depth 0..1) for an image of this aspect ratio.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let distance = (self.eye - self.target).length();
        let near = (distance * 0.01).clamp(0.05, 1.0);
        let far = distance * 4.0 + 100.0;
        // Right-handed view (looking down -Z), then Vulkan's clip space: y down, depth 0..1.
        let forward = (self.target - self.eye).normalize();
        let right = forward.cross(Vec3::Y).normalize();
        let up = right.cross(forward);
        let view = Mat4::from_cols(
            Vec4::new(right.x, up.x, -forward.x, 0.0),
            Vec4::new(right.y, up.y, -forward.y, 0.0),
            Vec4::new(right.z, up.z, -forward.z, 0.0),
            Vec4::new(
                -right.dot(self.eye),
                -up.dot(self.eye),
                forward.dot(self.eye),
                1.0,
            ),
        );
        let f = 1.0 / (self.fov_y / 2.0).tan();
        let proj = Mat4::from_cols(
            Vec4::new(f / aspect, 0.0, 0.0, 0.0),
            Vec4::new(0.0, -f, 0.0, 0.0),
            Vec4::new(0.0, 0.0, far / (near - far), -1.0),
            Vec4::new(0.0, 0.0, near * far / (near - far), 0.0),
        );
        proj * view
    }
}
