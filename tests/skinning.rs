//! glTF skinned meshes: what crowd reads (vertices, joints mapped onto its skeleton, weights,
//! inverse bind matrices, the base colour texture) and its CPU skinning, against an
//! independent reading of the same files with the gltf crate's own readers and scene graph.

mod common;

use std::path::PathBuf;

use crowd::anim::poses::model_poses;
use crowd::anim::skinning::{skin, SkinningJob};
use crowd::asset::import::ImportOptions;
use crowd::asset::load_clip_with;
use crowd::asset::mesh::{self, decode_image};
use glam::{Mat4, Quat, Vec2, Vec3};

fn data(rel: &str) -> PathBuf {
    common::repo_path(&format!("tests/data/{rel}"))
}

const FILES: &[(&str, Option<&str>)] = &[
    ("gltf/CesiumMan.glb", None),
    ("gltf/RiggedFigure.glb", None),
    ("gltf/Fox.glb", Some("Run")),
];

fn options(animation: Option<&str>) -> ImportOptions {
    ImportOptions {
        animation: animation.map(str::to_string),
        ..ImportOptions::default()
    }
}

#[test]
fn cpu_skinning_matches_the_gltf_scene_at_its_keys() {
    for (file, animation) in FILES {
        let path = data(file);
        let g = gltf::Gltf::open(&path).unwrap();
        let blob = g.blob.clone().unwrap();
        let doc = g.document;
        let buffers = [blob];
        let get = |b: gltf::Buffer| Some(&buffers[b.index()][..]);
        let anim = match animation {
            Some(name) => doc.animations().find(|a| a.name() == Some(*name)).unwrap(),
            None => doc.animations().next().unwrap(),
        };
        let (skeleton, clip) = load_clip_with(&path, None, &options(*animation)).unwrap();
        let ours = mesh::load(&path, &skeleton).unwrap();

        // The gltf crate's reading of the mesh and skin.
        let gltf_skin = doc.skins().next().unwrap();
        let inverse_bind: Vec<Mat4> = gltf_skin
            .reader(get)
            .read_inverse_bind_matrices()
            .unwrap()
            .map(|m| Mat4::from_cols_array_2d(&m))
            .collect();
        let skin_nodes: Vec<usize> = gltf_skin.joints().map(|j| j.index()).collect();
        let mut vertices: Vec<(Vec3, [u16; 4], [f32; 4])> = Vec::new();
        let mesh_node = doc.nodes().find(|n| n.skin().is_some()).unwrap();
        for primitive in mesh_node.mesh().unwrap().primitives() {
            let r = primitive.reader(get);
            let p: Vec<[f32; 3]> = r.read_positions().unwrap().collect();
            let j: Vec<[u16; 4]> = r.read_joints(0).unwrap().into_u16().collect();
            let w: Vec<[f32; 4]> = r.read_weights(0).unwrap().into_f32().collect();
            for v in 0..p.len() {
                vertices.push((Vec3::from(p[v]), j[v], w[v]));
            }
        }
        assert_eq!(ours.positions.len(), vertices.len(), "{file}");
        for (v, (p, _, w)) in vertices.iter().enumerate() {
            assert_eq!(ours.positions[v], *p, "{file} vertex {v}");
            let sum: f32 = w.iter().sum();
            for (read, theirs) in ours.weights[v].iter().zip(w) {
                assert!((read - theirs / sum).abs() < 1e-6, "{file} vertex {v}");
            }
        }

        let mut local: Vec<(Vec3, Quat, Vec3)> = doc
            .nodes()
            .map(|n| {
                let (t, r, s) = n.transform().decomposed();
                (Vec3::from(t), Quat::from_array(r), Vec3::from(s))
            })
            .collect();
        let channels: Vec<_> = anim
            .channels()
            .map(|c| {
                let reader = c.reader(get);
                let times: Vec<f32> = reader.read_inputs().unwrap().collect();
                (
                    c.target().node().index(),
                    reader.read_outputs().unwrap(),
                    times,
                )
            })
            .collect();
        let keys = channels[0].2.clone();
        let mut checked = 0;
        for k in [0, keys.len() / 3, keys.len() - 1] {
            for (node, outputs, times) in &channels {
                assert_eq!(times[k], keys[k], "{file}: channels keyed apart");
                common::set_to_key(&mut local[*node], outputs, k);
            }
            let joint_matrices: Vec<Mat4> = skin_nodes
                .iter()
                .zip(&inverse_bind)
                .map(|(&node, ib)| common::world_matrix(&doc, &local, node) * *ib)
                .collect();
            let pose = &model_poses(&skeleton, &clip, &[keys[k]])[0];
            let (positions, _) = skin(&ours, pose).unwrap();
            for (v, (p, j, w)) in vertices.iter().enumerate() {
                let sum: f32 = w.iter().sum();
                let m = (0..4).fold(Mat4::ZERO, |m, i| {
                    m + joint_matrices[j[i] as usize] * (w[i] / sum)
                });
                let want = m.transform_point3(*p);
                let error = (positions[v] - want).length();
                assert!(
                    error <= 1e-5 * (1.0 + want.length()),
                    "{file} key {k} vertex {v}: {} against {want} ({error})",
                    positions[v]
                );
                checked += 1;
            }
        }
        eprintln!("{file}: {checked} skinned vertices match");
    }
}

#[test]
fn textures_are_decoded_where_the_file_has_them() {
    let (skeleton, _) =
        load_clip_with(&data("gltf/CesiumMan.glb"), None, &ImportOptions::default()).unwrap();
    let cesium = mesh::load(&data("gltf/CesiumMan.glb"), &skeleton).unwrap();
    let texture = cesium
        .texture
        .as_ref()
        .expect("CesiumMan has a JPEG texture");
    assert!(texture.width >= 256 && texture.height >= 256);
    assert_eq!(
        texture.rgba.len(),
        (4 * texture.width * texture.height) as usize
    );
    assert_eq!(cesium.indices.len() % 3, 0);
    assert!(cesium
        .normals
        .iter()
        .all(|n| (n.length() - 1.0).abs() < 1e-4));

    let (skeleton, _) = load_clip_with(&data("gltf/Fox.glb"), None, &options(Some("Run"))).unwrap();
    let fox = mesh::load(&data("gltf/Fox.glb"), &skeleton).unwrap();
    assert!(fox.texture.is_some(), "the Fox has a PNG texture");
    assert!(
        fox.notes.iter().any(|n| n.contains("no normals")),
        "{:?}",
        fox.notes
    );
    assert!(fox.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-4));

    let (skeleton, _) = load_clip_with(
        &data("gltf/RiggedFigure.glb"),
        None,
        &ImportOptions::default(),
    )
    .unwrap();
    let figure = mesh::load(&data("gltf/RiggedFigure.glb"), &skeleton).unwrap();
    assert!(figure.texture.is_none());
    assert_eq!(figure.base_color, [0.8, 0.8, 0.8, 1.0]);
}

#[test]
fn a_texel_is_read_where_its_coordinates_put_it() {
    // A 2x2 PNG: red, green / blue, white.
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, 2, 2);
        encoder.set_color(png::ColorType::Rgb);
        let mut writer = encoder.write_header().unwrap();
        writer
            .write_image_data(&[255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255])
            .unwrap();
    }
    let t = decode_image(&bytes).unwrap();
    assert_eq!(t.texel(Vec2::new(0.25, 0.25)), [255, 0, 0, 255]);
    assert_eq!(t.texel(Vec2::new(0.75, 0.25)), [0, 255, 0, 255]);
    assert_eq!(t.texel(Vec2::new(0.25, 0.75)), [0, 0, 255, 255]);
    assert_eq!(t.texel(Vec2::new(1.75, -0.25)), [255, 255, 255, 255]);
    assert!(decode_image(b"GIF89a")
        .unwrap_err()
        .contains("neither PNG nor JPEG"));
}

#[test]
fn meshes_crowd_cannot_draw_give_clear_errors_and_odd_weights_a_note() {
    let dir = common::temp_dir("bad-mesh");
    let original = std::fs::read(data("gltf/RiggedFigure.glb")).unwrap();
    let (json, bin) = common::glb_parts(&original);
    let path = data("gltf/RiggedFigure.glb");
    let (skeleton, _) = load_clip_with(&path, None, &ImportOptions::default()).unwrap();
    let error_of = |json: &serde_json::Value, name: &str| {
        let file = dir.join(name);
        std::fs::write(&file, common::glb_of(json, &bin)).unwrap();
        let message = mesh::load(&file, &skeleton).unwrap_err().to_string();
        assert!(
            message.contains(name),
            "the message names the file: {message}"
        );
        message
    };
    let mut two_skins = json.clone();
    let skin = two_skins["skins"][0].clone();
    two_skins["skins"].as_array_mut().unwrap().push(skin);
    assert!(error_of(&two_skins, "two_skins.glb").contains("2 skins"));
    let mut morph = json.clone();
    morph["meshes"][0]["primitives"][0]["targets"] = serde_json::json!([{ "POSITION": 3 }]);
    assert!(error_of(&morph, "morph.glb").contains("morph targets"));
    let mut unskinned = json.clone();
    for node in unskinned["nodes"].as_array_mut().unwrap() {
        node.as_object_mut().unwrap().remove("skin");
    }
    assert!(error_of(&unskinned, "unskinned.glb").contains("--look boxes"));

    // Weights of 0.5 in all: renormalised, with a note that says so.
    let mut figure = mesh::load(&path, &skeleton).unwrap();
    assert!(figure.notes.is_empty(), "{:?}", figure.notes);
    let weights_view = json["accessors"][4]["bufferView"].as_u64().unwrap() as usize;
    let view = &json["bufferViews"][weights_view];
    let (offset, length) = (
        view["byteOffset"].as_u64().unwrap_or(0) as usize,
        view["byteLength"].as_u64().unwrap() as usize,
    );
    let mut halved = bin.clone();
    for w in halved[offset..offset + length].chunks_exact_mut(4) {
        let value = f32::from_le_bytes(w.try_into().unwrap());
        w.copy_from_slice(&(value * 0.5).to_le_bytes());
    }
    let file = dir.join("half_weights.glb");
    std::fs::write(&file, common::glb_of(&json, &halved)).unwrap();
    let repaired = mesh::load(&file, &skeleton).unwrap();
    assert!(
        repaired.notes.iter().any(|n| n.contains("renormalised")),
        "{:?}",
        repaired.notes
    );
    figure.notes.clear();
    for (a, b) in figure.weights.iter().zip(&repaired.weights) {
        for k in 0..4 {
            assert!((a[k] - b[k]).abs() < 1e-6);
        }
    }
}

#[test]
fn the_skinning_job_refuses_slices_that_do_not_fit() {
    let positions = [Vec3::X, Vec3::Y];
    let normals = [Vec3::Z, Vec3::Z];
    let weights = [[1.0, 0.0, 0.0, 0.0]; 2];
    let skinning = [Mat4::from_translation(Vec3::new(0.0, 2.0, 0.0))];
    let (mut out_positions, mut out_normals) = ([Vec3::ZERO; 2], [Vec3::ZERO; 2]);
    let mut job = |joints: &[[u16; 4]], vertices: usize| {
        SkinningJob {
            positions: &positions[..vertices],
            normals: &normals,
            joints,
            weights: &weights,
            skinning: &skinning,
            out_positions: &mut out_positions,
            out_normals: &mut out_normals,
        }
        .run()
        .map_err(|e| e.to_string())
    };
    let too_few = job(&[[0; 4]; 2], 1).unwrap_err();
    assert!(too_few.contains("2 normals for 1 vertices"), "{too_few}");
    let past_the_end = job(&[[0; 4], [0, 1, 0, 0]], 2).unwrap_err();
    assert!(
        past_the_end.contains("vertex 1 follows joint 1, but there are 1 skinning matrices"),
        "{past_the_end}"
    );
    job(&[[0; 4]; 2], 2).unwrap();
    assert_eq!(
        out_positions,
        [Vec3::new(1.0, 2.0, 0.0), Vec3::new(0.0, 3.0, 0.0)]
    );
    assert_eq!(out_normals, [Vec3::Z; 2]);
}
