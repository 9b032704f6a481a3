//! glTF export: the files read back with the `gltf` crate (an importer crowd does not share
//! with the exporter's writing), every joint's world matrix at every frame rebuilt from the
//! nodes and the animation's samples, against the CPU reference's. Bad exports fail cleanly.
//! (`make export-check` also runs the Khronos validator and three.js on an export.)

mod common;

use std::path::Path;

use glam::{Mat4, Quat, Vec3};

use crowd::anim::crowd::{Crowd, CrowdConfig};
use crowd::asset::export::ExportCrowd;
use crowd::asset::gltf_export::GltfExport;
use crowd::asset::{self, SHIPPED_CLIPS};
use crowd::render::crowd_scene::{CpuScene, CrowdScene};
use crowd::sim::scenario::Simulation;

const FPS: f32 = 30.0;

fn clip_scene(humans: usize) -> CrowdScene {
    let (skeleton, clips) = asset::load_clips(SHIPPED_CLIPS).unwrap();
    CrowdScene::Clips(Crowd::generate(skeleton, clips, &CrowdConfig::new(humans, 7)).unwrap())
}

fn scenario_scene(name: &str, agents: usize) -> CrowdScene {
    let file = asset::scenario::load(&asset::scenario_path(name)).unwrap();
    let mut sim = Simulation::new(&file.scenario.with_agents(agents), 1).unwrap();
    let set = asset::gait::load(
        &common::repo_path(asset::SHIPPED_GAIT),
        &asset::import::ImportOptions::default(),
    )
    .unwrap();
    sim.with_bodies(set.skeleton, set.clips, set.gait).unwrap();
    CrowdScene::Scenario(Box::new(sim))
}

/// Exports `frames` frames of `scene` to `path`; returns the CPU's matrices of every frame.
fn export(scene: CrowdScene, frames: usize, path: &Path) -> Vec<Vec<Mat4>> {
    let crowd = scene.export_crowd("test".into(), None, frames, FPS);
    let mut cpu = CpuScene::new(scene);
    let mut all = vec![cpu.frame(0.0).unwrap()];
    let mut file = GltfExport::create(path, &crowd, &all[0], None).unwrap();
    for f in 1..frames {
        all.push(cpu.frame(f as f32 / FPS).unwrap());
        file.push_frame(&all[f]).unwrap();
    }
    file.finish().unwrap();
    all
}

/// The document and its buffers: a .glb's binary chunk, or the files its URIs name.
fn open(path: &Path) -> (gltf::Document, Vec<Vec<u8>>) {
    let gltf::Gltf { document, blob } =
        gltf::Gltf::from_slice(&std::fs::read(path).unwrap()).unwrap();
    let buffers = document
        .buffers()
        .map(|b| match b.source() {
            gltf::buffer::Source::Bin => blob.clone().expect("a .glb's binary chunk"),
            gltf::buffer::Source::Uri(uri) => std::fs::read(path.with_file_name(uri)).unwrap(),
        })
        .collect();
    (document, buffers)
}

/// Every agent's joint world matrices at every frame, as the file's nodes and samples say.
fn read_back(path: &Path, agents: usize, joints: &[String], frames: usize) -> Vec<Vec<Mat4>> {
    let (document, buffers) = open(path);
    let nodes: Vec<gltf::Node> = document.nodes().collect();
    let mut parent = vec![None; nodes.len()];
    for node in &nodes {
        for child in node.children() {
            parent[child.index()] = Some(node.index());
        }
    }
    // Each node's local transform at each frame: its own, where a channel sets a part.
    let mut locals: Vec<Vec<(Vec3, Quat, Vec3)>> = nodes
        .iter()
        .map(|n| {
            let (t, r, s) = n.transform().decomposed();
            vec![(Vec3::from(t), Quat::from_array(r), Vec3::from(s)); frames]
        })
        .collect();
    let animation = document.animations().next().expect("an animation");
    for channel in animation.channels() {
        let reader = channel.reader(|b| Some(&buffers[b.index()]));
        let times: Vec<f32> = reader.read_inputs().unwrap().collect();
        assert!(times.len() <= frames && times[0] == 0.0);
        // Where frame f lies between the channel's keys: the key before and the fraction.
        let at = |f: usize| {
            let t = f as f32 / FPS;
            let k = times
                .partition_point(|&x| x <= t + 1e-6)
                .clamp(1, times.len())
                - 1;
            match times.get(k + 1) {
                Some(&next) => (k, ((t - times[k]) / (next - times[k])).clamp(0.0, 1.0)),
                None => (k, 0.0),
            }
        };
        let node = channel.target().node().index();
        match reader.read_outputs().unwrap() {
            gltf::animation::util::ReadOutputs::Translations(values) => {
                let v: Vec<Vec3> = values.map(Vec3::from).collect();
                for (f, local) in locals[node].iter_mut().enumerate() {
                    let (k, s) = at(f);
                    local.0 = v[k].lerp(v[(k + 1).min(v.len() - 1)], s);
                }
            }
            gltf::animation::util::ReadOutputs::Rotations(values) => {
                let v: Vec<Quat> = values.into_f32().map(Quat::from_array).collect();
                for (f, local) in locals[node].iter_mut().enumerate() {
                    let (k, s) = at(f);
                    local.1 = v[k].slerp(v[(k + 1).min(v.len() - 1)], s);
                }
            }
            _ => panic!("only translation and rotation channels"),
        }
    }
    let world = |node: usize, f: usize| {
        let mut m = Mat4::IDENTITY;
        let mut at = Some(node);
        while let Some(n) = at {
            let (t, r, s) = locals[n][f];
            m = Mat4::from_scale_rotation_translation(s, r, t) * m;
            at = parent[n];
        }
        m
    };
    let index = |agent: usize, joint: &str| {
        nodes
            .iter()
            .position(|n| n.name() == Some(&format!("agent {agent} {joint}")))
            .unwrap_or_else(|| panic!("no node for agent {agent}'s {joint}"))
    };
    let joint_nodes: Vec<usize> = (0..agents)
        .flat_map(|a| joints.iter().map(move |j| (a, j)))
        .map(|(a, j)| index(a, j))
        .collect();
    (0..frames)
        .map(|f| joint_nodes.iter().map(|&n| world(n, f)).collect())
        .collect()
}

fn assert_close(expected: &[Vec<Mat4>], got: &[Vec<Mat4>], what: &str) {
    for (f, (e, g)) in expected.iter().zip(got).enumerate() {
        for (k, (a, b)) in e.iter().zip(g).enumerate() {
            let scale = 1.0 + a.w_axis.truncate().length();
            let d = (*a - *b)
                .abs()
                .to_cols_array()
                .into_iter()
                .fold(0.0, f32::max)
                / scale;
            assert!(d <= 1e-4, "{what}: frame {f}, matrix {k}: {a} against {b}");
        }
    }
}

/// The largest distance between a joint's position in `expected` and in `got`, metres.
fn worst_position(expected: &[Vec<Mat4>], got: &[Vec<Mat4>]) -> f32 {
    expected
        .iter()
        .zip(got)
        .flat_map(|(e, g)| e.iter().zip(g))
        .map(|(a, b)| (a.w_axis - b.w_axis).truncate().length())
        .fold(0.0, f32::max)
}

fn joint_names(scene: &CrowdScene) -> Vec<String> {
    scene
        .skeleton()
        .joints()
        .iter()
        .map(|j| j.name.clone())
        .collect()
}

#[test]
fn a_clip_crowd_reads_back_from_glb_as_the_cpu_animates_it() {
    let dir = common::temp_dir("export-clips");
    let path = dir.join("clips.glb");
    let scene = clip_scene(12);
    let joints = joint_names(&scene);
    let expected = export(scene, 20, &path);
    let got = read_back(&path, 12, &joints, 20);
    assert_close(&expected, &got, "clips.glb");
}

#[test]
fn a_scenario_with_bodies_and_walls_reads_back_from_gltf_and_bin() {
    let dir = common::temp_dir("export-scenario");
    let path = dir.join("bottleneck.gltf");
    let scene = scenario_scene("bottleneck", 20);
    assert!(!scene.walls().is_empty());
    let joints = joint_names(&scene);
    let expected = export(scene, 15, &path);
    assert!(dir.join("bottleneck.bin").is_file());
    let got = read_back(&path, 20, &joints, 15);
    assert_close(&expected, &got, "bottleneck.gltf");
    let (document, _) = open(&path);
    let walls = document
        .nodes()
        .filter(|n| n.name().is_some_and(|name| name.starts_with("wall ")))
        .count();
    let scene = scenario_scene("bottleneck", 20);
    assert_eq!(walls, scene.walls().len());
}

#[test]
fn an_export_left_unfinished_or_short_leaves_no_file() {
    let dir = common::temp_dir("export-unfinished");
    let scene = clip_scene(3);
    let skeleton = scene.skeleton().clone();
    let mut cpu = CpuScene::new(scene);
    let first = cpu.frame(0.0).unwrap();
    let crowd = ExportCrowd {
        name: "test".into(),
        skeleton: skeleton.clone(),
        agents: 3,
        mesh: None,
        boxes: Vec::new(),
        walls: Vec::new(),
        ground: None,
        frames: 10,
        fps: FPS,
    };
    let path = dir.join("short.glb");
    let mut file = GltfExport::create(&path, &crowd, &first, None).unwrap();
    file.push_frame(&cpu.frame(1.0 / FPS).unwrap()).unwrap();
    let error = file.finish().unwrap_err().to_string();
    assert!(error.contains("2 of its 10 frames"), "{error}");
    assert!(!path.exists());
    drop(GltfExport::create(&path, &crowd, &first, None).unwrap());
    assert!(!path.exists());
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "no temporary file is left"
    );
    let error = GltfExport::create(&dir.join("crowd.fbx"), &crowd, &first, None)
        .err()
        .unwrap()
        .to_string();
    assert!(
        error.contains("crowd.fbx") && error.contains(".glb"),
        "{error}"
    );
    let mut bad = first.clone();
    bad[4] = Mat4::from_translation(Vec3::new(f32::NAN, 0.0, 0.0));
    let error = GltfExport::create(&path, &crowd, &bad, None)
        .err()
        .unwrap()
        .to_string();
    assert!(
        error.contains("agent 0, joint 4") && error.contains("not finite"),
        "{error}"
    );
}

#[test]
fn a_usd_export_holds_every_agent_with_its_samples_and_leaves_no_spool() {
    use crowd::asset::usd_export::UsdExport;
    let dir = common::temp_dir("export-usd");
    let path = dir.join("crowd.usda");
    let scene = clip_scene(5);
    let skeleton = scene.skeleton().clone();
    let mut cpu = CpuScene::new(scene);
    let frames: Vec<Vec<Mat4>> = (0..6).map(|f| cpu.frame(f as f32 / FPS).unwrap()).collect();
    let crowd = ExportCrowd {
        name: "test".into(),
        skeleton: skeleton.clone(),
        agents: 5,
        mesh: None,
        boxes: Vec::new(),
        walls: Vec::new(),
        ground: None,
        frames: 6,
        fps: FPS,
    };
    let mut file = UsdExport::create(&path, &crowd, &frames[0]).unwrap();
    for frame in &frames[1..] {
        file.push_frame(frame).unwrap();
    }
    let bytes = file.finish().unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(bytes, text.len() as u64);
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "the spool is gone"
    );
    for needle in [
        "upAxis = \"Y\"",
        "metersPerUnit = 1",
        "timeCodesPerSecond = 30",
        "endTimeCode = 5",
    ] {
        assert!(text.contains(needle), "{needle}");
    }
    assert_eq!(text.matches("def SkelRoot").count(), 5);
    assert_eq!(text.matches("inherits = </HumanSkeleton>").count(), 5);
    // Agent 3's root translation at frame 4, in its SkelRoot's frame (which carries its scale).
    let agent = &text[text.find("\"Agent_3\"").unwrap()..];
    let scale: f32 = agent
        .split("xformOp:scale = (")
        .nth(1)
        .and_then(|s| s.split(',').next())
        .map_or(1.0, |s| s.parse().unwrap());
    let line = agent
        .split("translations.timeSamples")
        .nth(1)
        .unwrap()
        .lines()
        .find(|l| l.trim_start().starts_with("4: ["))
        .unwrap();
    let first: Vec<f32> = line
        .split("[(")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap()
        .split(", ")
        .map(|v| v.parse().unwrap())
        .collect();
    let root = frames[4][3 * skeleton.len()].w_axis.truncate() / scale;
    assert!(
        (Vec3::from_slice(&first) - root).length() < 1e-5,
        "{first:?} against {root}"
    );
    // Unfinished: no file, no spool.
    let file = UsdExport::create(&dir.join("short.usda"), &crowd, &frames[0]).unwrap();
    drop(file);
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
}

#[test]
fn a_skinned_crowd_exports_one_mesh_a_skin_per_agent_and_its_texture() {
    let path = common::repo_path("tests/data/gltf/CesiumMan.glb");
    let (skeleton, clips) = asset::load_crowd_clips(
        &[path.to_string_lossy().into_owned()],
        &asset::import::ImportOptions::default(),
    )
    .unwrap();
    let mesh = asset::mesh::load(&path, &skeleton).unwrap();
    let crowd = Crowd::generate(skeleton.clone(), clips, &CrowdConfig::new(4, 3)).unwrap();
    let mut cpu = CpuScene::new(CrowdScene::Clips(crowd));
    let frames: Vec<Vec<Mat4>> = (0..5).map(|f| cpu.frame(f as f32 / FPS).unwrap()).collect();
    let export = ExportCrowd {
        name: "skinned".into(),
        skeleton: skeleton.clone(),
        agents: 4,
        mesh: Some(mesh.clone()),
        boxes: Vec::new(),
        walls: Vec::new(),
        ground: None,
        frames: 5,
        fps: FPS,
    };
    let dir = common::temp_dir("export-skinned");
    let out = dir.join("cesium.glb");
    let mut file = GltfExport::create(&out, &export, &frames[0], None).unwrap();
    for frame in &frames[1..] {
        file.push_frame(frame).unwrap();
    }
    file.finish().unwrap();
    let (document, buffers) = open(&out);
    assert_eq!(document.meshes().count(), 1, "one mesh, shared");
    assert_eq!(document.skins().count(), 4, "a skin per agent");
    assert_eq!(document.images().count(), 1);
    let skin = document.skins().next().unwrap();
    let binds: Vec<[[f32; 4]; 4]> = skin
        .reader(|b| Some(&buffers[b.index()]))
        .read_inverse_bind_matrices()
        .unwrap()
        .collect();
    assert_eq!(binds.len(), skeleton.len());
    for (got, want) in binds.iter().zip(&mesh.inverse_bind) {
        assert_eq!(Mat4::from_cols_array_2d(got), *want);
    }
    let primitive = document
        .meshes()
        .next()
        .unwrap()
        .primitives()
        .next()
        .unwrap();
    let reader = primitive.reader(|b| Some(&buffers[b.index()]));
    assert_eq!(
        reader.read_positions().unwrap().count(),
        mesh.positions.len()
    );
    assert_eq!(
        reader.read_joints(0).unwrap().into_u16().count(),
        mesh.positions.len()
    );
    let names: Vec<String> = skeleton.joints().iter().map(|j| j.name.clone()).collect();
    assert_close(&frames, &read_back(&out, 4, &names, 5), "cesium.glb");
}

#[test]
fn a_reduced_export_keeps_fewer_keys_and_stays_within_its_tolerance() {
    let dir = common::temp_dir("export-reduced");
    let scene = scenario_scene("crossing", 30);
    let joints = joint_names(&scene);
    let skeleton = scene.skeleton().clone();
    let mut cpu = CpuScene::new(scene);
    let frames: Vec<Vec<Mat4>> = (0..60)
        .map(|f| cpu.frame(f as f32 / FPS).unwrap())
        .collect();
    let crowd = ExportCrowd {
        name: "reduced".into(),
        skeleton,
        agents: 30,
        mesh: None,
        boxes: Vec::new(),
        walls: Vec::new(),
        ground: None,
        frames: 60,
        fps: FPS,
    };
    let write = |name: &str, reduce| {
        let path = dir.join(name);
        let mut file = GltfExport::create(&path, &crowd, &frames[0], reduce).unwrap();
        for frame in &frames[1..] {
            file.push_frame(frame).unwrap();
        }
        (path, file.finish().unwrap())
    };
    let (full, full_bytes) = write("full.glb", None);
    let (reduced, reduced_bytes) = write("reduced.glb", Some(1e-3));
    assert!(
        reduced_bytes < full_bytes * 3 / 4,
        "{reduced_bytes} of {full_bytes} bytes"
    );
    assert_close(&frames, &read_back(&full, 30, &joints, 60), "full.glb");
    let got = read_back(&reduced, 30, &joints, 60);
    // Each local part within 1 mm or 1 mrad; down a chain of 5 joints over a body of 1 m,
    // a joint's position moves less than 1 cm.
    let moved = worst_position(&frames, &got);
    assert!(moved > 0.0 && moved < 0.01, "joints moved {moved} m");
    let (document, _) = open(&reduced);
    let animation = document.animations().next().unwrap();
    let reduced_channels = animation
        .samplers()
        .filter(|s| s.input().count() < 60)
        .count();
    assert!(reduced_channels > 0);
}
