//! The boxes a body is drawn as, as the GPU takes them: each level's boxes in one bones
//! buffer, each box's triangles as indices of its corners (quads at the far level), and the
//! obstacles' walls as boxes of their own.

use super::layout::GpuBone;
use super::lod::{BodyBoxes, Level};
use super::scene::{self, WallBox};

/// A box's 12 triangles as indices of its 8 corners (bit 0 of a corner is x, bit 1 y, bit 2
/// z), counter-clockwise seen from outside. Both triangles of a face start at that face's
/// provoking corner, which starts no other face's, so with flat shading the vertex shader
/// runs 8 times a box and each face keeps its own normal (`CORNER_NORMALS` in draw.wgsl).
pub const BOX_INDICES: [u16; 36] = box_indices();

/// An impostor quad's two triangles of its 4 corners (`impostor_vertex` in draw.wgsl).
const QUAD_INDICES: [u16; 6] = [0, 1, 2, 0, 2, 3];

/// The indices of one body at `level` of `boxes` boxes: each box's (at the far level each
/// quad's) triangles, its vertices numbered after the previous box's. A near or middle body is
/// one instance of them; far bodies, of only 8 vertices, are one instance together
/// ([`far_indices`]), as tiny instances waste a GPU's vertex batches.
fn body_indices(level: Level, boxes: usize) -> Vec<u32> {
    let (shape, corners) = match level {
        Level::Far => (&QUAD_INDICES[..], 4),
        _ => (&BOX_INDICES[..], 8),
    };
    (0..boxes as u32)
        .flat_map(|b| shape.iter().map(move |&i| b * corners + u32::from(i)))
        .collect()
}

/// The far level's indices for `agents` bodies of `boxes` quads: body `k`'s vertices follow
/// body `k - 1`'s.
fn far_indices(agents: usize, boxes: usize) -> Vec<u32> {
    let body = body_indices(Level::Far, boxes);
    let vertices = 4 * boxes as u32;
    (0..agents as u32)
        .flat_map(|k| body.iter().map(move |&i| k * vertices + i))
        .collect()
}

/// Each face's corners counter-clockwise from outside, its provoking corner first:
/// +x, -x, +y, -y, +z, -z.
const BOX_FACES: [[u16; 4]; 6] = [
    [1, 3, 7, 5],
    [0, 4, 6, 2],
    [3, 2, 6, 7],
    [5, 4, 0, 1],
    [6, 4, 5, 7],
    [2, 3, 1, 0],
];

const fn box_indices() -> [u16; 36] {
    let mut out = [0u16; 36];
    let mut face = 0;
    while face < 6 {
        let [a, b, c, d] = BOX_FACES[face];
        let triangles = [a, b, c, a, c, d];
        let mut k = 0;
        while k < 6 {
            out[6 * face + k] = triangles[k];
            k += 1;
        }
        face += 1;
    }
    out
}

/// Every drawn level's boxes in one list, and their indices in another.
pub struct LevelGeometry {
    pub bones: Vec<GpuBone>,
    pub indices: Vec<u32>,
    /// Per level: where its boxes start in `bones`, and how many a body has.
    pub level_boxes: [(u32, u32); 3],
    /// Per level: where its indices start in `indices`, and how many a body has.
    pub level_indices: [(u32, u32); 3],
}

impl LevelGeometry {
    /// The levels of `bodies`, for a crowd of `agents` (whose far bodies are one instance).
    pub fn new(bodies: &BodyBoxes, agents: usize) -> LevelGeometry {
        let mut bones: Vec<GpuBone> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut level_boxes = [(0, 0); 3];
        let mut level_indices = [(0, 0); 3];
        for level in Level::DRAWN {
            let boxes = bodies.level(level);
            level_boxes[level as usize] = (bones.len() as u32, boxes.len() as u32);
            let body = body_indices(level, boxes.len());
            level_indices[level as usize] = (indices.len() as u32, body.len() as u32);
            match level {
                Level::Far => indices.extend(far_indices(agents, boxes.len())),
                _ => indices.extend(body),
            }
            bones.extend(boxes.iter().map(|b| GpuBone {
                center: b.center.to_array(),
                joint: b.joint as u32,
                size: b.size.to_array(),
                pad: 0,
                rotation: b.rotation.to_array(),
                color: b.color,
            }));
        }
        // A mesh's impostor poses' ankles, after the far level's quad (draw.wgsl's
        // `character_vertex`).
        if let Some(atlas) = bodies.impostor() {
            let (left, right) = bodies.feet().unwrap_or((0, 0));
            bones.extend(atlas.pose_ankles.iter().map(|[l, r]| GpuBone {
                center: l.to_array(),
                joint: left as u32,
                size: r.to_array(),
                pad: right as u32,
                rotation: [0.0, 0.0, 0.0, 1.0],
                color: [0.0; 4],
            }));
        }
        LevelGeometry {
            bones,
            indices,
            level_boxes,
            level_indices,
        }
    }
}

/// The obstacles' walls as boxes in the world (joint 0 of nothing), in the wall colour.
pub fn wall_bones(walls: &[WallBox]) -> Vec<GpuBone> {
    walls
        .iter()
        .map(|w| GpuBone {
            center: w.center.to_array(),
            joint: 0,
            size: w.size.to_array(),
            pad: 0,
            rotation: glam::Quat::from_rotation_y(w.yaw).to_array(),
            color: scene::WALL,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn corner(c: u16) -> Vec3 {
        Vec3::new(
            f32::from(c & 1),
            f32::from((c >> 1) & 1),
            f32::from((c >> 2) & 1),
        ) - Vec3::splat(0.5)
    }

    /// CORNER_NORMALS as draw.wgsl defines it.
    fn shader_corner_normals() -> Vec<Vec3> {
        let wgsl = include_str!("../../shaders/draw.wgsl");
        let table = wgsl
            .split("const CORNER_NORMALS")
            .nth(1)
            .and_then(|rest| rest.split(");").next())
            .expect("draw.wgsl defines CORNER_NORMALS");
        table
            .split("vec3<f32>(")
            .skip(1)
            .map(|v| {
                let n: Vec<f32> = v
                    .split(')')
                    .next()
                    .unwrap()
                    .split(',')
                    .map(|x| x.trim().parse().unwrap())
                    .collect();
                Vec3::new(n[0], n[1], n[2])
            })
            .collect()
    }

    #[test]
    fn every_triangle_faces_out_and_starts_at_a_corner_with_its_normal() {
        let normals = shader_corner_normals();
        assert_eq!(normals.len(), 8);
        let mut provoking = Vec::new();
        for triangle in BOX_INDICES.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| corner(triangle[k]));
            let normal = (b - a).cross(c - a).normalize();
            // Outward: the normal points the way of the triangle's centre from the box's.
            assert!(normal.dot(a + b + c) > 0.0, "{triangle:?} faces in");
            assert_eq!(normals[triangle[0] as usize], normal, "{triangle:?}");
            provoking.push(triangle[0]);
        }
        provoking.dedup();
        let mut distinct = provoking.clone();
        distinct.sort();
        distinct.dedup();
        assert_eq!(
            distinct.len(),
            6,
            "one provoking corner per face: {provoking:?}"
        );
    }
}
