//! The skinned-mesh model and linear blend skinning, the CPU reference: each vertex moved by
//! the weighted sum of its joints' matrices, each joint's model (or world) matrix times its
//! inverse bind matrix. [`SkinningJob`] runs over slices after checking them, as the other
//! jobs do; the GPU's skin pass is checked against it.

use glam::{Mat4, Vec2, Vec3};

use crate::error::{Error, Result};

/// An RGBA8 image, rows top to bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

impl Texture {
    /// The texel at texture coordinates `uv` (glTF: u right, v down from the top), nearest.
    pub fn texel(&self, uv: Vec2) -> [u8; 4] {
        let wrap = |v: f32| v - v.floor();
        let x = ((wrap(uv.x) * self.width as f32) as u32).min(self.width - 1);
        let y = ((wrap(uv.y) * self.height as f32) as u32).min(self.height - 1);
        let at = 4 * (y * self.width + x) as usize;
        [
            self.rgba[at],
            self.rgba[at + 1],
            self.rgba[at + 2],
            self.rgba[at + 3],
        ]
    }
}

/// A skinned triangle mesh, in the glTF's bind space.
#[derive(Debug, Clone)]
pub struct SkinnedMesh {
    pub positions: Vec<Vec3>,
    /// From the file, or smooth normals from the triangles when it has none.
    pub normals: Vec<Vec3>,
    /// Texture coordinates (zero when the file has none).
    pub uvs: Vec<Vec2>,
    /// Up to four skeleton joints (crowd's joint order) a vertex follows, and their weights,
    /// which sum to 1.
    pub joints: Vec<[u16; 4]>,
    pub weights: Vec<[f32; 4]>,
    /// Three a triangle, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
    /// For each skeleton joint, from the mesh's bind space to the joint's space: its inverse
    /// bind matrix, in crowd's units (identity for joints the skin does not list).
    pub inverse_bind: Vec<Mat4>,
    /// The material's base colour factor (linear RGBA).
    pub base_color: [f32; 4],
    pub texture: Option<Texture>,
    /// What was repaired on the way in, for the user.
    pub notes: Vec<String>,
}

impl Texture {
    /// The texture box-filtered down by a whole factor so that neither side exceeds
    /// `max_side` (for a device whose images are smaller), or `None` when it fits.
    pub fn fitted(&self, max_side: u32) -> Option<Texture> {
        let factor = self.width.max(self.height).div_ceil(max_side.max(1));
        if factor <= 1 {
            return None;
        }
        let (width, height) = (
            self.width.div_ceil(factor).max(1),
            self.height.div_ceil(factor).max(1),
        );
        let mut rgba = Vec::with_capacity((4 * width * height) as usize);
        for y in 0..height {
            for x in 0..width {
                let mut sum = [0u32; 4];
                let mut count = 0;
                for sy in y * factor..((y + 1) * factor).min(self.height) {
                    for sx in x * factor..((x + 1) * factor).min(self.width) {
                        let at = 4 * (sy * self.width + sx) as usize;
                        for (c, total) in sum.iter_mut().enumerate() {
                            *total += u32::from(self.rgba[at + c]);
                        }
                        count += 1;
                    }
                }
                rgba.extend(sum.map(|t| (t / count) as u8));
            }
        }
        Some(Texture {
            width,
            height,
            rgba,
        })
    }
}

/// The skinning matrix of each joint for a pose: `pose[j] * inverse_bind[j]`, from the mesh's
/// bind space to the pose's space (model space for model matrices, the world for an agent's).
pub fn joint_matrices(mesh: &SkinnedMesh, pose: &[Mat4]) -> Vec<Mat4> {
    pose.iter()
        .zip(&mesh.inverse_bind)
        .map(|(m, inverse_bind)| *m * *inverse_bind)
        .collect()
}

/// Skins vertices: each output position and unit normal is the input's moved by the weighted
/// sum of its four joints' skinning matrices ([`joint_matrices`]). [`SkinningJob::run`]
/// checks the slices first ([`SkinningJob::validate`]).
pub struct SkinningJob<'a> {
    pub positions: &'a [Vec3],
    pub normals: &'a [Vec3],
    pub joints: &'a [[u16; 4]],
    pub weights: &'a [[f32; 4]],
    /// One per joint the vertices may name.
    pub skinning: &'a [Mat4],
    pub out_positions: &'a mut [Vec3],
    pub out_normals: &'a mut [Vec3],
}

impl SkinningJob<'_> {
    /// Every per-vertex slice as long as the positions, and every joint a vertex names one of
    /// the skinning matrices.
    pub fn validate(&self) -> Result<()> {
        let vertices = self.positions.len();
        let lengths = [
            ("normals", self.normals.len()),
            ("joints", self.joints.len()),
            ("weights", self.weights.len()),
            ("out_positions", self.out_positions.len()),
            ("out_normals", self.out_normals.len()),
        ];
        if let Some((name, len)) = lengths.iter().find(|(_, len)| *len != vertices) {
            return Err(Error::Invalid(format!(
                "skinning: {len} {name} for {vertices} vertices"
            )));
        }
        let joints = self.skinning.len();
        if let Some((v, j)) = self.joints.iter().enumerate().find_map(|(v, js)| {
            js.iter()
                .find(|&&j| usize::from(j) >= joints)
                .map(|&j| (v, j))
        }) {
            return Err(Error::Invalid(format!(
                "skinning: vertex {v} follows joint {j}, but there are {joints} skinning matrices"
            )));
        }
        Ok(())
    }

    pub fn run(&mut self) -> Result<()> {
        self.validate()?;
        for v in 0..self.positions.len() {
            let (j, w) = (self.joints[v], self.weights[v]);
            let m = (0..4).fold(Mat4::ZERO, |sum, k| {
                sum + self.skinning[usize::from(j[k])] * w[k]
            });
            self.out_positions[v] = m.transform_point3(self.positions[v]);
            self.out_normals[v] = m.transform_vector3(self.normals[v]).normalize_or_zero();
        }
        Ok(())
    }
}

/// Every vertex's position and unit normal in the pose (`pose[j]`: joint j's matrix). A mesh
/// read by `asset::mesh` always fits its skeleton's pose; one that does not is an error.
pub fn skin(mesh: &SkinnedMesh, pose: &[Mat4]) -> Result<(Vec<Vec3>, Vec<Vec3>)> {
    let skinning = joint_matrices(mesh, pose);
    let vertices = mesh.positions.len();
    let (mut positions, mut normals) = (vec![Vec3::ZERO; vertices], vec![Vec3::ZERO; vertices]);
    SkinningJob {
        positions: &mesh.positions,
        normals: &mesh.normals,
        joints: &mesh.joints,
        weights: &mesh.weights,
        skinning: &skinning,
        out_positions: &mut positions,
        out_normals: &mut normals,
    }
    .run()?;
    Ok((positions, normals))
}
