//! The viewer in a real window on a virtual display (Xvfb), on lavapipe with validation on:
//! it opens, presents frames, rebuilds its swapchain on a resize, turns the selected agent by
//! the expected angle, and closes on Esc. `xvfb-run` is required (make test installs it).

use std::process::Command;
use std::sync::Mutex;

/// `xvfb-run -a` picks a free display number by looking for lock files, which two runs started
/// at once can both pick: the tests take turns.
static DISPLAY: Mutex<()> = Mutex::new(());

fn view(script: &str) -> (bool, String, String) {
    view_with(&[], script)
}

fn view_with(extra: &[&str], script: &str) -> (bool, String, String) {
    let _turn = DISPLAY
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1024x768x24"])
        .arg(env!("CARGO_BIN_EXE_crowd"))
        .args([
            "view",
            "--humans",
            "40",
            "--size",
            "480x320",
            "--validation",
            "--script",
            script,
        ])
        .args(extra)
        .output()
        .unwrap_or_else(|e| {
            panic!("the viewer tests need xvfb-run (apt-get install xvfb xauth): {e}")
        });
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn number_after(text: &str, label: &str) -> f32 {
    let at = text
        .find(label)
        .unwrap_or_else(|| panic!("no '{label}' in:\n{text}"))
        + label.len();
    text[at..]
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
        .find(|s| !s.is_empty())
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn the_viewer_presents_resizes_turns_and_quits_on_escape() {
    let (ok, stdout, stderr) =
        view("press 1; wait 0.2; hold Left 1.0; resize 360x240; wait 0.3; press Escape");
    assert!(ok, "viewer failed:\n{stdout}\n{stderr}");
    assert!(!stderr.contains("validation error"), "{stderr}");
    let frames = number_after(&stdout, "presented ");
    assert!(frames >= 40.0, "only {frames} frames presented:\n{stdout}");
    let builds = number_after(&stdout, "swapchain built ");
    assert!(
        builds >= 2.0,
        "the resize did not rebuild the swapchain:\n{stdout}"
    );
    // One second of Left at 90 degrees a second, in the script's fixed 1/30 s steps.
    let (now, was) = (
        number_after(&stdout, "heading "),
        number_after(&stdout, "(was "),
    );
    let turned = (now - was).rem_euclid(360.0);
    assert!(
        (turned - 90.0).abs() < 0.5,
        "turned {turned} degrees, expected 90:\n{stdout}"
    );
    assert!(
        stdout.contains("clip walk"),
        "key 1 picks the crowd's first clip:\n{stdout}"
    );
}

#[test]
fn the_viewer_steers_speed_selection_and_clip() {
    let (ok, stdout, stderr) =
        view("press Tab; hold Up 1.0; hold Right 0.5; press 2; wait 0.1; press Escape");
    assert!(ok, "viewer failed:\n{stdout}\n{stderr}");
    assert!(
        stdout.contains("selected    agent 1:"),
        "Tab selects the next agent:\n{stdout}"
    );
    let (now, was) = (
        number_after(&stdout, "heading "),
        number_after(&stdout, "(was "),
    );
    let turned = (was - now).rem_euclid(360.0);
    assert!(
        (turned - 45.0).abs() < 0.5,
        "turned {turned} degrees right, expected 45:\n{stdout}"
    );
    assert!(
        number_after(&stdout, "rate ") > 1.3,
        "Up speeds the agent up:\n{stdout}"
    );
    assert!(
        stdout.contains("clip run"),
        "key 2 picks the crowd's second clip:\n{stdout}"
    );
}

#[test]
fn a_walker_follows_up_down_through_its_gait_and_turns_at_its_own_rate() {
    // Down until it stands, then Up for 1 s asks for 1 m/s: a walk; Left for 1 s turns the desired direction by 90
    // degrees, and the body follows within its 270 degrees a second.
    let (ok, stdout, stderr) = view_with(
        &["--speeds", "wave"],
        "hold Down 5; hold Up 1.0; wait 1.5; hold Left 1.0; wait 0.5; press Escape",
    );
    assert!(ok, "viewer failed:\n{stdout}\n{stderr}");
    assert!(
        stdout.contains("(on the speed wave, gait idle, walk, run)"),
        "{stdout}"
    );
    let speed = number_after(&stdout, "), speed ");
    assert!((speed - 1.0).abs() < 0.02, "speed {speed}:\n{stdout}");
    assert!(stdout.contains("gait walk 1.00"), "{stdout}");
    let (now, was) = (
        number_after(&stdout, "heading "),
        number_after(&stdout, "(was "),
    );
    let turned = (now - was).rem_euclid(360.0);
    assert!(
        (turned - 90.0).abs() < 0.5,
        "turned {turned} degrees, expected 90:\n{stdout}"
    );
    // Held Up long enough, it runs as fast as the gait goes (the run at 130%, 4.29 m/s).
    let (ok, stdout, stderr) = view_with(&["--speeds", "wave"], "hold Up 5; wait 1; press Escape");
    assert!(ok, "viewer failed:\n{stdout}\n{stderr}");
    let speed = number_after(&stdout, "), speed ");
    assert!((speed - 4.29).abs() < 0.01, "speed {speed}:\n{stdout}");
    assert!(stdout.contains("gait run 1.00"), "{stdout}");
}

#[test]
fn a_scenario_runs_live_and_its_selected_agent_is_steered_among_the_others() {
    // The crossing's first agent, steered north by the keys, through the other flow: stepped on
    // the GPU (the default) and by the CPU reference.
    for (backend, said) in [(None, "GPU"), (Some("cpu"), "CPU")] {
        let mut args = vec!["--scenario", "crossing"];
        args.extend(backend.map(|b| ["--backend", b]).iter().flatten());
        let (ok, stdout, stderr) = view_with(
            &args,
            "wait 0.5; hold Left 1.0; hold Up 1.0; wait 1.0; press Escape",
        );
        assert!(ok, "viewer failed:\n{stdout}\n{stderr}");
        assert!(
            stdout.contains(&format!(
                "200 humans (scenario crossing, simulated on the {said})"
            )),
            "{stdout}"
        );
        // Its desired speed is what the keys set: its own preferred speed, plus a second of Up.
        let desired = number_after(&stdout, "(desired ");
        assert!(desired > 1.5, "{said}: {stdout}");
        let speed = number_after(&stdout, "), speed ");
        assert!(
            speed > 0.5,
            "{said}: the steered agent does not move:\n{stdout}"
        );
    }
}

#[test]
fn without_a_display_the_viewer_says_what_to_do() {
    let out = Command::new(env!("CARGO_BIN_EXE_crowd"))
        .args(["view", "--humans", "5"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("crowd render") && stderr.contains("xvfb-run"),
        "{stderr}"
    );
}

#[test]
fn a_replay_is_scrubbed_frame_by_frame_and_second_by_second() {
    let dir = std::env::temp_dir().join(format!("crowd-view-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = dir.join("run.crowdrun");
    let recorded = Command::new(env!("CARGO_BIN_EXE_crowd"))
        .args([
            "simulate",
            "crossing",
            "--agents",
            "24",
            "--bodies",
            "--seconds",
            "3",
            "--record",
        ])
        .arg(&run)
        .output()
        .unwrap();
    assert!(
        recorded.status.success(),
        "{}",
        String::from_utf8_lossy(&recorded.stderr)
    );
    let run = run.to_str().unwrap();
    // Paused at once on frame 10; three frames on, one back, a second on: frame 42.
    let (ok, stdout, stderr) = view_with(
        &["--replay", run, "--from", "10"],
        "press Space; press Period; press Period; press Period; press Comma; press ]; wait 0.2; press Escape",
    );
    assert!(ok, "viewer failed:\n{stdout}\n{stderr}");
    assert!(
        stdout.contains("replay      recorded frame 42 of 0 to 90"),
        "{stdout}"
    );
    // Playing on past the end holds the last frame; a second back from there; Home: frame 0.
    let (ok, stdout, stderr) =
        view_with(&["--replay", run, "--from", "85"], "wait 1; press Escape");
    assert!(ok, "viewer failed:\n{stdout}\n{stderr}");
    assert!(stdout.contains("recorded frame 90 of 0 to 90"), "{stdout}");
    let (ok, stdout, stderr) = view_with(
        &["--replay", run, "--from", "85"],
        "wait 1; press [; press Escape",
    );
    assert!(ok, "viewer failed:\n{stdout}\n{stderr}");
    assert!(stdout.contains("recorded frame 60 of 0 to 90"), "{stdout}");
    let (ok, stdout, stderr) = view_with(
        &["--replay", run, "--from", "50"],
        "wait 0.3; press Home; press Escape",
    );
    assert!(ok, "viewer failed:\n{stdout}\n{stderr}");
    assert!(stdout.contains("recorded frame 0 of 0 to 90"), "{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}
