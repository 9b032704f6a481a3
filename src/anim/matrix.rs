//! The plain 3x4 joint matrix: what the compute shader writes, the draw pass and the fast CPU
//! path read, and the CPU reference is compared with.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec4};

/// The top three rows of a joint's world matrix, as the compute shader writes them and the
/// render pass reads them.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct JointMatrix {
    pub rows: [[f32; 4]; 3],
}

impl JointMatrix {
    pub fn to_mat4(&self) -> Mat4 {
        Mat4::from_cols(
            Vec4::from(self.rows[0]),
            Vec4::from(self.rows[1]),
            Vec4::from(self.rows[2]),
            Vec4::W,
        )
        .transpose()
    }

    pub fn from_mat4(m: &Mat4) -> JointMatrix {
        let t = m.transpose();
        JointMatrix {
            rows: [t.x_axis.into(), t.y_axis.into(), t.z_axis.into()],
        }
    }
}
