//! The `crowd` command line: the `poses` JSON contract and `inspect`.

use std::process::Command;

use crowd::anim::poses::model_poses;
use crowd::asset;

fn crowd(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_crowd"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn poses_prints_the_documented_json() {
    let out = crowd(&["poses", "keyframes/walk.clip.xml", "--times", "0,0.1,0.5"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("valid JSON");

    let (skeleton, clip) = asset::load_clip(&asset::clip_path("walk"), None).unwrap();
    let names: Vec<&str> = doc["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let expected: Vec<&str> = skeleton.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, expected);
    let parents: Vec<i64> = doc["parents"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_i64().unwrap())
        .collect();
    assert_eq!(parents[0], -1);
    assert!(parents
        .iter()
        .enumerate()
        .skip(1)
        .all(|(i, &p)| p >= 0 && (p as usize) < i));

    let frames = doc["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 3);
    let times = [0.0f32, 0.1, 0.5];
    let reference = model_poses(&skeleton, &clip, &times);
    for (f, frame) in frames.iter().enumerate() {
        assert_eq!(frame["time"].as_f64().unwrap() as f32, times[f]);
        let model = frame["model"].as_array().unwrap();
        assert_eq!(model.len(), skeleton.len());
        for (j, m) in model.iter().enumerate() {
            let values: Vec<f32> = m
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap() as f32)
                .collect();
            // Column-major, and exactly the reference (the printed decimals read back as the same f32).
            assert_eq!(
                values,
                reference[f][j].to_cols_array(),
                "frame {f} joint {j}"
            );
        }
    }
}

#[test]
fn poses_wraps_looping_clips() {
    let a = crowd(&["poses", "walk", "--times", "0.3"]);
    let b = crowd(&["poses", "walk", "--times", "1.42"]); // 0.3 + the 1.12 s cycle
    let json = |o: &std::process::Output| -> serde_json::Value {
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let (a, b) = (json(&a), json(&b));
    for (ma, mb) in a["frames"][0]["model"]
        .as_array()
        .unwrap()
        .iter()
        .zip(b["frames"][0]["model"].as_array().unwrap())
    {
        for (x, y) in ma.as_array().unwrap().iter().zip(mb.as_array().unwrap()) {
            assert!((x.as_f64().unwrap() - y.as_f64().unwrap()).abs() < 1e-5);
        }
    }
}

#[test]
fn inspect_summarises_clips_and_skeletons() {
    let out = crowd(&["inspect", "keyframes/walk.clip.xml"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    for needle in [
        "keys        9",
        "loop        yes",
        "ground      1.07 m/s",
        "duration    1.120 s",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
    let out = crowd(&["inspect", "keyframes/humanoid.skeleton.xml"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("joints      17") && text.contains("l_ankle"),
        "{text}"
    );
}

#[test]
fn poses_reads_gltf_and_bvh_with_their_own_joint_names() {
    let json = |args: &[&str]| -> serde_json::Value {
        let out = crowd(args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let fox = "tests/data/gltf/Fox.glb";
    let walk = json(&["poses", fox, "--anim", "Walk", "--times", "0.2,0.9"]);
    assert_eq!(walk["joints"][0], "_rootJoint");
    assert_eq!(walk["frames"].as_array().unwrap().len(), 2);
    // Without --loop the last key holds after the end; with it the clip wraps.
    let d = 0.7083333f32; // Fox's Walk ends at 0.708 s
    let held = json(&[
        "poses",
        fox,
        "--anim",
        "Walk",
        "--times",
        &format!("{d},{}", d + 0.3),
    ]);
    assert_eq!(held["frames"][0]["model"], held["frames"][1]["model"]);
    let looped = json(&[
        "poses",
        fox,
        "--anim",
        "Walk",
        "--loop",
        "--times",
        &format!("0.2,{}", 0.2 + d),
    ]);
    let (a, b) = (&looped["frames"][0]["model"], &looped["frames"][1]["model"]);
    let max_diff = a
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|m| m.as_array().unwrap())
        .zip(
            b.as_array()
                .unwrap()
                .iter()
                .flat_map(|m| m.as_array().unwrap()),
        )
        .map(|(x, y)| (x.as_f64().unwrap() - y.as_f64().unwrap()).abs())
        .fold(0.0, f64::max);
    assert!(max_diff < 1e-3, "a loop of the walk differs by {max_diff}");

    let bvh = json(&[
        "poses",
        "tests/data/bvh/cmu_cgspeed/02_01.bvh",
        "--times",
        "0.5",
    ]);
    assert_eq!(bvh["joints"][0], "Hips");
    assert_eq!(bvh["joints"].as_array().unwrap().len(), 31);

    let out = crowd(&["poses", fox, "--anim", "Dance", "--times", "0"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("no animation 'Dance'; the file has: 0 (Survey), 1 (Walk), 2 (Run)"));
}

#[test]
fn bench_prints_a_table_and_writes_csv_and_chart() {
    let dir = std::env::temp_dir().join(format!("crowd-test-{}-bench", std::process::id()));
    let (csv, png) = (dir.join("b.csv"), dir.join("b.png"));
    let out = Command::new(env!("CARGO_BIN_EXE_crowd"))
        .args([
            "bench",
            "--humans",
            "16,64",
            "--frames",
            "3",
            "--size",
            "160x90",
            "--validation",
        ])
        .arg("--csv")
        .arg(&csv)
        .arg("--plot")
        .arg(&png)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}{text}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("device ") && text.contains("cpu "),
        "names the CPU and the device:\n{text}"
    );
    let backends = [
        "cpu_reference",
        "cpu_fast_1thread",
        "cpu_fast_threads",
        "gpu_compute_readback",
        "gpu_frame",
        "gpu_frame_no_lod",
        "gpu_frame_inside",
    ];
    let csv_text = std::fs::read_to_string(&csv).unwrap();
    for backend in backends {
        assert!(text.contains(backend), "table lacks {backend}:\n{text}");
        for humans in ["16", "64"] {
            let row = csv_text
                .lines()
                .find(|l| l.starts_with(&format!("{backend},{humans},")))
                .unwrap_or_else(|| panic!("no CSV row for {backend} at {humans}:\n{csv_text}"));
            let ms: f64 = row.split(',').nth(4).unwrap().parse().unwrap();
            assert!(ms > 0.0 && ms.is_finite(), "{row}");
        }
    }
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let info = decoder.read_info().unwrap().info().clone();
    assert!(info.width >= 800 && info.height >= 500);
}
