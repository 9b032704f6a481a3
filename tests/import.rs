//! glTF and BVH files from outside the project: they load, the GPU matches the CPU on them,
//! their matrices at key times are what the files' own numbers compose to (worked out here
//! without the importers), and bad files give clear errors.

mod common;

use std::path::{Path, PathBuf};

use crowd::anim::compare::{compare, Comparison};
use crowd::anim::poses::model_poses;
use crowd::asset::import::ImportOptions;
use crowd::asset::{self, load_clip_with};
use crowd::render::poses::gpu_model_poses;
use glam::{Mat4, Quat, Vec3};

fn data(rel: &str) -> PathBuf {
    common::repo_path(&format!("tests/data/{rel}"))
}

const GLTF: &[(&str, Option<&str>)] = &[
    ("gltf/CesiumMan.glb", None),
    ("gltf/RiggedFigure.glb", None),
    ("gltf/RiggedSimple.glb", None),
    ("gltf/Fox.glb", Some("Survey")),
    ("gltf/Fox.glb", Some("Walk")),
    ("gltf/Fox.glb", Some("Run")),
];
const BVH: &[&str] = &[
    "bvh/cmu_cgspeed/02_01.bvh",
    "bvh/cmu_cgspeed/131_03.bvh",
    "bvh/cmu_iclone/002_03.bvh",
    "bvh/cmu_iclone/002_04.bvh",
    "bvh/cmu_iclone/002_05.bvh",
];

fn options(anim: Option<&str>) -> ImportOptions {
    ImportOptions {
        animation: anim.map(Into::into),
        ..ImportOptions::default()
    }
}

fn all_files() -> Vec<(PathBuf, ImportOptions)> {
    GLTF.iter()
        .map(|(f, a)| (data(f), options(*a)))
        .chain(BVH.iter().map(|f| (data(f), options(None))))
        .collect()
}

#[test]
fn every_file_loads_with_the_expected_skeleton_and_clip() {
    let expected = [
        (19, 48),
        (19, 2),
        (2, 50),
        (24, 0),
        (24, 0),
        (24, 0),
        (31, 343),
        (31, 1102),
        (101, 86),
        (100, 241),
        (100, 927),
    ];
    for ((path, opts), (joints, keys)) in all_files().iter().zip(expected) {
        let (skeleton, clip) = load_clip_with(path, None, opts).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(skeleton.len(), joints, "{}", path.display());
        if keys > 0 {
            assert_eq!(clip.key_count(), keys, "{}", path.display());
        }
        assert!(clip.duration() > 0.0 && skeleton.joints().iter().all(|j| j.bone.is_some()));
        let height = asset::first_key_height(&skeleton, &clip).expect("bone boxes");
        assert!(
            height.is_finite() && height > 0.0,
            "{}: height {height}",
            path.display()
        );
    }
    // Fox's three animations are told apart by name and by index.
    let by_index = load_clip_with(&data("gltf/Fox.glb"), None, &options(Some("1")))
        .unwrap()
        .1;
    assert_eq!(by_index.name(), "Walk");
}

#[test]
fn mocap_is_read_in_metres() {
    // CMU units and centimetres are recognised from the skeleton's size.
    for file in BVH {
        let (skeleton, clip) = load_clip_with(&data(file), None, &options(None)).unwrap();
        let height = asset::first_key_height(&skeleton, &clip).expect("bone boxes");
        assert!(
            (1.3..2.0).contains(&height),
            "{file}: {height} m from feet to head"
        );
    }
}

#[test]
fn gpu_matches_cpu_on_every_file() {
    common::gpu_test(|ctx| {
        for (path, opts) in all_files() {
            let (skeleton, clip) = load_clip_with(&path, None, &opts).unwrap();
            let keys = clip.key_times();
            let step = (keys.len() / 12).max(1);
            let mut times: Vec<f32> = keys.iter().step_by(step).copied().collect();
            times.extend(keys.windows(2).step_by(step).map(|w| (w[0] + w[1]) / 2.0));
            times.extend([-0.5, clip.duration() + 0.5]);
            let cpu = model_poses(&skeleton, &clip, &times);
            let gpu = gpu_model_poses(ctx, &skeleton, &clip, &times).unwrap();
            let mut c = Comparison::default();
            for (a, b) in cpu.iter().zip(&gpu) {
                c.merge(&compare(a, b));
            }
            assert!(c.within_tolerance(), "{}: {c:?}", path.display());
        }
    });
}

fn assert_close(a: &Mat4, b: &Mat4, tol: f32, what: &str) {
    let d = a
        .to_cols_array()
        .iter()
        .zip(b.to_cols_array())
        .fold(0.0f32, |m, (x, y)| m.max((x - y).abs()));
    assert!(d <= tol, "{what}: differ by {d}\n{a}\n{b}");
}

#[test]
fn gltf_key_values_compose_to_the_node_world_matrices() {
    // Independently of the importer: read the raw channels with the gltf crate, set each
    // animated node to its value at key k, and multiply node matrices up the scene graph.
    for (file, anim) in GLTF {
        let path = data(file);
        let (doc, buffers, _) = gltf_raw(&path);
        let animation = match anim {
            Some(name) => doc.animations().find(|a| a.name() == Some(*name)).unwrap(),
            None => doc.animations().next().unwrap(),
        };
        let mut local: Vec<(Vec3, Quat, Vec3)> = doc
            .nodes()
            .map(|n| {
                let (t, r, s) = n.transform().decomposed();
                (Vec3::from(t), Quat::from_array(r), Vec3::from(s))
            })
            .collect();
        let mut channel_times: Vec<f32> = Vec::new();
        let channels: Vec<_> = animation
            .channels()
            .map(|c| {
                let reader = c.reader(|b| Some(&buffers[b.index()][..]));
                let times: Vec<f32> = reader.read_inputs().unwrap().collect();
                channel_times = times.clone();
                (
                    c.target().node().index(),
                    reader.read_outputs().unwrap(),
                    times,
                )
            })
            .collect();
        let (skeleton, clip) = load_clip_with(&path, None, &options(*anim)).unwrap();
        // Keys every channel has (all these files key their channels together).
        for k in [0, channel_times.len() / 3, channel_times.len() - 1] {
            let t = channel_times[k];
            for (node, outputs, times) in &channels {
                assert_eq!(times[k], t, "{file}: channels keyed apart");
                common::set_to_key(&mut local[*node], outputs, k);
            }
            let ours = &model_poses(&skeleton, &clip, &[t])[0];
            for (j, joint) in skeleton.joints().iter().enumerate() {
                let node = doc
                    .nodes()
                    .find(|n| n.name() == Some(joint.name.as_str()))
                    .expect("joint names are node names here");
                let world = common::world_matrix(&doc, &local, node.index());
                let tol = 2e-6 * (1.0 + world.w_axis.truncate().length());
                assert_close(
                    &ours[j],
                    &world,
                    tol,
                    &format!("{file} key {k} joint {}", joint.name),
                );
            }
        }
    }
}

fn gltf_raw(path: &Path) -> (gltf::Document, Vec<Vec<u8>>, ()) {
    let g = gltf::Gltf::open(path).unwrap();
    let blob = g.blob.clone().unwrap();
    (g.document, vec![blob], ())
}

#[test]
fn bvh_frames_compose_to_the_files_numbers() {
    // Independently of the importer: the left leg chain of CMU 02_01 at frame 100, from the
    // file's words, with R = Rz * Ry * Rx per joint (its channel order) and OFFSETs added.
    let text = std::fs::read_to_string(data("bvh/cmu_cgspeed/02_01.bvh")).unwrap();
    let words: Vec<&str> = text.split_whitespace().collect();
    let mut offsets = Vec::new();
    let mut channels = Vec::new(); // (joint name, channel count), in file order
    let mut i = 0;
    while words[i] != "MOTION" {
        if words[i] == "ROOT" || words[i] == "JOINT" {
            let name = words[i + 1];
            let o = words.iter().skip(i).position(|w| *w == "OFFSET").unwrap() + i;
            offsets.push((
                name,
                Vec3::new(
                    words[o + 1].parse().unwrap(),
                    words[o + 2].parse().unwrap(),
                    words[o + 3].parse().unwrap(),
                ),
            ));
            let c = words.iter().skip(i).position(|w| *w == "CHANNELS").unwrap() + i;
            channels.push((name, words[c + 1].parse::<usize>().unwrap()));
        }
        i += 1;
    }
    let frame_line = text
        .lines()
        .skip_while(|l| !l.starts_with("Frame Time"))
        .nth(1 + 100)
        .unwrap();
    let values: Vec<f32> = frame_line
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    let start = |name: &str| {
        channels
            .iter()
            .take_while(|(n, _)| *n != name)
            .map(|(_, c)| c)
            .sum::<usize>()
    };
    let offset = |name: &str| offsets.iter().find(|(n, _)| *n == name).unwrap().1;
    let zyx = |at: usize| {
        Quat::from_rotation_z(values[at].to_radians())
            * Quat::from_rotation_y(values[at + 1].to_radians())
            * Quat::from_rotation_x(values[at + 2].to_radians())
    };
    let scale = crowd::asset::bvh::CMU_UNITS_TO_METRES;
    let hips = start("Hips");
    let mut expected = Mat4::from_rotation_translation(
        zyx(hips + 3),
        (offset("Hips") + Vec3::new(values[hips], values[hips + 1], values[hips + 2])) * scale,
    );
    let (skeleton, clip) =
        load_clip_with(&data("bvh/cmu_cgspeed/02_01.bvh"), None, &options(None)).unwrap();
    let ours = &model_poses(&skeleton, &clip, &[clip.key_times()[100]])[0];
    assert_close(
        &ours[skeleton.find("Hips").unwrap()],
        &expected,
        1e-5,
        "Hips",
    );
    for name in [
        "LHipJoint",
        "LeftUpLeg",
        "LeftLeg",
        "LeftFoot",
        "LeftToeBase",
    ] {
        expected *= Mat4::from_rotation_translation(zyx(start(name)), offset(name) * scale);
        assert_close(&ours[skeleton.find(name).unwrap()], &expected, 1e-5, name);
    }
}

#[test]
fn imported_walks_become_crowd_locomotion() {
    // The BVH walk travels about 1 m/s in the capture; in a crowd it walks in place at that
    // ground speed, facing +Z, and loops.
    let (_, clips) = asset::load_crowd_clips(
        &[data("bvh/cmu_cgspeed/02_01.bvh").to_string_lossy()],
        &ImportOptions::default(),
    )
    .unwrap();
    let walk = &clips[0];
    assert!(walk.looping());
    assert!(
        (0.6..1.8).contains(&walk.ground_speed()),
        "ground speed {} m/s",
        walk.ground_speed()
    );
    let first = walk.key_pose(0)[0].translation;
    let last = walk.key_pose(walk.key_count() - 1)[0].translation;
    assert!(
        first.x.abs() < 1e-4 && first.z.abs() < 1e-4,
        "the root starts over the origin"
    );
    assert!(
        (last.x - first.x).abs() < 1e-3 && (last.z - first.z).abs() < 1e-3,
        "the travel is taken out"
    );
    // CesiumMan walks on the spot: its speed comes from the planted foot.
    let (_, clips) = asset::load_crowd_clips(
        &[data("gltf/CesiumMan.glb").to_string_lossy()],
        &ImportOptions::default(),
    )
    .unwrap();
    assert!(
        (0.3..2.5).contains(&clips[0].ground_speed()),
        "CesiumMan at {} m/s",
        clips[0].ground_speed()
    );
}

fn load_error(path: &Path) -> String {
    let Err(err) = load_clip_with(path, None, &ImportOptions::default()) else {
        panic!("{} loaded; bad input must fail", path.display());
    };
    let message = err.to_string();
    assert!(
        message.contains(&path.display().to_string()),
        "the message names the file: {message}"
    );
    message
}

#[test]
fn bad_gltf_files_give_clear_errors() {
    let dir = common::temp_dir("bad-gltf");
    let original = std::fs::read(data("gltf/RiggedSimple.glb")).unwrap();

    let truncated = dir.join("truncated.glb");
    std::fs::write(&truncated, &original[..original.len() / 2]).unwrap();
    assert!(
        load_error(&truncated).contains("truncated"),
        "{}",
        load_error(&truncated)
    );

    let (json, bin) = common::glb_parts(&original);
    let mut external = json.clone();
    external["buffers"][0]["uri"] = "missing.bin".into();
    let missing = dir.join("missing-buffer.gltf");
    std::fs::write(&missing, serde_json::to_vec(&external).unwrap()).unwrap();
    let message = load_error(&missing);
    assert!(
        message.contains("missing.bin") && message.contains("buffer 0"),
        "{message}"
    );

    // Node 2 is the mesh ("Cylinder"), not a joint of the skin.
    let mut outside = json.clone();
    outside["animations"][0]["channels"][0]["target"]["node"] = 2.into();
    let aimed = dir.join("channel-outside-skin.glb");
    std::fs::write(&aimed, common::glb_of(&outside, &bin)).unwrap();
    let message = load_error(&aimed);
    assert!(
        message.contains("Cylinder") && message.contains("not a joint of the skin"),
        "{message}"
    );

    // The same file written back unchanged still loads: the edits above are what fail.
    let same = dir.join("same.glb");
    std::fs::write(&same, common::glb_of(&json, &bin)).unwrap();
    assert!(load_clip_with(&same, None, &ImportOptions::default()).is_ok());
}

#[test]
fn bad_bvh_files_give_clear_errors() {
    let dir = common::temp_dir("bad-bvh");
    let text = std::fs::read_to_string(data("bvh/cmu_cgspeed/02_01.bvh")).unwrap();
    let write = |name: &str, body: &str| {
        let p = dir.join(name);
        std::fs::write(&p, body).unwrap();
        p
    };
    let motion = text.find("MOTION").unwrap();
    let frames_at = text
        .lines()
        .position(|l| l.starts_with("Frame Time"))
        .unwrap();

    // One value short on the first frame line.
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let first = &mut lines[frames_at + 1];
    *first = first.trim_end().rsplit_once(' ').unwrap().0.to_string();
    let message = load_error(&write("short.bvh", &lines.join("\n")));
    assert!(
        message.contains(&format!(":{}:", frames_at + 2))
            && message.contains("95 values")
            && message.contains("96 channels"),
        "{message}"
    );

    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[frames_at + 3] = lines[frames_at + 3].replacen(' ', " abc ", 1);
    let message = load_error(&write("words.bvh", &lines.join("\n")));
    assert!(
        message.contains(&format!(":{}:", frames_at + 4))
            && message.contains("'abc' is not a finite number"),
        "{message}"
    );

    let fewer = text.replacen("Frames: 343", "Frames: 344", 1);
    let message = load_error(&write("frames.bvh", &fewer));
    assert!(
        message.contains("Frames: 344") && message.contains("343 lines"),
        "{message}"
    );

    let channel = text.replacen(
        "CHANNELS 3 Zrotation Yrotation Xrotation",
        "CHANNELS 3 Zrotation Yrotation Wrotation",
        1,
    );
    let message = load_error(&write("channel.bvh", &channel));
    assert!(message.contains("unknown channel 'Wrotation'"), "{message}");

    let no_motion = &text[..motion];
    let message = load_error(&write("no-motion.bvh", no_motion));
    assert!(message.contains("MOTION"), "{message}");
}
