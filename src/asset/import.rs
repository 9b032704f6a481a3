//! Options shared by the importers of real motion (glTF, BVH), and the similarity transforms
//! they fold into a skeleton's root.

use glam::{Mat4, Quat, Vec3};

use crate::anim::transform::Transform;

/// Which axis of the file points up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UpAxis {
    #[default]
    Y,
    Z,
}

#[derive(Debug, Clone, Default)]
pub struct ImportOptions {
    /// Animation by name or index (glTF files with several); the first when `None`.
    pub animation: Option<String>,
    /// Metres per file unit; `None` lets the importer choose (glTF: 1, BVH: from the height).
    pub scale: Option<f32>,
    pub up: UpAxis,
}

impl ImportOptions {
    /// The rotation that brings the file's up axis to +Y.
    pub fn up_rotation(&self) -> Quat {
        match self.up {
            UpAxis::Y => Quat::IDENTITY,
            UpAxis::Z => Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2),
        }
    }
}

/// A rotation, a uniform scale and a translation: what can be folded into a root joint's
/// transform exactly, keys and interpolation included (a fixed similarity applied on the left
/// commutes with lerp and slerp).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Similarity {
    pub rotation: Quat,
    pub scale: f32,
    pub translation: Vec3,
}

impl Similarity {
    pub const IDENTITY: Similarity = Similarity {
        rotation: Quat::IDENTITY,
        scale: 1.0,
        translation: Vec3::ZERO,
    };

    /// The similarity a matrix is, if it is one (uniform scale, no shear) to 1e-4.
    pub fn from_mat4(m: Mat4) -> Option<Similarity> {
        let (scale, rotation, translation) = m.to_scale_rotation_translation();
        let s = scale.x;
        let uniform = (scale - Vec3::splat(s)).abs().max_element() <= 1e-4 * s.abs().max(1.0);
        let back = Mat4::from_scale_rotation_translation(Vec3::splat(s), rotation, translation);
        let same = m
            .to_cols_array()
            .iter()
            .zip(back.to_cols_array())
            .all(|(a, b)| (a - b).abs() <= 1e-4 * (1.0 + a.abs()));
        (uniform && same && s > 0.0).then_some(Similarity {
            rotation: rotation.normalize(),
            scale: s,
            translation,
        })
    }

    pub fn to_mat4(self) -> Mat4 {
        Mat4::from_scale_rotation_translation(
            Vec3::splat(self.scale),
            self.rotation,
            self.translation,
        )
    }

    /// `self * t` as a transform.
    pub fn apply(self, t: &Transform) -> Transform {
        Transform {
            translation: self.translation + self.rotation * (t.translation * self.scale),
            rotation: (self.rotation * t.rotation).normalize(),
            scale: t.scale * self.scale,
        }
    }
}
