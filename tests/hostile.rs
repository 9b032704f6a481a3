//! Input crafted to break crowd, one test per class: files that passed a parser's checks but
//! crashed what read them, counts that asked for terabytes, files that take quadratic time,
//! references that reach outside their folder, numbers that overflow, options out of range,
//! outputs that fail or are interrupted. Each must end in a clear error (exit 1 with the file
//! and what to fix; exit 2 for usage) or a correct result, never a panic, a hang or a crash.

mod common;

use std::path::{Path, PathBuf};

use base64::Engine;
use common::{run_crowd, temp_dir, Outcome};
use serde_json::{json, Value};

/// A glTF file taken apart: its JSON and its binary chunk.
struct Glb {
    json: Value,
    bin: Vec<u8>,
}

impl Glb {
    fn open(name: &str) -> Glb {
        let bytes = std::fs::read(common::repo_path(&format!("tests/data/gltf/{name}"))).unwrap();
        let (json, bin) = common::glb_chunks(&bytes);
        Glb {
            json: serde_json::from_slice(&json).unwrap(),
            bin,
        }
    }

    /// The file as a `.gltf` with its buffer in a data URI.
    fn write_gltf(&self, dir: &Path, name: &str) -> PathBuf {
        let mut json = self.json.clone();
        if json["buffers"][0]["uri"].is_null() {
            let data = base64::engine::general_purpose::STANDARD.encode(&self.bin);
            json["buffers"][0]["uri"] =
                json!(format!("data:application/octet-stream;base64,{data}"));
        }
        let path = dir.join(name);
        std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
        path
    }
}

/// Runs `crowd inspect` on a changed copy of RiggedSimple and returns the outcome.
fn inspect_changed(case: &str, change: impl FnOnce(&mut Glb)) -> Outcome {
    let dir = temp_dir(case);
    let mut glb = Glb::open("RiggedSimple.glb");
    change(&mut glb);
    glb.write_gltf(&dir, "changed.gltf");
    run_crowd(&dir, &["inspect", "changed.gltf"])
}

/// Exit 1 and a message that names the file and holds every needle.
fn assert_error(case: &str, outcome: &Outcome, file: &str, needles: &[&str]) {
    assert_eq!(
        outcome.code, 1,
        "{case}: exit {}: {}",
        outcome.code, outcome.stderr
    );
    assert!(
        outcome.stderr.contains(file),
        "{case}: does not name {file}: {}",
        outcome.stderr
    );
    for n in needles {
        assert!(
            outcome.stderr.contains(n),
            "{case}: lacks {n:?}: {}",
            outcome.stderr
        );
    }
}

/// A change made to a glTF file for a test.
type Change = Box<dyn FnOnce(&mut Glb)>;

#[test]
fn gltf_accessors_that_break_the_rules_are_refused_before_reading() {
    // RiggedSimple: accessor 7 holds the rotations, 6 the translations; view 5 holds both
    // translations and scales.
    let cases: Vec<(&str, Change, &[&str])> = vec![
        (
            "rotation-as-uint",
            Box::new(|g| g.json["accessors"][7]["componentType"] = json!(5125)),
            &["accessor 7", "U32"],
        ),
        (
            "translation-as-normalized-short",
            Box::new(|g| {
                g.json["accessors"][6]["componentType"] = json!(5122);
                g.json["accessors"][6]["normalized"] = json!(true);
            }),
            &["accessor 6", "does not allow"],
        ),
        (
            "stride-below-element",
            Box::new(|g| g.json["bufferViews"][5]["byteStride"] = json!(4)),
            &["byteStride 4"],
        ),
        (
            "unaligned-offset",
            Box::new(|g| g.json["accessors"][6]["byteOffset"] = json!(2)),
            &["not a multiple of the component size"],
        ),
        (
            "count-past-view",
            Box::new(|g| g.json["accessors"][6]["count"] = json!(1u64 << 40)),
            &["more than buffer view"],
        ),
        (
            "sparse-count-2^31",
            Box::new(|g| {
                g.json["accessors"][6]["sparse"] = json!({
                    "count": 1u64 << 31,
                    "indices": {"bufferView": 4, "componentType": 5125},
                    "values": {"bufferView": 5}
                })
            }),
            &["sparse count"],
        ),
        (
            "sparse-count-2^62-no-view",
            Box::new(|g| {
                let a = &mut g.json["accessors"][6];
                a.as_object_mut().unwrap().remove("bufferView");
                a["count"] = json!(1u64 << 62);
                a["sparse"] = json!({
                    "count": 1u64 << 62,
                    "indices": {"bufferView": 4, "componentType": 5125},
                    "values": {"bufferView": 5}
                });
            }),
            &["no data"],
        ),
        (
            "missing-accessor",
            Box::new(|g| g.json["animations"][0]["samplers"][1]["output"] = json!(999)),
            &["accessor 999 does not exist"],
        ),
        (
            "channel-node-past-the-end",
            Box::new(|g| g.json["animations"][0]["channels"][0]["target"]["node"] = json!(5)),
            &["channel 1 targets node 5", "5 nodes"],
        ),
        (
            "channel-path-unknown",
            Box::new(|g| {
                g.json["animations"][0]["channels"][0]["target"]["path"] = json!("colour")
            }),
            &["target path"],
        ),
        (
            "node-own-child",
            Box::new(|g| g.json["nodes"][0]["children"] = json!([0, 1])),
            &["'Z_UP' lists itself as its own child"],
        ),
        (
            "nodes-each-others-child",
            Box::new(|g| {
                // Armature (1) above Bone (3) becomes Bone's child as well: a loop above the root.
                g.json["nodes"][0]["children"] = json!([]);
                g.json["nodes"][3]["children"] = json!([4, 1]);
            }),
            &["cycle"],
        ),
        (
            "skin-without-joints",
            Box::new(|g| g.json["skins"][0]["joints"] = json!([])),
            &["skin 0 has no joints"],
        ),
        (
            "absolute-buffer-uri",
            Box::new(|g| g.json["buffers"][0]["uri"] = json!("/dev/zero")),
            &["buffer 0", "absolute path"],
        ),
        (
            "escaping-buffer-uri",
            Box::new(|g| g.json["buffers"][0]["uri"] = json!("../../../etc/passwd")),
            &["buffer 0", "'..'"],
        ),
        (
            "huge-translation",
            Box::new(|g| g.json["nodes"][4]["translation"] = json!([3e38, 3e38, 3e38])),
            &["Bone.001"],
        ),
    ];
    for (case, change, needles) in cases {
        let outcome = inspect_changed(case, change);
        assert_error(case, &outcome, "changed.gltf", needles);
    }
}

#[test]
fn gltf_mesh_attributes_out_of_range_do_not_stop_the_animation() {
    // The crate's validation panics on this; crowd reads no meshes yet, so the file imports.
    let outcome = inspect_changed("mesh-attribute", |g| {
        g.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(999)
    });
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    assert!(outcome.stdout.contains("Bone.001"), "{}", outcome.stdout);
}

#[test]
fn gltf_buffers_in_the_files_folder_are_read_up_to_their_length() {
    let dir = temp_dir("buffer-file");
    let mut glb = Glb::open("RiggedSimple.glb");
    let length = glb.bin.len();
    // Padded past its declared length, named with a percent-escaped space.
    let mut padded = glb.bin.clone();
    padded.extend(std::iter::repeat_n(0xAB, 4096));
    std::fs::write(dir.join("rig data.bin"), &padded).unwrap();
    glb.json["buffers"][0]["uri"] = json!("rig%20data.bin");
    glb.json["buffers"][0]["byteLength"] = json!(length);
    glb.write_gltf(&dir, "rig.gltf");
    let outcome = run_crowd(&dir, &["inspect", "rig.gltf"]);
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);

    // A buffer file that is not a regular file.
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.bin")).unwrap();
    glb.json["buffers"][0]["uri"] = json!("zero.bin");
    glb.write_gltf(&dir, "zero.gltf");
    let outcome = run_crowd(&dir, &["inspect", "zero.gltf"]);
    assert_error(
        "device buffer",
        &outcome,
        "zero.gltf",
        &["not a regular file"],
    );
}

#[test]
fn input_files_must_be_regular_files() {
    let dir = temp_dir("not-regular");
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.clip.xml")).unwrap();
    let outcome = run_crowd(&dir, &["inspect", "zero.clip.xml"]);
    assert_error("device", &outcome, "zero.clip.xml", &["not a regular file"]);
    std::fs::create_dir(dir.join("folder.bvh")).unwrap();
    let outcome = run_crowd(&dir, &["inspect", "folder.bvh"]);
    assert_error("folder", &outcome, "folder.bvh", &["is a folder"]);
}

const ARM: &str = r#"<skeleton name="arm">
  <joint name="shoulder" offset="0 1.4 0"><bone size="0.1 0.3 0.1"/></joint>
  <joint name="elbow" parent="shoulder" offset="0 -0.3 0"><bone size="0.1 0.3 0.1"/></joint>
</skeleton>
"#;

fn clip_naming(skeleton: &str) -> String {
    format!(
        r#"<clip name="c" skeleton="{skeleton}" loop="true">
  <key duration="0.5"><rotate joint="elbow" x="10"/></key>
  <key/>
</clip>
"#
    )
}

#[test]
fn a_clips_skeleton_must_be_in_its_folder() {
    let dir = temp_dir("skeleton-ref");
    std::fs::create_dir(dir.join("clips")).unwrap();
    std::fs::write(dir.join("arm.skeleton.xml"), ARM).unwrap();
    for (reference, needle) in [
        ("../arm.skeleton.xml", "'..'"),
        ("/etc/passwd", "absolute path"),
    ] {
        std::fs::write(dir.join("clips/c.clip.xml"), clip_naming(reference)).unwrap();
        let outcome = run_crowd(&dir, &["poses", "clips/c.clip.xml", "--times", "0"]);
        assert_error(
            reference,
            &outcome,
            "c.clip.xml:1:",
            &[needle, "--skeleton"],
        );
        assert!(outcome.stdout.is_empty());
    }
    // The same skeleton named from beside it, and given with --skeleton, is fine.
    let outcome = run_crowd(
        &dir,
        &[
            "poses",
            "clips/c.clip.xml",
            "--times",
            "0",
            "--skeleton",
            "arm.skeleton.xml",
        ],
    );
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
}

#[test]
fn a_byte_order_mark_is_skipped() {
    let dir = temp_dir("bom");
    std::fs::write(dir.join("arm.skeleton.xml"), format!("\u{feff}\n{ARM}")).unwrap();
    let outcome = run_crowd(&dir, &["inspect", "arm.skeleton.xml"]);
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    assert!(
        outcome.stdout.contains("joints      2"),
        "{}",
        outcome.stdout
    );
    // Positions count from after the mark.
    std::fs::write(
        dir.join("bad.skeleton.xml"),
        "\u{feff}<skeleton>\n  <joint nam=\"a\"/>\n</skeleton>\n",
    )
    .unwrap();
    let outcome = run_crowd(&dir, &["inspect", "bad.skeleton.xml"]);
    assert_error(
        "bom position",
        &outcome,
        "bad.skeleton.xml:2:10:",
        &["unknown attribute 'nam'"],
    );
}

#[test]
fn deep_nesting_is_refused_without_overflowing_the_stack() {
    let dir = temp_dir("deep");
    let depth = 100_000;
    let xml = format!(
        "<clip>{}{}</clip>",
        "<key>".repeat(depth),
        "</key>".repeat(depth)
    );
    std::fs::write(dir.join("deep.clip.xml"), xml).unwrap();
    let outcome = run_crowd(&dir, &["inspect", "deep.clip.xml"]);
    assert_error(
        "xml",
        &outcome,
        "deep.clip.xml:1:",
        &["nested more than 64 deep"],
    );

    let mut bvh = String::from(
        "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n",
    );
    for i in 0..20_000 {
        bvh += &format!("JOINT j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 0\n");
    }
    bvh += &"}\n".repeat(20_001);
    bvh += "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n";
    std::fs::write(dir.join("deep.bvh"), bvh).unwrap();
    let outcome = run_crowd(&dir, &["inspect", "deep.bvh"]);
    assert_error(
        "bvh",
        &outcome,
        "deep.bvh:",
        &["nested more than 1000 deep"],
    );
}

#[test]
fn declared_counts_are_checked_against_the_data() {
    let dir = temp_dir("counts");
    let bvh = |frames: &str| {
        format!(
            "HIERARCHY\nROOT r\n{{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\nEnd Site\n{{\nOFFSET 0 1 0\n}}\n}}\nMOTION\nFrames: {frames}\nFrame Time: 0.1\n0 0 0\n0 0 1\n"
        )
    };
    for frames in ["4611686018427387904", "100000000000"] {
        std::fs::write(dir.join("counts.bvh"), bvh(frames)).unwrap();
        let outcome = run_crowd(&dir, &["inspect", "counts.bvh"]);
        assert_error(
            frames,
            &outcome,
            "counts.bvh:",
            &[&format!("Frames: {frames}"), "2 lines"],
        );
    }
    std::fs::write(dir.join("counts.bvh"), bvh("2")).unwrap();
    let outcome = run_crowd(&dir, &["inspect", "counts.bvh"]);
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
}

#[test]
fn numbers_that_overflow_are_errors_naming_the_joint() {
    let dir = temp_dir("overflow");
    // Each offset is finite; their sum down the chain is not.
    let skeleton = r#"<skeleton name="far">
  <joint name="a" offset="0 3e38 0"><bone size="1 1 1"/></joint>
  <joint name="b" parent="a" offset="0 3e38 0"><bone size="1 1 1"/></joint>
</skeleton>
"#;
    std::fs::write(dir.join("far.skeleton.xml"), skeleton).unwrap();
    let outcome = run_crowd(&dir, &["inspect", "far.skeleton.xml"]);
    assert_error(
        "skeleton",
        &outcome,
        "far.skeleton.xml:2:",
        &["joint 'a'", "units"],
    );

    std::fs::write(dir.join("arm.skeleton.xml"), ARM).unwrap();
    let clip = r#"<clip name="c" skeleton="arm.skeleton.xml" loop="true">
  <key duration="0.5"><translate joint="elbow" offset="0 2e5 0"/></key>
  <key/>
</clip>
"#;
    std::fs::write(dir.join("far.clip.xml"), clip).unwrap();
    for args in [
        &["poses", "far.clip.xml", "--times", "0"][..],
        &["inspect", "far.clip.xml"][..],
    ] {
        let outcome = run_crowd(&dir, args);
        assert_error(
            "clip",
            &outcome,
            "far.clip.xml",
            &["joint 'elbow'", "key 1"],
        );
        assert!(!outcome.stdout.contains("inf") && !outcome.stdout.contains("NaN"));
    }

    // A ground speed no one walks at.
    let fast = clip_naming("arm.skeleton.xml")
        .replace("loop=\"true\"", "loop=\"true\" ground-speed=\"1e30\"");
    std::fs::write(dir.join("fast.clip.xml"), fast).unwrap();
    let outcome = run_crowd(&dir, &["inspect", "fast.clip.xml"]);
    assert_error(
        "speed",
        &outcome,
        "fast.clip.xml:1:",
        &["ground-speed", "100 m/s"],
    );
}

#[test]
fn a_skeleton_without_bones_says_so() {
    let dir = temp_dir("no-bones");
    let skeleton = r#"<skeleton name="bare">
  <joint name="a"/>
  <joint name="b" parent="a" offset="0 1 0"/>
</skeleton>
"#;
    std::fs::write(dir.join("bare.skeleton.xml"), skeleton).unwrap();
    let outcome = run_crowd(&dir, &["inspect", "bare.skeleton.xml"]);
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    assert!(
        outcome.stdout.contains("no bone boxes"),
        "{}",
        outcome.stdout
    );
    assert!(!outcome.stdout.contains("e38") && !outcome.stdout.contains("inf"));

    let clip = clip_naming("bare.skeleton.xml").replace("elbow", "b");
    std::fs::write(dir.join("bare.clip.xml"), clip).unwrap();
    let outcome = run_crowd(
        &dir,
        &["render", "--clip", "bare.clip.xml", "--frames", "1"],
    );
    assert_error("render", &outcome, "bare", &["no bone boxes"]);
}

#[test]
fn numeric_options_out_of_range_are_usage_errors() {
    let dir = temp_dir("options");
    let cases: &[&[&str]] = &[
        &["render", "--orbit", "nan"],
        &["render", "--height", "nan"],
        &["render", "--distance", "0"],
        &["render", "--distance", "inf"],
        &["render", "--height", "1e30"],
        &["render", "--height", "0", "--distance", "0"],
        &["render", "--fps", "1e-30"],
        &["render", "--fps", "-1"],
        &["render", "--frames", "-1"],
        &["render", "--humans", "-1"],
        &["render", "--humans", "999999999"],
        &["render", "--size", "0x720"],
        &["render", "--size", "100000x100000"],
        &["render", "--scale", "0"],
        &["verify", "--times", "-5,inf"],
        &["verify", "--times", "1e30"],
        &["verify", "--seed", "-1"],
        &["bench", "--humans", "0"],
        &["poses", "walk", "--times", "nan"],
    ];
    for args in cases {
        let outcome = run_crowd(&dir, args);
        assert_eq!(
            outcome.code, 2,
            "{args:?}: exit {}: {}",
            outcome.code, outcome.stderr
        );
        assert!(
            outcome.stderr.contains("must be") || outcome.stderr.contains("is not WIDTHxHEIGHT"),
            "{args:?}: {}",
            outcome.stderr
        );
        assert!(
            !outcome.stderr.contains("unexpected argument"),
            "{args:?}: {}",
            outcome.stderr
        );
    }
}

#[test]
fn long_values_are_not_echoed_whole() {
    let dir = temp_dir("long");
    let long = "x".repeat(5_000_000);
    let outcome = run_crowd(&dir, &["inspect", &long[..5000]]);
    assert_eq!(outcome.code, 2, "{}", outcome.stderr.len());
    assert!(outcome.stderr.len() < 400, "{} bytes", outcome.stderr.len());

    std::fs::write(dir.join("arm.skeleton.xml"), ARM).unwrap();
    let clip = clip_naming("arm.skeleton.xml").replace("x=\"10\"", &format!("x=\"{long}\""));
    std::fs::write(dir.join("long.clip.xml"), clip).unwrap();
    let outcome = run_crowd(&dir, &["poses", "long.clip.xml", "--times", "0"]);
    assert_error(
        "attribute",
        &outcome,
        "long.clip.xml:2:",
        &["5000000 characters"],
    );
    assert!(outcome.stderr.len() < 400, "{} bytes", outcome.stderr.len());
}

#[test]
fn messages_say_the_clear_thing() {
    let dir = temp_dir("messages");
    let cesium = common::repo_path("tests/data/gltf/CesiumMan.glb");
    let cesium = cesium.to_str().unwrap();
    // Clips of two skeletons, in either order.
    for clips in [format!("{cesium},walk"), format!("walk,{cesium}")] {
        let outcome = run_crowd(&dir, &["verify", "--clips", &clips, "--humans", "1"]);
        assert_error(
            &clips,
            &outcome,
            ".",
            &["a crowd plays clips of one skeleton"],
        );
    }
    // --skeleton takes an XML skeleton.
    let outcome = run_crowd(
        &dir,
        &["poses", "walk", "--times", "0", "--skeleton", cesium],
    );
    assert_error(
        "skeleton",
        &outcome,
        "CesiumMan.glb",
        &["--skeleton takes a keyframe XML skeleton"],
    );
    // A folder for the chart is named as one, before anything runs.
    std::fs::create_dir(dir.join("charts")).unwrap();
    let outcome = run_crowd(&dir, &["bench", "--plot", "charts", "--humans", "1"]);
    assert_error("plot", &outcome, "charts", &["is a folder"]);
    assert!(!outcome.stderr.contains("ImageError"), "{}", outcome.stderr);
}

#[test]
fn the_device_limit_is_checked_before_the_crowd_is_made() {
    let dir = temp_dir("device-limit");
    // Far more than lavapipe's 128 MiB storage range holds; the crowd itself would take about
    // 400 MB on the CPU had it been made.
    let outcome = run_crowd(&dir, &["verify", "--humans", "9000000", "--times", "0"]);
    assert_error(
        "verify",
        &outcome,
        "",
        &["maxStorageBufferRange", "the largest crowd that fits"],
    );
}

#[test]
fn failing_writes_are_errors() {
    let dir = temp_dir("dev-full");
    let outcome = run_crowd(
        &dir,
        &[
            "render",
            "--gif",
            "/dev/full",
            "--frames",
            "1",
            "--humans",
            "1",
        ],
    );
    assert_error("gif", &outcome, "/dev/full", &["not a regular file"]);
    assert!(!outcome.stdout.contains("gif "), "{}", outcome.stdout);
}

/// Every `frame_*.png` in `dir` decodes whole; returns their numbers, sorted.
fn complete_frames(dir: &Path) -> Vec<u32> {
    let mut frames: Vec<u32> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().into_string().ok()?;
            let n = name
                .strip_prefix("frame_")?
                .strip_suffix(".png")?
                .parse()
                .ok()?;
            let decoder =
                png::Decoder::new(std::io::BufReader::new(std::fs::File::open(e.path()).ok()?));
            let mut reader = decoder.read_info().expect("a complete PNG header");
            let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
            reader.next_frame(&mut pixels).expect("a complete PNG");
            Some(n)
        })
        .collect();
    frames.sort();
    frames
}

/// What an unfinished render must not leave: a GIF (it is written last, whole) or a file
/// still under its temporary name.
fn assert_no_gif_or_partial_file(dir: &Path) {
    let names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        !names
            .iter()
            .any(|n| n.ends_with(".gif") || n.contains(".partial")),
        "{names:?}"
    );
}

#[test]
fn stale_frames_of_a_longer_render_are_removed() {
    let dir = temp_dir("stale");
    let render = |frames: &str| {
        run_crowd(
            &dir,
            &[
                "render", "--humans", "3", "--frames", frames, "--size", "64x48", "--out", ".",
                "--no-gif",
            ],
        )
    };
    let outcome = render("6");
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    std::fs::write(dir.join("frame_0100.png.keep"), "not a frame").unwrap();
    let outcome = render("2");
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    assert!(
        outcome.stdout.contains("removed 4 stale frames"),
        "{}",
        outcome.stdout
    );
    assert_eq!(complete_frames(&dir), vec![0, 1]);
    assert!(dir.join("frame_0100.png.keep").exists());
}

#[test]
fn an_interrupted_render_leaves_no_partial_file() {
    let dir = temp_dir("interrupt");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_crowd"))
        .args([
            "render", "--humans", "20", "--frames", "2000", "--size", "96x64", "--out", ".",
        ])
        .current_dir(&dir)
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while !dir.join("frame_0003.png").exists() {
        assert!(started.elapsed().as_secs() < 60, "no frames after 60 s");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let status = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("interrupted after"), "{stderr}");
    let frames = complete_frames(&dir);
    assert!(
        frames.len() >= 4 && frames.len() < 2000,
        "{} frames",
        frames.len()
    );
    assert_eq!(frames, (0..frames.len() as u32).collect::<Vec<_>>());
    assert_no_gif_or_partial_file(&dir);
}

#[test]
fn a_write_that_fails_midway_leaves_no_partial_file() {
    // A file size limit makes writes fail part way, as a full disk does; SIGXFSZ is ignored
    // so that the write returns its error instead of killing the process.
    let dir = temp_dir("file-limit");
    let script = format!(
        "trap '' XFSZ; ulimit -f 64; exec '{}' render --humans 50 --frames 40 --size 320x240 --out .",
        env!("CARGO_BIN_EXE_crowd")
    );
    let output = std::process::Command::new("sh")
        .args(["-c", &script])
        .current_dir(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("cannot write") && stderr.contains("crowd.gif"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    let frames = complete_frames(&dir);
    assert_eq!(frames, (0..frames.len() as u32).collect::<Vec<_>>());
    assert_no_gif_or_partial_file(&dir);
}

#[test]
fn the_element_count_of_an_xml_file_is_bounded() {
    let dir = temp_dir("elements");
    let xml = format!("<clip>{}</clip>", "<k/>".repeat(4_000_001));
    std::fs::write(dir.join("many.clip.xml"), xml).unwrap();
    let outcome = run_crowd(&dir, &["inspect", "many.clip.xml"]);
    assert_error(
        "elements",
        &outcome,
        "many.clip.xml:1:",
        &["more than 4000000 elements"],
    );
}

#[test]
fn a_glb_chunk_named_by_many_buffers_is_read_once() {
    // A thousand buffers naming the binary chunk: each used to copy it.
    let dir = temp_dir("many-buffers");
    let mut glb = Glb::open("RiggedSimple.glb");
    let length = glb.bin.len();
    let buffers: Vec<Value> = (0..1000).map(|_| json!({"byteLength": length})).collect();
    glb.json["buffers"] = json!(buffers);
    let json = serde_json::to_vec(&glb.json).unwrap();
    let bytes = common::glb(&json, &glb.bin);
    std::fs::write(dir.join("many.glb"), bytes).unwrap();
    let outcome = run_crowd(&dir, &["inspect", "many.glb"]);
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
}
