//! A skinned mesh's simplified levels (meshoptimizer, `anim::mesh_levels`): no more triangles
//! than the mesh over the same vertices (CesiumMan's middle level under a third of them),
//! every index in range, every vertex they use weighted to 1.

mod common;

use crowd::anim::clip::Clip;
use crowd::anim::mesh_levels::{middle_level, simplified_indices};
use crowd::asset::{self, mesh};

#[test]
fn simplified_levels_keep_their_vertices_and_weights() {
    for file in [
        "tests/data/gltf/CesiumMan.glb",
        "tests/data/gltf/Fox.glb",
        "tests/data/gltf/RiggedFigure.glb",
    ] {
        let path = common::repo_path(file);
        let (skeleton, _): (_, Clip) = asset::load_clip(&path, None).unwrap();
        let mesh = mesh::load(&path, &skeleton).unwrap();
        let full = mesh.indices.len() / 3;
        for (what, indices) in [
            ("middle", middle_level(&mesh)),
            ("1%", simplified_indices(&mesh, 0.01)),
            ("5%", simplified_indices(&mesh, 0.05)),
        ] {
            let used: std::collections::BTreeSet<u32> = indices.iter().copied().collect();
            eprintln!(
                "{file} {what}: {} of {full} triangles, {} of {} vertices",
                indices.len() / 3,
                used.len(),
                mesh.positions.len()
            );
            assert_eq!(indices.len() % 3, 0);
            assert!(
                indices.len() / 3 <= full,
                "{file} {what}: more triangles than the mesh"
            );
            assert!(!indices.is_empty(), "{file} {what}: no triangles left");
            if file.contains("CesiumMan") {
                assert!(
                    used.len() * 3 < mesh.positions.len(),
                    "{file} {what}: {} of {} vertices",
                    used.len(),
                    mesh.positions.len()
                );
            }
            for &v in &used {
                let v = v as usize;
                assert!(
                    v < mesh.positions.len(),
                    "{file} {what}: index {v} out of range"
                );
                let sum: f32 = mesh.weights[v].iter().sum();
                assert!(
                    (sum - 1.0).abs() < 1e-5,
                    "{file} {what}: vertex {v} weighs {sum}"
                );
            }
        }
    }
}
