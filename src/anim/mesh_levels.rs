//! A skinned mesh's levels of detail: the triangles of a simplified mesh over the same vertices
//! (meshoptimizer's attribute-aware simplifier), so that skin weights, joints and texture
//! coordinates stay those of the full mesh and a level is only another index range. The
//! simplifier may collapse across texture seams (its permissive mode): a seam's texture
//! coordinates are weighed like any others', and a body of at most 64 px shows no seam's
//! smear, where keeping every seam left CesiumMan twice the vertices.

use super::skinning::SkinnedMesh;

/// The largest on-screen height, in pixels, of a body drawn at the middle level
/// (`render::lod::LodSettings`'s near threshold, 64 px by default).
pub const MIDDLE_LEVEL_PIXELS: f32 = 64.0;

/// How much a texture coordinate and a normal count against position, in the simplifier's
/// error (meshoptimizer weighs attributes against the mesh's extent, 1).
const UV_WEIGHT: f32 = 0.5;
const NORMAL_WEIGHT: f32 = 0.25;

/// The triangles of `mesh` simplified so that no surface moves by more than `error` of the
/// mesh's extent (meshoptimizer's relative error), over the same vertices.
pub fn simplified_indices(mesh: &SkinnedMesh, error: f32) -> Vec<u32> {
    // Vertices split only by their normals (flat-shaded meshes such as the Fox have three a
    // triangle) are one to the simplifier: each stands for the first of its position and
    // texture coordinate, whose skin is the same; texture seams stay split.
    let mut first = std::collections::HashMap::new();
    let welded: Vec<u32> = mesh
        .positions
        .iter()
        .zip(&mesh.uvs)
        .enumerate()
        .map(|(k, (p, uv))| {
            let key = (
                p.to_array().map(f32::to_bits),
                uv.to_array().map(f32::to_bits),
            );
            *first.entry(key).or_insert(k as u32)
        })
        .collect();
    let shadow: Vec<u32> = mesh.indices.iter().map(|&i| welded[i as usize]).collect();
    let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
    let Ok(adapter) = meshopt::VertexDataAdapter::new(bytemuck::cast_slice(&positions), 12, 0)
    else {
        return shadow;
    };
    let attributes: Vec<f32> = mesh
        .uvs
        .iter()
        .zip(&mesh.normals)
        .flat_map(|(uv, n)| [uv.x, uv.y, n.x, n.y, n.z])
        .collect();
    let weights = [
        UV_WEIGHT,
        UV_WEIGHT,
        NORMAL_WEIGHT,
        NORMAL_WEIGHT,
        NORMAL_WEIGHT,
    ];
    let unlocked = vec![false; mesh.positions.len()];
    meshopt::simplify_with_attributes_and_locks(
        &shadow,
        &adapter,
        &attributes,
        &weights,
        5 * std::mem::size_of::<f32>(),
        &unlocked,
        0,
        error,
        meshopt::SimplifyOptions::Permissive,
        None,
    )
}

/// The middle level's triangles: an error of half a pixel at the level's largest height, so
/// that its silhouettes stay within a pixel of the full mesh's.
pub fn middle_level(mesh: &SkinnedMesh) -> Vec<u32> {
    simplified_indices(mesh, 0.5 / MIDDLE_LEVEL_PIXELS)
}
