//! A joint's local transform: translation, rotation, scale (applied in the order scale, rotate,
//! translate), and its conversion to a matrix.

use glam::{Mat4, Quat, Vec3, Vec4};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    pub translation: Vec3,
    pub rotation: Quat,
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform::IDENTITY
    }
}

impl Transform {
    pub const IDENTITY: Transform = Transform {
        translation: Vec3::ZERO,
        rotation: Quat::IDENTITY,
        scale: Vec3::ONE,
    };

    pub fn from_translation_rotation(translation: Vec3, rotation: Quat) -> Self {
        Transform {
            translation,
            rotation,
            scale: Vec3::ONE,
        }
    }

    /// `T * R * S` as a matrix. The rotation-matrix formula is written out so that it is the same
    /// arithmetic as `quat_to_affine` in the shaders.
    pub fn to_mat4(&self) -> Mat4 {
        let q = self.rotation;
        let (x, y, z, w) = (q.x, q.y, q.z, q.w);
        let (x2, y2, z2) = (x + x, y + y, z + z);
        let (xx, xy, xz) = (x * x2, x * y2, x * z2);
        let (yy, yz, zz) = (y * y2, y * z2, z * z2);
        let (wx, wy, wz) = (w * x2, w * y2, w * z2);
        let s = self.scale;
        Mat4::from_cols(
            Vec4::new(1.0 - (yy + zz), xy + wz, xz - wy, 0.0) * s.x,
            Vec4::new(xy - wz, 1.0 - (xx + zz), yz + wx, 0.0) * s.y,
            Vec4::new(xz + wy, yz - wx, 1.0 - (xx + yy), 0.0) * s.z,
            self.translation.extend(1.0),
        )
    }

    pub fn is_finite(&self) -> bool {
        self.translation.is_finite() && self.rotation.is_finite() && self.scale.is_finite()
    }
}
