//! Input crafted to break crowd, one test per class: files that passed a parser's checks but
//! crashed what read them, counts that asked for terabytes, files that take quadratic time,
//! references that reach outside their folder, numbers that overflow, options out of range,
//! outputs that fail or are interrupted. Each must end in a clear error (exit 1 with the file
//! and what to fix; exit 2 for usage) or a correct result, never a panic, a hang or a crash.

mod common;

use std::path::{Path, PathBuf};

use base64::Engine;
use common::{run_crowd, run_crowd_within, temp_dir, Outcome};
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
    let stderr = interrupted(
        &dir,
        &[
            "render", "--humans", "20", "--frames", "2000", "--size", "96x64", "--out", ".",
        ],
        || dir.join("frame_0003.png").exists(),
    );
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

/// Starts `crowd` in `dir`, waits until `ready` holds, interrupts it with SIGINT, checks that
/// it ended with an error (exit 1) and returns what it said.
fn interrupted(dir: &Path, args: &[&str], ready: impl Fn() -> bool) -> String {
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_crowd"))
        .args(args)
        .current_dir(dir)
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while !ready() {
        assert!(
            started.elapsed().as_secs() < 60,
            "{args:?}: not ready after 60 s"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let status = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(1), "{args:?}: {stderr}");
    stderr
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

// The second round: scenario, gait and mesh files and the commands that run them.

/// The CRC of a PNG chunk (its type and data).
fn png_crc(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// An RGBA PNG of `width` x `height`, all one colour.
fn png_image(width: u32, height: u32) -> Vec<u8> {
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, width, height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().unwrap();
    writer
        .write_image_data(&[200, 120, 40, 255].repeat((width * height) as usize))
        .unwrap();
    writer.finish().unwrap();
    out
}

/// `png` with its header declaring `width` x `height` (and a CRC that matches).
fn png_declaring(png: &[u8], width: u32, height: u32) -> Vec<u8> {
    let mut out = png.to_vec();
    // Signature (8), IHDR length (4), "IHDR" (4), then width and height.
    out[16..20].copy_from_slice(&width.to_be_bytes());
    out[20..24].copy_from_slice(&height.to_be_bytes());
    let crc = png_crc(&out[12..29]);
    out[29..33].copy_from_slice(&crc.to_be_bytes());
    out
}

/// The bytes of image 0 of a .glb's binary chunk, as a range.
fn image_range(glb: &Glb) -> std::ops::Range<usize> {
    let view =
        &glb.json["bufferViews"][glb.json["images"][0]["bufferView"].as_u64().unwrap() as usize];
    let start = view["byteOffset"].as_u64().unwrap_or(0) as usize;
    start..start + view["byteLength"].as_u64().unwrap() as usize
}

/// Why `decode_image` refused `bytes` (it must).
fn refused(bytes: &[u8]) -> String {
    match crowd::asset::mesh::decode_image(bytes) {
        Err(why) => why,
        Ok(t) => panic!("decoded a {} x {} image", t.width, t.height),
    }
}

#[test]
fn image_bombs_are_refused_from_their_headers() {
    use crowd::asset::mesh::decode_image;
    // Headers of 65535 x 65535 (16 GiB as RGBA) and of 16384 x 16384 (1 GiB) over a few bytes.
    let small = png_image(2, 2);
    for side in [65535, 16384] {
        let why = refused(&png_declaring(&small, side, side));
        assert!(
            why.contains(&format!("{side} x {side}")) && why.contains("256 MiB"),
            "{why}"
        );
    }
    assert!(decode_image(&png_declaring(&small, 2, 2)).is_ok());

    // CesiumMan's JPEG, its frame header declaring 65535 x 65535; then the whole file.
    let mut glb = Glb::open("CesiumMan.glb");
    let range = image_range(&glb);
    let jpeg = &mut glb.bin[range.clone()];
    // Walk the marker segments to the frame header (SOFn, not DHT, JPG or DAC).
    let mut at = 2;
    while !matches!(jpeg[at + 1], 0xC0..=0xCF if ![0xC4, 0xC8, 0xCC].contains(&jpeg[at + 1])) {
        at += 2 + usize::from(u16::from_be_bytes([jpeg[at + 2], jpeg[at + 3]]));
    }
    // Marker (2), length (2), precision (1), then height and width.
    jpeg[at + 5..at + 9].copy_from_slice(&[0xFF; 4]);
    let why = refused(&glb.bin[range]);
    assert!(why.contains("65535 x 65535"), "{why}");
    let dir = temp_dir("image-bomb");
    std::fs::write(
        dir.join("bomb.glb"),
        common::glb(&serde_json::to_vec(&glb.json).unwrap(), &glb.bin),
    )
    .unwrap();
    let outcome = run_crowd(
        &dir,
        &[
            "render", "--clip", "bomb.glb", "--look", "mesh", "--frames", "1",
        ],
    );
    assert_error(
        "jpeg",
        &outcome,
        "bomb.glb",
        &["texture 0", "scale the image down"],
    );
}

#[test]
fn a_texture_beyond_the_device_is_drawn_scaled_down() {
    // The Fox with a texture one texel wider than lavapipe's largest image (16384).
    let dir = temp_dir("wide-texture");
    let mut glb = Glb::open("Fox.glb");
    glb.json["images"][0] = json!({"uri": "wide.png"});
    glb.write_gltf(&dir, "fox.gltf");
    std::fs::write(dir.join("wide.png"), png_image(16385, 1)).unwrap();
    let outcome = run_crowd_within(
        &dir,
        &[
            "render",
            "--clip",
            "fox.gltf",
            "--look",
            "mesh",
            "--humans",
            "2",
            "--frames",
            "1",
            "--size",
            "64x64",
            "--validation",
        ],
        std::time::Duration::from_secs(120),
    );
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    assert!(
        outcome
            .stderr
            .contains("16385 x 1, beyond this device's maxImageDimension2D of 16384")
            && outcome.stderr.contains("scaled down to 8193 x 1"),
        "{}",
        outcome.stderr
    );
}

/// Writes `v` at byte `at` of `bin`, little-endian.
fn put_f32(bin: &mut [u8], at: usize, v: f32) {
    bin[at..at + 4].copy_from_slice(&v.to_le_bytes());
}

/// A change made to a glTF file's binary chunk for a test.
type BinChange = dyn Fn(&mut Vec<u8>);

#[test]
fn a_mesh_with_non_finite_data_is_refused_and_huge_weights_renormalise() {
    // RiggedSimple: inverse bind matrices at byte 0 of the binary chunk, positions at
    // 4688 + 1920 (12 bytes a vertex), weights at 928 (16 bytes a vertex).
    let glb = Glb::open("RiggedSimple.glb");
    let path = Path::new("changed.glb");
    let load = |change: &BinChange| {
        let mut bin = glb.bin.clone();
        change(&mut bin);
        let bytes = common::glb(&serde_json::to_vec(&glb.json).unwrap(), &bin);
        let options = crowd::asset::import::ImportOptions::default();
        let (skeleton, _) = crowd::asset::gltf::parse(&bytes, path, &options).unwrap();
        crowd::asset::mesh::parse(&bytes, path, &skeleton)
    };
    let cases: Vec<(&str, Box<BinChange>, &str)> = vec![
        (
            "nan-inverse-bind",
            Box::new(|b| put_f32(b, 4, f32::NAN)),
            "inverse bind matrix 0",
        ),
        (
            "singular-inverse-bind",
            Box::new(|b| (0..16).for_each(|k| put_f32(b, 4 * k, 0.0))),
            "singular",
        ),
        (
            "infinite-position",
            Box::new(|b| put_f32(b, 4688 + 1920 + 12 * 7, f32::INFINITY)),
            "vertex 7",
        ),
        (
            "nan-weight",
            Box::new(|b| put_f32(b, 928 + 16 * 3, f32::NAN)),
            "vertex 3 has weights",
        ),
    ];
    for (case, change, needle) in cases {
        let why = load(&*change).unwrap_err().to_string();
        assert!(
            why.contains("changed.glb") && why.contains(needle),
            "{case}: {why}"
        );
    }
    // Weights of 3e38 each sum to infinity; scaled first, they renormalise to halves.
    let mesh = load(&|b| {
        for v in 0..160 {
            put_f32(b, 928 + 16 * v, 3e38);
            put_f32(b, 928 + 16 * v + 4, 3e38);
        }
    })
    .unwrap();
    assert!(
        mesh.weights.iter().all(|w| w[0] == 0.5 && w[1] == 0.5),
        "{:?}",
        &mesh.weights[..2]
    );
    assert!(
        mesh.notes
            .iter()
            .any(|n| n.contains("160 vertices' weights")),
        "{:?}",
        mesh.notes
    );
}

#[test]
fn a_closed_or_full_standard_output_ends_cleanly() {
    let dir = temp_dir("stdout");
    let commands: [&[&str]; 4] = [
        &["simulate", "circle", "--seconds", "1"],
        &["gait", "--ramp", "0:2:1"],
        &["inspect", "walk"],
        &[
            "bench",
            "--scenario",
            "circle",
            "--agents",
            "10",
            "--steps",
            "1",
            "--csv",
            "b.csv",
            "--plot",
            "b.png",
        ],
    ];
    for args in commands {
        // A full disk: a clear error.
        let full = std::fs::File::options()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_crowd"))
            .args(args)
            .current_dir(&dir)
            .stdout(full)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains("cannot write to standard output"),
            "{args:?}: {stderr}"
        );
        // A reader that has gone (`| head -1` before the first line): a quiet end.
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_crowd"))
            .args(args)
            .current_dir(&dir)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let output = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(
            !stderr.contains("panicked") && !stderr.contains("error"),
            "{args:?}: {stderr}"
        );
    }
}

#[test]
fn runs_that_would_not_end_or_fill_memory_are_bounded_first() {
    let dir = temp_dir("bounded");
    let scenario = |dt: &str, seconds: &str| {
        format!(
            "<scenario dt=\"{dt}\" seconds=\"{seconds}\">\n  <group count=\"4\" speed=\"1.3\" radius=\"0.3\"><circle center=\"0 0\" radius=\"5\"/><antipode center=\"0 0\"/></group>\n</scenario>\n"
        )
    };
    std::fs::write(dir.join("tiny.scenario.xml"), scenario("1e-9", "10")).unwrap();
    let outcome = run_crowd(&dir, &["simulate", "tiny.scenario.xml"]);
    assert_error(
        "tiny dt",
        &outcome,
        "tiny.scenario.xml:1:",
        &["'dt' is", "from 0.001"],
    );
    std::fs::write(dir.join("long.scenario.xml"), scenario("0.001", "900000")).unwrap();
    let outcome = run_crowd(&dir, &["simulate", "long.scenario.xml"]);
    assert_error(
        "steps",
        &outcome,
        "long.scenario.xml:1:",
        &["steps; a run takes at most 50000000"],
    );
    std::fs::write(dir.join("short.scenario.xml"), scenario("0.001", "1")).unwrap();
    let outcome = run_crowd(
        &dir,
        &["simulate", "short.scenario.xml", "--seconds", "100000"],
    );
    assert_error(
        "--seconds",
        &outcome,
        "short.scenario.xml",
        &["--seconds", "at most 50000000"],
    );
    let outcome = run_crowd(&dir, &["gait", "--ramp", "0:100:3600", "--fps", "1000"]);
    assert_eq!(outcome.code, 1, "{}", outcome.stderr);
    assert!(
        outcome.stderr.contains("7200001 frames") && outcome.stderr.contains("at most 1000000"),
        "{}",
        outcome.stderr
    );
    // The GPU's limits before the crowd is placed: 4,000,000 agents are refused in seconds.
    let outcome = run_crowd(
        &dir,
        &[
            "bench",
            "--scenario",
            "circle",
            "--agents",
            "4000000",
            "--csv",
            "b.csv",
            "--plot",
            "b.png",
        ],
    );
    assert_eq!(outcome.code, 1, "{}", outcome.stderr);
    assert!(
        outcome.stderr.contains("maxStorageBufferRange")
            && outcome.stderr.contains("agents that fit"),
        "{}",
        outcome.stderr
    );
    let outcome = run_crowd(
        &dir,
        &["bench", "--scenario", "circle", "--agents", "4000001"],
    );
    assert_eq!(outcome.code, 2, "{}", outcome.stderr);
}

#[test]
fn placement_and_obstacles_take_linear_time() {
    let dir = temp_dir("linear");
    // A million agents placed at random in the plaza (quadratic, this took hours).
    let outcome = run_crowd_within(
        &dir,
        &[
            "simulate",
            "plaza",
            "--agents",
            "1000000",
            "--seconds",
            "0.001",
        ],
        std::time::Duration::from_secs(60),
    );
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    assert!(
        outcome.stdout.contains("1000000 agents"),
        "{}",
        outcome.stdout
    );
    // 99,990 obstacle points round a disk, 50 agents walking along it for 100 steps.
    let n = 99_990;
    let points: Vec<String> = (0..n)
        .map(|k| {
            let a = std::f32::consts::TAU * k as f32 / n as f32;
            format!("{:.5} {:.5}", 20.0 * a.cos(), 20.0 * a.sin())
        })
        .collect();
    let text = format!(
        "<scenario dt=\"0.0333333\" seconds=\"3.3333\">\n  <group count=\"50\" speed=\"1.3\" radius=\"0.25\"><random min=\"-15 21\" max=\"5 24\"/><shift by=\"10 0\"/></group>\n  <obstacle points=\"{}\"/>\n</scenario>\n",
        points.join(", ")
    );
    std::fs::write(dir.join("disk.scenario.xml"), text).unwrap();
    let outcome = run_crowd(&dir, &["simulate", "disk.scenario.xml"]);
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    assert!(
        outcome.stdout.contains("100 steps") && outcome.stdout.contains("obstacle penetrations 0"),
        "{}",
        outcome.stdout
    );
}

#[test]
fn derived_values_are_checked_not_only_read_ones() {
    let dir = temp_dir("derived");
    let gait = |attrs: &str, walk: &str| {
        format!("<gait {attrs}>\n  <clip file=\"idle.clip.xml\"/>\n  <clip file=\"walk.clip.xml\" {walk}/>\n</gait>\n")
    };
    for name in ["idle", "walk", "humanoid.skeleton"] {
        let file = format!(
            "{name}.{}",
            if name.ends_with("skeleton") {
                "xml"
            } else {
                "clip.xml"
            }
        );
        std::fs::copy(
            common::repo_path(&format!("keyframes/{file}")),
            dir.join(&file),
        )
        .unwrap();
    }
    std::fs::write(dir.join("slow.gait.xml"), gait("min-rate=\"1e-45\"", "")).unwrap();
    let outcome = run_crowd(&dir, &["gait", "--gait", "slow.gait.xml"]);
    assert_error(
        "min-rate",
        &outcome,
        "slow.gait.xml:1:7",
        &["0.05 <= min-rate"],
    );
    assert!(!outcome.stdout.contains("inf"));
    std::fs::write(dir.join("creep.gait.xml"), gait("", "speed=\"1e-7\"")).unwrap();
    let outcome = run_crowd(&dir, &["gait", "--gait", "creep.gait.xml"]);
    assert_error(
        "speed",
        &outcome,
        "creep.gait.xml:3:",
        &["at least 0.05 m/s"],
    );
}

#[test]
fn errors_name_the_referring_file_and_scenarios_stay_valid_when_scaled() {
    let dir = temp_dir("refer");
    for file in ["idle.clip.xml", "humanoid.skeleton.xml"] {
        std::fs::copy(
            common::repo_path(&format!("keyframes/{file}")),
            dir.join(file),
        )
        .unwrap();
    }
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    std::fs::write(
        dir.join("folder.gait.xml"),
        "<gait>\n  <clip file=\"idle.clip.xml\"/>\n  <clip file=\"sub\"/>\n</gait>\n",
    )
    .unwrap();
    let outcome = run_crowd(&dir, &["gait", "--gait", "folder.gait.xml"]);
    assert_error(
        "gait",
        &outcome,
        "folder.gait.xml:3:9",
        &["sub: is a folder", "'file' attribute"],
    );
    let clip = std::fs::read_to_string(dir.join("idle.clip.xml"))
        .unwrap()
        .replace("humanoid.skeleton.xml", "sub");
    std::fs::write(dir.join("folder.clip.xml"), clip).unwrap();
    let outcome = run_crowd(&dir, &["inspect", "folder.clip.xml"]);
    assert_error(
        "clip",
        &outcome,
        "folder.clip.xml:",
        &["sub: is a folder", "'skeleton' attribute"],
    );

    // Scaled down, the plaza keeps its region clear of the fountain.
    for agents in ["1", "5"] {
        let outcome = run_crowd(
            &dir,
            &["simulate", "plaza", "--agents", agents, "--seconds", "1"],
        );
        assert_eq!(outcome.code, 0, "{agents}: {}", outcome.stderr);
    }
    // RVO2's steps of 0.25 s are split for bodies, and said so.
    let outcome = run_crowd(&dir, &["simulate", "blocks", "--bodies", "--seconds", "1"]);
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    assert!(
        outcome
            .stderr
            .contains("stepped every 0.03125 s (8 steps each)"),
        "{}",
        outcome.stderr
    );
    assert!(
        outcome.stdout.contains("32 steps of 0.03125 s"),
        "{}",
        outcome.stdout
    );
    // Nobody has arrived: the detours are none, not 0.
    let outcome = run_crowd(
        &dir,
        &[
            "simulate",
            "circle",
            "--seconds",
            "1",
            "--metrics",
            "m.json",
        ],
    );
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    assert!(
        outcome.stdout.contains("time ratio none, path ratio none"),
        "{}",
        outcome.stdout
    );
    let metrics: Value =
        serde_json::from_slice(&std::fs::read(dir.join("m.json")).unwrap()).unwrap();
    assert!(
        metrics["time_ratio"].is_null() && metrics["path_ratio"].is_null(),
        "{metrics}"
    );
    let outcome = run_crowd(&dir, &["simulate", "plaza", "--seconds", "1"]);
    assert!(
        outcome.stdout.contains("reached a goal"),
        "{}",
        outcome.stdout
    );
}

#[test]
fn bench_charts_a_scenario_and_refuses_outputs_it_cannot_write() {
    let dir = temp_dir("bench-chart");
    let bench = |plot: &str| {
        run_crowd(
            &dir,
            &[
                "bench",
                "--scenario",
                "circle",
                "--agents",
                "10,20",
                "--steps",
                "2",
                "--csv",
                "b.csv",
                "--plot",
                plot,
            ],
        )
    };
    let outcome = bench("chart.png");
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    let chart = std::fs::read(dir.join("chart.png")).unwrap();
    assert!(chart.starts_with(b"\x89PNG"));
    let outcome = bench("/dev/full");
    assert_error("device", &outcome, "/dev/full", &["not a regular file"]);
    std::fs::create_dir_all(dir.join("charts")).unwrap();
    let outcome = bench("charts");
    assert_error("folder", &outcome, "charts", &["is a folder"]);
    let outcome = bench("b.csv");
    assert_error(
        "same",
        &outcome,
        "b.csv",
        &["--plot and --csv name the same file"],
    );
}

/// [`interrupted`], then checks that the run left no file, not even a temporary one.
fn interrupt(dir: &Path, args: &[&str], ready: impl Fn() -> bool) {
    let stderr = interrupted(dir, args, ready);
    assert!(stderr.contains("interrupted"), "{args:?}: {stderr}");
    let left: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(left.is_empty(), "{args:?} left {left:?}");
}

#[test]
fn interrupted_runs_leave_no_file() {
    let dir = temp_dir("interrupted");
    let partial = |name: &str| {
        let dir = dir.clone();
        let prefix = format!(".{name}.");
        move || {
            std::fs::read_dir(&dir).unwrap().any(|e| {
                e.unwrap()
                    .file_name()
                    .to_string_lossy()
                    .starts_with(&prefix)
            })
        }
    };
    interrupt(
        &dir,
        &[
            "simulate",
            "circle",
            "--agents",
            "4000",
            "--trace",
            "t.csv",
            "--trace-every",
            "1",
            "--metrics",
            "m.json",
        ],
        partial("t.csv"),
    );
    interrupt(
        &dir,
        &[
            "gait", "--ramp", "0:4:3000", "--json", "g.json", "--csv", "g.csv",
        ],
        partial("g.json"),
    );
    let begun = std::time::Instant::now();
    interrupt(
        &dir,
        &[
            "bench",
            "--scenario",
            "circle",
            "--agents",
            "2000",
            "--steps",
            "100000",
            "--csv",
            "b.csv",
            "--plot",
            "b.png",
        ],
        move || begun.elapsed().as_secs() >= 3,
    );
}

#[test]
fn options_that_would_be_ignored_or_clash_are_refused() {
    let dir = temp_dir("options");
    let outcome = run_crowd(
        &dir,
        &[
            "simulate",
            "circle",
            "--trace",
            "x.csv",
            "--metrics",
            "./x.csv",
        ],
    );
    assert_error(
        "same",
        &outcome,
        "x.csv",
        &["--trace and --metrics name the same file"],
    );
    let outcome = run_crowd(&dir, &["gait", "--json", "x.json", "--csv", "x.json"]);
    assert_error(
        "same",
        &outcome,
        "x.json",
        &["--csv and --json name the same file"],
    );
    let gait = common::repo_path("keyframes/humanoid.gait.xml");
    let gait = gait.to_str().unwrap();
    let outcome = run_crowd(&dir, &["simulate", "circle", "--gait", gait]);
    assert_eq!(outcome.code, 1, "{}", outcome.stderr);
    assert!(
        outcome.stderr.contains("add --bodies"),
        "{}",
        outcome.stderr
    );
    let outcome = run_crowd(&dir, &["render", "--gait", gait, "--frames", "1"]);
    assert_eq!(outcome.code, 1, "{}", outcome.stderr);
    assert!(
        outcome.stderr.contains("--speeds wave"),
        "{}",
        outcome.stderr
    );
    for (args, needle) in [
        (
            &["simulate", "circle", "--seconds", "-inf"][..],
            "from 0.001",
        ),
        (
            &["simulate", "circle", "--agents", "-5"][..],
            "from 1 to 4000000",
        ),
        (
            &["gait", "--gait", gait, "--clips", "walk"][..],
            "cannot be used with '--clips",
        ),
        (
            &["render", "--scenario", "plaza", "--clips", "walk"][..],
            "cannot be used with '--clips",
        ),
        (
            &["render", "--scenario", "plaza", "--speeds", "wave"][..],
            "cannot be used with '--speeds",
        ),
        (
            &["bench", "--scenario", "circle", "--agents", "10000000"][..],
            "from 1 to 4000000",
        ),
    ] {
        let outcome = run_crowd(&dir, args);
        assert_eq!(outcome.code, 2, "{args:?}: {}", outcome.stderr);
        assert!(
            outcome.stderr.contains(needle),
            "{args:?}: {}",
            outcome.stderr
        );
    }
    let outcome = run_crowd(&dir, &["inspect", "bottleneck"]);
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    assert!(
        outcome.stdout.contains("50 agents") && outcome.stdout.contains("through 2 waypoints"),
        "{}",
        outcome.stdout
    );
}
