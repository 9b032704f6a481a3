//! Linear blend skinning, the CPU reference: each vertex moved by the weighted sum of its
//! joints' matrices, each joint's model (or world) matrix times its inverse bind matrix.

use glam::{Mat4, Vec3};

use crate::asset::mesh::SkinnedMesh;

/// The skinning matrix of each joint for a pose: `pose[j] * inverse_bind[j]`, from the mesh's
/// bind space to the pose's space (model space for model matrices, the world for an agent's).
pub fn joint_matrices(mesh: &SkinnedMesh, pose: &[Mat4]) -> Vec<Mat4> {
    pose.iter()
        .zip(&mesh.inverse_bind)
        .map(|(m, inverse_bind)| *m * *inverse_bind)
        .collect()
}

/// Every vertex's position and unit normal in the pose (`pose[j]`: joint j's matrix).
pub fn skin(mesh: &SkinnedMesh, pose: &[Mat4]) -> (Vec<Vec3>, Vec<Vec3>) {
    let skinning = joint_matrices(mesh, pose);
    let blended = |v: usize| {
        let (j, w) = (mesh.joints[v], mesh.weights[v]);
        (0..4).fold(Mat4::ZERO, |sum, k| sum + skinning[j[k] as usize] * w[k])
    };
    (0..mesh.positions.len())
        .map(|v| {
            let m = blended(v);
            (
                m.transform_point3(mesh.positions[v]),
                m.transform_vector3(mesh.normals[v]).normalize_or_zero(),
            )
        })
        .unzip()
}
