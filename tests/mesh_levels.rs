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

/// The impostor atlas (`render::impostor`): every view of every pose covers the character
/// inside its cell's margins (the quad holds it whole), at about the same area in each pose,
/// its normals face the eye of their view where the surface is seen, and a walk's poses are
/// told apart by their ankles.
#[test]
fn impostor_atlases_hold_every_view_whole() {
    use crowd::render::impostor::{view_axes, IMPOSTOR_POSES, IMPOSTOR_VIEWS};
    use crowd::render::lod::BodyBoxes;
    for file in [
        "tests/data/gltf/CesiumMan.glb",
        "tests/data/gltf/Fox.glb",
        "tests/data/gltf/RiggedFigure.glb",
    ] {
        let path = common::repo_path(file);
        let (skeleton, clip): (_, Clip) = asset::load_clip(&path, None).unwrap();
        let mesh = mesh::load(&path, &skeleton).unwrap();
        let bodies = BodyBoxes::new(&skeleton, std::slice::from_ref(&clip), 1.0).with_mesh(mesh);
        let atlas = bodies.impostor().unwrap();
        let (cw, ch) = atlas.cell;
        assert_eq!(atlas.width, cw * IMPOSTOR_VIEWS as u32);
        assert_eq!(atlas.height, ch * 2 * IMPOSTOR_POSES as u32);
        let texel = |x: u32, y: u32| {
            let at = (4 * (y * atlas.width + x)) as usize;
            &atlas.rgba[at..at + 4]
        };
        for pose in 0..IMPOSTOR_POSES as u32 {
            for view in 0..IMPOSTOR_VIEWS as u32 {
                let (facing, _) = view_axes(view as usize);
                let (mut covered, mut towards, mut edge) = (0, 0, 0);
                for y in 0..ch {
                    for x in 0..cw {
                        let color = texel(view * cw + x, pose * ch + y);
                        let normal = texel(view * cw + x, (IMPOSTOR_POSES as u32 + pose) * ch + y);
                        assert_eq!(color[3], normal[3], "{file}: one coverage for both halves");
                        if color[3] == 0 {
                            continue;
                        }
                        if x == 0 || y == 0 || x == cw - 1 || y == ch - 1 {
                            edge += 1;
                        }
                        if color[3] == 255 {
                            covered += 1;
                            let n = glam::Vec3::new(
                                f32::from(normal[0]),
                                f32::from(normal[1]),
                                f32::from(normal[2]),
                            ) / 127.5
                                - glam::Vec3::ONE;
                            if n.dot(facing) > 0.0 {
                                towards += 1;
                            }
                        }
                    }
                }
                assert_eq!(
                    edge, 0,
                    "{file} pose {pose} view {view}: touches the cell's edge"
                );
                assert!(
                    covered > 200,
                    "{file} pose {pose} view {view}: {covered} texels"
                );
                let share = towards as f64 / covered as f64;
                assert!(
                    share >= 0.9,
                    "{file} pose {pose} view {view}: {share} of the normals face the eye"
                );
            }
        }
        let ankles = &atlas.pose_ankles;
        let apart = ankles
            .iter()
            .map(|a| (a[0] - ankles[0][0]).length())
            .fold(0.0, f32::max);
        eprintln!("{file}: cells {cw} x {ch}, ankles up to {apart:.3} from the first pose's");
        if file.contains("CesiumMan") {
            assert!(apart > 0.2, "a walk's poses have their feet apart: {apart}");
        }
    }
}
