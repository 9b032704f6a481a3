//! Impostors from the character: a skinned mesh drawn at load, on the CPU, into a small atlas
//! from [`IMPOSTOR_VIEWS`] directions around it in each of [`IMPOSTOR_POSES`] poses of its
//! first clip, so that a far body is one camera-facing quad showing the character's own
//! silhouette, texture and shading in the nearest view and pose. Each cell holds the texture's
//! colour and, in the atlas's lower half, the surface's normal in the model's frame, so that
//! the draw lights the quad per pixel as the mesh is lit (`character_fragment` in draw.wgsl).
//! Plain data and arithmetic, like `render::lod`.

use glam::{Vec2, Vec3};

use crate::anim::skinning::SkinnedMesh;

/// Directions the atlas sees the character from, evenly round its vertical axis (22.5 degrees
/// apart: a far body is seen at most 11.25 degrees off a baked view).
pub const IMPOSTOR_VIEWS: usize = 16;

/// Poses of the first clip the atlas holds, evenly over its duration: a walk's two strides
/// and the moments between them.
pub const IMPOSTOR_POSES: usize = 4;

/// A cell's height in texels: more than twice the largest body the far level draws
/// ([`crate::render::lod::LodSettings::MESH`], 40 px), so that its texels are minified.
pub const CELL_HEIGHT: u32 = 96;

/// Empty texels round each cell, so that filtering never reaches a neighbour's.
const MARGIN: u32 = 2;

/// Samples per texel along each side: coverage and colour are averaged over 2 x 2.
const SUPERSAMPLE: u32 = 2;

/// The atlas and the quad it is drawn on.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpostorAtlas {
    /// RGBA8, rows top to bottom: [`IMPOSTOR_POSES`] rows of [`IMPOSTOR_VIEWS`] colour cells
    /// (premultiplied by coverage, in alpha), then as many rows of normal cells (model frame,
    /// `0.5 + 0.5 n`, premultiplied alike).
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
    /// One cell's size in texels.
    pub cell: (u32, u32),
    /// The quad, in the model's frame at rest (y up): its centre and its width and height,
    /// margins included. Every view's cell maps onto it whole.
    pub center: Vec3,
    pub size: Vec2,
    /// Each pose's ankles (left, right) in the same frame: the draw picks the pose whose
    /// ankles are nearest a body's.
    pub pose_ankles: Vec<[Vec3; 2]>,
}

/// A posed mesh in the model's frame: vertex positions and normals (`anim::skinning::skin`).
pub struct PosedMesh {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
}

impl ImpostorAtlas {
    /// Draws `poses` of `mesh` (at most [`IMPOSTOR_POSES`], the last repeated to fill) with
    /// their ankles, orthographically, from each view. `color(uv)` is the texture's RGBA at a
    /// texture coordinate.
    pub fn bake(
        mesh: &SkinnedMesh,
        poses: &[(PosedMesh, [Vec3; 2])],
        color: impl Fn(Vec2) -> [u8; 4],
    ) -> ImpostorAtlas {
        assert!(!poses.is_empty(), "a pose to draw");
        // One quad for every view and pose: centred on the vertices' box, as wide as the
        // farthest vertex from its vertical axis either way.
        let all = || poses.iter().flat_map(|(p, _)| p.positions.iter().copied());
        let (lo, hi) = all().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p), hi.max(p))
        });
        let center = (lo + hi) / 2.0;
        let half_width = all()
            .map(|p| Vec2::new(p.x - center.x, p.z - center.z).length())
            .fold(1e-6, f32::max);
        let body = Vec2::new(2.0 * half_width, (hi.y - lo.y).max(1e-6));
        let inner_height = CELL_HEIGHT - 2 * MARGIN;
        let inner_width = ((inner_height as f32 * body.x / body.y).ceil() as u32).max(2);
        let cell = (inner_width + 2 * MARGIN, CELL_HEIGHT);
        let size = Vec2::new(
            body.x * cell.0 as f32 / inner_width as f32,
            body.y * cell.1 as f32 / inner_height as f32,
        );
        let width = cell.0 * IMPOSTOR_VIEWS as u32;
        let height = cell.1 * 2 * IMPOSTOR_POSES as u32;
        let mut rgba = vec![0u8; (4 * width * height) as usize];
        for p in 0..IMPOSTOR_POSES {
            let posed = &poses[p.min(poses.len() - 1)].0;
            for view in 0..IMPOSTOR_VIEWS {
                let (colors, normals) = draw_view(mesh, posed, view, center, size, cell, &color);
                let origin = (view as u32 * cell.0, p as u32 * cell.1);
                let normal_row = (IMPOSTOR_POSES + p) as u32 * cell.1;
                for y in 0..cell.1 {
                    for x in 0..cell.0 {
                        let k = (y * cell.0 + x) as usize;
                        let at = |row: u32| (4 * ((row + y) * width + origin.0 + x)) as usize;
                        rgba[at(origin.1)..at(origin.1) + 4].copy_from_slice(&colors[k]);
                        rgba[at(normal_row)..at(normal_row) + 4].copy_from_slice(&normals[k]);
                    }
                }
            }
        }
        ImpostorAtlas {
            width,
            height,
            rgba,
            cell,
            center,
            size,
            pose_ankles: (0..IMPOSTOR_POSES)
                .map(|p| poses[p.min(poses.len() - 1)].1)
                .collect(),
        }
    }
}

/// The direction view `view` looks from (from the body towards the eye) and its right, in the
/// model's frame: the draw's `facing` and `right` (draw.wgsl).
pub fn view_axes(view: usize) -> (Vec3, Vec3) {
    let angle = std::f32::consts::TAU * view as f32 / IMPOSTOR_VIEWS as f32;
    let facing = Vec3::new(angle.sin(), 0.0, angle.cos());
    (facing, Vec3::new(facing.z, 0.0, -facing.x))
}

/// One cell: the posed mesh drawn orthographically from `view`, the quad (`center`, `size`)
/// filling it, nearest surface kept; each texel the mean of its samples, premultiplied by the
/// share of them covered.
fn draw_view(
    mesh: &SkinnedMesh,
    posed: &PosedMesh,
    view: usize,
    center: Vec3,
    size: Vec2,
    cell: (u32, u32),
    color: &impl Fn(Vec2) -> [u8; 4],
) -> (Vec<[u8; 4]>, Vec<[u8; 4]>) {
    let (facing, right) = view_axes(view);
    let (sw, sh) = (cell.0 * SUPERSAMPLE, cell.1 * SUPERSAMPLE);
    // Sample space: x right, y down, in samples; depth towards the eye.
    let project = |p: Vec3| {
        let d = p - center;
        Vec3::new(
            (d.dot(right) / size.x + 0.5) * sw as f32,
            (0.5 - d.y / size.y) * sh as f32,
            d.dot(facing),
        )
    };
    let screen: Vec<Vec3> = posed.positions.iter().map(|&p| project(p)).collect();
    let samples = (sw * sh) as usize;
    let mut depth = vec![f32::NEG_INFINITY; samples];
    // Per sample: the triangle and barycentric weights of its nearest surface.
    let mut hit: Vec<Option<(usize, Vec3)>> = vec![None; samples];
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        let [a, b, c] = [0, 1, 2].map(|k| screen[tri[k] as usize]);
        let area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if area.abs() < 1e-12 {
            continue;
        }
        let x0 = a.x.min(b.x).min(c.x).floor().max(0.0) as u32;
        let x1 = (a.x.max(b.x).max(c.x).ceil() as u32).min(sw);
        let y0 = a.y.min(b.y).min(c.y).floor().max(0.0) as u32;
        let y1 = (a.y.max(b.y).max(c.y).ceil() as u32).min(sh);
        for y in y0..y1 {
            for x in x0..x1 {
                let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                let edge = |p: Vec3, q: Vec3| (q.x - p.x) * (py - p.y) - (q.y - p.y) * (px - p.x);
                let w = Vec3::new(edge(b, c), edge(c, a), edge(a, b)) / area;
                if w.min_element() < 0.0 {
                    continue;
                }
                let z = w.x * a.z + w.y * b.z + w.z * c.z;
                let k = (y * sw + x) as usize;
                if z > depth[k] {
                    depth[k] = z;
                    hit[k] = Some((t, w));
                }
            }
        }
    }
    let texels = (cell.0 * cell.1) as usize;
    let (mut colors, mut normals) = (vec![[0u8; 4]; texels], vec![[0u8; 4]; texels]);
    let n = SUPERSAMPLE * SUPERSAMPLE;
    for ty in 0..cell.1 {
        for tx in 0..cell.0 {
            let (mut rgb, mut normal, mut covered) = (Vec3::ZERO, Vec3::ZERO, 0u32);
            for sy in 0..SUPERSAMPLE {
                for sx in 0..SUPERSAMPLE {
                    let k = ((ty * SUPERSAMPLE + sy) * sw + tx * SUPERSAMPLE + sx) as usize;
                    let Some((t, w)) = hit[k] else {
                        continue;
                    };
                    let v = [0, 1, 2].map(|i| mesh.indices[3 * t + i] as usize);
                    let uv = mesh.uvs[v[0]] * w.x + mesh.uvs[v[1]] * w.y + mesh.uvs[v[2]] * w.z;
                    let c = color(uv);
                    rgb += Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32) / 255.0;
                    let nv = posed.normals[v[0]] * w.x
                        + posed.normals[v[1]] * w.y
                        + posed.normals[v[2]] * w.z;
                    normal += nv.normalize_or_zero();
                    covered += 1;
                }
            }
            if covered == 0 {
                continue;
            }
            let alpha = covered as f32 / n as f32;
            let rgb = rgb / covered as f32;
            let normal = normal.normalize_or(facing) * 0.5 + Vec3::splat(0.5);
            let byte = |v: f32| (v * alpha * 255.0).round().clamp(0.0, 255.0) as u8;
            let k = (ty * cell.0 + tx) as usize;
            colors[k] = [byte(rgb.x), byte(rgb.y), byte(rgb.z), byte(1.0)];
            normals[k] = [byte(normal.x), byte(normal.y), byte(normal.z), byte(1.0)];
        }
    }
    (colors, normals)
}
