//! Scenario files: the shipped ones load and their agents arrive; bad ones are refused with the
//! file, the line and what to fix; `crowd simulate` prints and writes the metrics.

mod common;

use std::path::Path;

use crowd::asset;
use crowd::sim::scenario::Simulation;

fn error_of(text: &str) -> String {
    let path = Path::new("bad.scenario.xml");
    match asset::scenario::parse(text, path) {
        Ok(file) => match Simulation::new(&file.scenario, 1) {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(e) => asset::scenario::invalid(path, e).to_string(),
        },
        Err(e) => e.to_string(),
    }
}

const GROUP: &str = r#"<group count="4" speed="1.3" radius="0.3"><circle center="0 0" radius="5"/><antipode center="0 0"/></group>"#;

#[test]
fn every_shipped_scenario_loads_and_places_its_agents() {
    for name in asset::SHIPPED_SCENARIOS {
        let file = asset::scenario::load(&asset::scenario_path(name))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let sim = Simulation::new(&file.scenario, 1).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!sim.is_empty(), "{name}");
    }
}

#[test]
fn bad_scenario_files_name_the_file_the_line_and_what_to_fix() {
    let cases: Vec<(String, &[&str])> = vec![
        (
            format!(r#"<scenario dt="0" seconds="10">{GROUP}</scenario>"#),
            &["bad.scenario.xml:1", "'dt' is 0", "from 0.001 to 1"],
        ),
        (
            format!(r#"<scenario dt="-0.1" seconds="10">{GROUP}</scenario>"#),
            &["'dt' is -0.1"],
        ),
        (
            r#"<scenario dt="0.1" seconds="10"><group count="4" speed="0" radius="0.3"><circle center="0 0" radius="5"/><antipode center="0 0"/></group></scenario>"#.into(),
            &["'speed' is 0"],
        ),
        (
            r#"<scenario dt="0.1" seconds="10"><group count="4" speed="1" radius="-1"><circle center="0 0" radius="5"/><antipode center="0 0"/></group></scenario>"#.into(),
            &["'radius' is -1"],
        ),
        (
            format!(r#"<scenario dt="0.1" seconds="10">{GROUP}<obstacle points="0 0, 1 0"/></scenario>"#),
            &["at least 3 points, found 2", "<wall"],
        ),
        (
            format!(r#"<scenario dt="0.1" seconds="10">{GROUP}<obstacle points="0 0, 0 1, 1 0"/></scenario>"#),
            &["clockwise", "anticlockwise"],
        ),
        (
            format!(r#"<scenario dt="0.1" seconds="10">{GROUP}<measure area="0 0, 0 1, 1 0"/></scenario>"#),
            &["bad.scenario.xml:1:", "the area goes clockwise"],
        ),
        (
            format!(r#"<scenario dt="0.1" seconds="10">{GROUP}<measure line="0 0, 1 0, 2 0"/></scenario>"#),
            &["a line is 2 different points, not 3"],
        ),
        (
            format!(r#"<scenario dt="0.1" seconds="10">{GROUP}<measure name="m"/></scenario>"#),
            &["either area=", "or line="],
        ),
        (
            format!(r#"<scenario dt="0.1" seconds="10">{GROUP}<obstacle points="4 -1, 6 -1, 6 1, 4 1"/></scenario>"#),
            &["bad.scenario.xml", "group 1", "inside or against an obstacle"],
        ),
        (
            r#"<scenario dt="0.1" seconds="10"><group count="50" speed="1" radius="0.3"><circle center="0 0" radius="1"/><antipode center="0 0"/></group></scenario>"#.into(),
            &["overlap", "more room"],
        ),
        (
            r#"<scenario dt="0.1" seconds="10"><group count="4" speed="1" radius="0.3"><circle center="0 0" radius="5"/><goal at="20 0"/></group><obstacle points="19 -1, 21 -1, 21 1, 19 1"/></scenario>"#.into(),
            &["goal at (20.00, 0.00)", "inside or against an obstacle"],
        ),
        (
            r#"<scenario dt="0.1" seconds="10"><group count="4" speed="1" radius="0.3"><antipode center="0 0"/></group></scenario>"#.into(),
            &["needs a start"],
        ),
        (
            format!(r#"<scenario dt="0.1" seconds="10">{GROUP}<crowd/></scenario>"#),
            &["unknown element <crowd>"],
        ),
        (
            format!(r#"<scenario dt="0.1" seconds="10" gait="../elsewhere.gait.xml">{GROUP}</scenario>"#),
            &["gait:"],
        ),
        (
            format!(r#"<scenario dt="0.1" seconds="10">{GROUP}<obstacle points="0 0, 1 nan, 1 1"/></scenario>"#),
            &["point 2", "'x z'"],
        ),
        (
            r#"<scenario dt="0.1" seconds="10"><group count="4" speed="1" radius="0.3">"#.into(),
            &["bad.scenario.xml:1:"],
        ),
        (
            r#"<scenario dt="0.1" seconds="10"><group count="4" speed="1" radius="0.3"><circle center="0 0" radius="5"/><waypoints points="1 0 | 1 0, 5 5"/></group></scenario>"#.into(),
            &["bad.scenario.xml:1:", "waypoint 1 is \"1 0 | 1 0\"", "'x z | x z', two different ends"],
        ),
        (
            r#"<scenario dt="0.1" seconds="10"><group count="4" speed="1" radius="0.3"><circle center="0 0" radius="5"/><waypoints points="1 0 | 2 0 | 3 0"/></group></scenario>"#.into(),
            &["waypoint 1 is"],
        ),
        (
            format!(r#"<scenario dt="0.1" seconds="10"><avoidance model="social"/>{GROUP}</scenario>"#),
            &["bad.scenario.xml:1:", "model 'social'", "'pedestrian'"],
        ),
        (
            format!(r#"<scenario dt="0.1" seconds="10"><avoidance keep-right="left"/>{GROUP}</scenario>"#),
            &["keep-right 'left'", "'oncoming'"],
        ),
        (
            format!(r#"<scenario dt="0.1" seconds="10"><periodic x="-5 5"/>{GROUP}</scenario>"#),
            &["bad.scenario.xml:1:", "period is 10 m long", "at least 3 times the neighbour distance (15 m)"],
        ),
        (
            format!(r#"<scenario dt="0.1" seconds="10"><periodic x="5 -5"/>{GROUP}</scenario>"#),
            &["the end must lie beyond the start"],
        ),
        (
            format!(r#"<scenario dt="0.1" seconds="10"><periodic x="-50 50"/><periodic x="-50 50"/>{GROUP}</scenario>"#),
            &["one <periodic>"],
        ),
        (
            r#"<scenario dt="0.1" seconds="10"><group count="4" speed="1" radius="0.3"><hexagonal min="0 0" max="4 4"/><heading direction="0 0"/></group></scenario>"#.into(),
            &["bad.scenario.xml:1:", "the direction has no length"],
        ),
        (
            r#"<scenario dt="0.1" seconds="10"><group count="100" speed="1" radius="0.3"><hexagonal min="0 0" max="3 3"/><heading direction="1 0"/></group></scenario>"#.into(),
            &["overlap", "more room"],
        ),
    ];
    for (text, wanted) in cases {
        let message = error_of(&text);
        for w in wanted {
            assert!(message.contains(w), "{message}\nlacks '{w}' for:\n{text}");
        }
    }
}

#[test]
fn crowd_simulate_prints_and_writes_the_metrics() {
    let dir = common::temp_dir("simulate");
    let outcome = common::run_crowd(
        &dir,
        &[
            "simulate",
            "circle",
            "--agents",
            "100",
            "--metrics",
            "out/m.json",
            "--trace",
            "t.csv",
            "--trace-every",
            "30",
        ],
    );
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    assert!(
        outcome.stdout.contains("reached     100.0%"),
        "{}",
        outcome.stdout
    );
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("out/m.json")).unwrap()).unwrap();
    for key in [
        "agents",
        "steps",
        "dt",
        "radius",
        "reached",
        "stuck",
        "collisions_per_agent_step",
        "max_penetration_m",
        "obstacle_penetrations",
        "time_ratio",
        "path_ratio",
        "planted_foot_speed_p95",
        "ms_per_step",
        "backend",
        "device",
    ] {
        assert!(m.get(key).is_some(), "no {key} in {m}");
    }
    assert_eq!(m["agents"], 100);
    assert_eq!(m["reached"], 1.0);
    let trace = std::fs::read_to_string(dir.join("t.csv")).unwrap();
    assert!(
        trace.starts_with("step,agent,x,z,vx,vz\n0,0,"),
        "{}",
        &trace[..80]
    );
    // A circle of 100 keeps the spacing of 250: radius 39.79 x 100 / 250.
    let first: Vec<f32> = trace
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((first[2] - 39.79 * 100.0 / 250.0).abs() < 1e-3, "{first:?}");
    let bad = common::run_crowd(&dir, &["simulate", "nowhere"]);
    assert_eq!(bad.code, 1);
    assert!(bad.stderr.contains("nowhere"), "{}", bad.stderr);
}

#[test]
fn crowd_simulate_on_the_gpu_traces_and_measures_as_the_cpu_does() {
    let dir = common::temp_dir("simulate-gpu");
    let run = |backend: &str| {
        let trace = format!("{backend}.csv");
        let metrics = format!("{backend}.json");
        let outcome = common::run_crowd(
            &dir,
            &[
                "simulate",
                "bottleneck",
                "--seconds",
                "10",
                "--backend",
                backend,
                "--validation",
                "--trace",
                &trace,
                "--trace-every",
                "50",
                "--metrics",
                &metrics,
            ],
        );
        assert_eq!(outcome.code, 0, "{}", outcome.stderr);
        let m: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join(&metrics)).unwrap()).unwrap();
        let rows: Vec<Vec<f32>> = std::fs::read_to_string(dir.join(&trace))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        (m, rows)
    };
    let (cpu, cpu_rows) = run("cpu");
    let (gpu, gpu_rows) = run("gpu");
    assert_eq!(gpu["backend"], "gpu");
    assert_eq!(gpu["steps"], cpu["steps"]);
    assert_eq!(gpu["obstacle_penetrations"], 0);
    // Every 50 steps and at the end, the same agents at the same steps, in the same places
    // within what rounding parts in 300 steps of a jam at a door.
    assert_eq!(gpu_rows.len(), cpu_rows.len());
    assert_eq!(gpu_rows.len(), 50 * (300 / 50 + 1));
    for (c, g) in cpu_rows.iter().zip(&gpu_rows) {
        assert_eq!(c[..2], g[..2]);
        let apart = ((c[2] - g[2]).powi(2) + (c[3] - g[3]).powi(2)).sqrt();
        assert!(apart < 0.05, "step {} agent {}: {c:?} / {g:?}", c[0], c[1]);
    }
}

#[test]
fn a_scenario_naming_a_missing_gait_says_which_file() {
    let dir = common::temp_dir("scenario-gait");
    std::fs::write(
        dir.join("walk.scenario.xml"),
        format!(r#"<scenario dt="0.05" seconds="1" gait="nowhere.gait.xml">{GROUP}</scenario>"#),
    )
    .unwrap();
    let out = common::run_crowd(
        &dir,
        &[
            "render",
            "--scenario",
            "walk.scenario.xml",
            "--frames",
            "1",
            "--no-gif",
        ],
    );
    assert_eq!(out.code, 1, "{}", out.stderr);
    assert!(out.stderr.contains("nowhere.gait.xml"), "{}", out.stderr);
}

#[test]
fn crowd_bench_times_a_scenarios_step_on_both_backends() {
    let dir = common::temp_dir("bench-scenario");
    let out = common::run_crowd(
        &dir,
        &[
            "bench",
            "--scenario",
            "circle",
            "--agents",
            "50,100",
            "--steps",
            "3",
            "--csv",
            "b.csv",
            "--validation",
        ],
    );
    assert_eq!(out.code, 0, "{}", out.stderr);
    let csv = std::fs::read_to_string(dir.join("b.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    // The CPU on one thread and, where there are more cores, on all of them; then the GPU.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let backends: &[&str] = if cores > 1 {
        &["cpu", "cpu_threads", "gpu"]
    } else {
        &["cpu", "gpu"]
    };
    let expected: Vec<(usize, &str)> = [50, 100]
        .iter()
        .flat_map(|&a| backends.iter().map(move |&b| (a, b)))
        .collect();
    assert_eq!(rows.len(), expected.len(), "{csv}");
    for (row, (agents, backend)) in rows.iter().zip(expected) {
        let fields: Vec<&str> = row.split(',').collect();
        assert_eq!(
            (fields[1], fields[2]),
            (agents.to_string().as_str(), backend),
            "{row}"
        );
        let ms: f64 = fields[3].parse().unwrap();
        assert!(ms > 0.0 && ms.is_finite(), "{row}");
    }
}

#[test]
fn the_gpu_backend_runs_a_long_scenario_to_its_end() {
    // 9,600 steps of wanderers, who never all arrive: the checks for arrival come after runs
    // of 1, 2, 4 ... up to 128 steps, then every 128, 82 checks in all.
    let dir = common::temp_dir("simulate-gpu-long");
    let outcome = common::run_crowd_within(
        &dir,
        &[
            "simulate",
            "plaza",
            "--agents",
            "20",
            "--seconds",
            "320",
            "--backend",
            "gpu",
        ],
        std::time::Duration::from_secs(120),
    );
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    assert!(
        outcome.stdout.contains("20 agents, 9600 steps"),
        "{}",
        outcome.stdout
    );
}

/// A trajectory file of `crowd simulate --trajectories`: its frame rate, and per frame the
/// agents' (x, y) in order.
fn read_trajectories(path: &std::path::Path) -> (f64, Vec<Vec<(f32, f32)>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let rate = text
        .lines()
        .find_map(|l| l.strip_prefix("# framerate: ")?.strip_suffix(" fps"))
        .expect("a frame rate in the header")
        .parse()
        .unwrap();
    let mut frames: Vec<Vec<(f32, f32)>> = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let v: Vec<&str> = line.split_whitespace().collect();
        let (id, frame): (usize, usize) = (v[0].parse().unwrap(), v[1].parse().unwrap());
        if frames.len() == frame {
            frames.push(Vec::new());
        }
        assert_eq!(
            (frames.len() - 1, frames[frame].len()),
            (frame, id),
            "{line}"
        );
        frames[frame].push((v[2].parse().unwrap(), v[3].parse().unwrap()));
        assert_eq!(v[4], "0");
    }
    (rate, frames)
}

#[test]
fn measures_agree_with_the_trajectories_on_both_backends() {
    // The area from x -2 to 2 across the 5 m corridor, the line at x = 0, as the scenario
    // file has them; density and flow worked out here from the trajectories alone.
    let dir = common::temp_dir("measures");
    let scenario = common::repo_path("tests/data/measured-corridor.scenario.xml");
    for backend in ["cpu", "gpu"] {
        let outcome = common::run_crowd(
            &dir,
            &[
                "simulate",
                scenario.to_str().unwrap(),
                "--backend",
                backend,
                "--validation",
                "--trajectories",
                "t.txt",
                "--metrics",
                "m.json",
                "--measurements",
                "m.csv",
            ],
        );
        assert_eq!(outcome.code, 0, "{}", outcome.stderr);
        let (rate, frames) = read_trajectories(&dir.join("t.txt"));
        assert!((rate - 30.0).abs() < 1e-3, "{rate}");
        assert_eq!(frames.len(), 1201, "{backend}: the start and 1200 steps");
        let inside = frames[1..]
            .iter()
            .flatten()
            .filter(|(x, y)| x.abs() < 2.0 && y.abs() < 2.5)
            .count();
        let density = inside as f64 / (1200.0 * 20.0);
        let crossed = (1..frames.len())
            .map(|f| {
                frames[f]
                    .iter()
                    .zip(&frames[f - 1])
                    .filter(|(now, before)| before.0 < 0.0 && now.0 >= 0.0)
                    .count()
            })
            .sum::<usize>();
        let m: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("m.json")).unwrap()).unwrap();
        let (area, line) = (&m["measures"][0], &m["measures"][1]);
        assert_eq!(
            (area["name"].as_str(), line["name"].as_str()),
            (Some("middle"), Some("gate"))
        );
        let ours = area["density"].as_f64().unwrap();
        assert!(
            (ours - density).abs() < 1e-9,
            "{backend}: {ours} against {density}"
        );
        assert!(
            density > 0.1,
            "{backend}: the block passes through the area: {density}"
        );
        assert_eq!(line["left"], crossed, "{backend}");
        assert_eq!(
            (crossed, line["right"].as_u64()),
            (56, Some(0)),
            "{backend}"
        );
        let flow = line["flow"].as_f64().unwrap();
        assert!(
            (flow - 56.0 / (1200.0 / rate)).abs() < 1e-3,
            "{backend}: {flow}"
        );
        let speed = area["speed"].as_f64().unwrap();
        assert!((1.0..1.6).contains(&speed), "{backend}: {speed} m/s");
        // A row a second, whose crossings add up to the run's.
        let csv = std::fs::read_to_string(dir.join("m.csv")).unwrap();
        let rows: Vec<&str> = csv.lines().collect();
        assert_eq!(
            rows[0],
            "time,middle density,middle speed,gate crossings,gate flow"
        );
        assert_eq!(rows.len(), 41, "{backend}: a header and 40 seconds");
        let total: u64 = rows[1..]
            .iter()
            .map(|r| r.split(',').nth(3).unwrap().parse::<u64>().unwrap())
            .sum();
        assert_eq!(total, 56, "{backend}");
    }
}

#[test]
fn the_bottleneck_study_measures_the_flow_through_each_door() {
    // A 2.5 m door, as wide as the experiments' widest: 150 ORCA agents out within a minute,
    // at a flow per metre near the experiments' 1.9 (Seyfried 2009, Kretz 2006, Liddle 2011).
    let dir = common::temp_dir("study-bottleneck");
    let outcome = common::run_crowd(
        &dir,
        &[
            "study",
            "bottleneck",
            "--model",
            "orca",
            "--widths",
            "2.5",
            "--seeds",
            "1",
            "--seconds",
            "60",
            "--csv",
            "s.csv",
            "--plot",
            "s.png",
        ],
    );
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    let csv = std::fs::read_to_string(dir.join("s.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(
        rows[0],
        "width_m,seed,agents,out,stuck,first_s,last_s,flow_per_s,flow_per_m_s"
    );
    assert_eq!(rows.len(), 2, "{csv}");
    let v: Vec<&str> = rows[1].split(',').collect();
    assert_eq!(
        (v[0], v[1], v[2], v[3]),
        ("2.5", "1", "150", "150"),
        "{csv}"
    );
    let per_metre: f64 = v[8].parse().unwrap();
    assert!((1.5..=2.3).contains(&per_metre), "{per_metre} per m and s");
    assert!(std::fs::read(dir.join("s.png"))
        .unwrap()
        .starts_with(b"\x89PNG"));
}

#[test]
fn pedestrians_take_turns_through_a_narrow_door_on_both_backends() {
    // 50 people at 2 per square metre and a door of 0.8 m, one body wide: without turns the
    // two at its posts wait for each other and the room flows at 0.13-0.5 per m and s.
    for backend in ["cpu", "gpu"] {
        let dir = common::temp_dir(&format!("study-narrow-door-{backend}"));
        let outcome = common::run_crowd(
            &dir,
            &[
                "study",
                "bottleneck",
                "--model",
                "pedestrian",
                "--widths",
                "0.8",
                "--agents",
                "50",
                "--seeds",
                "1",
                "--seconds",
                "90",
                "--csv",
                "s.csv",
                "--plot",
                "s.png",
                "--backend",
                backend,
                "--validation",
            ],
        );
        assert_eq!(outcome.code, 0, "{backend}: {}", outcome.stderr);
        let csv = std::fs::read_to_string(dir.join("s.csv")).unwrap();
        let v: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
        assert_eq!((v[3], v[4]), ("50", "0"), "{backend}: out, stuck: {csv}");
        let per_metre: f64 = v[8].parse().unwrap();
        assert!(per_metre >= 0.9, "{backend}: {per_metre} per m and s");
    }
}

#[test]
fn bodies_refuse_a_periodic_corridor() {
    let dir = common::temp_dir("periodic-bodies");
    let outcome = common::run_crowd(
        &dir,
        &[
            "simulate",
            &common::repo_path("scenarios/periodic.scenario.xml").to_string_lossy(),
            "--bodies",
            "--seconds",
            "1",
        ],
    );
    assert_ne!(outcome.code, 0);
    assert!(
        outcome.stderr.contains("periodic corridor") && outcome.stderr.contains("without bodies"),
        "{}",
        outcome.stderr
    );
}

#[test]
fn the_fundamental_diagram_study_slows_with_density_on_both_backends() {
    // The periodic corridor at 2 per square metre: below 0.8 m/s, within 20% of Weidmann's
    // 0.61, the flow per metre between 1 and 1.9, and nobody in contact.
    for backend in ["cpu", "gpu"] {
        let dir = common::temp_dir(&format!("study-fd-{backend}"));
        let outcome = common::run_crowd(
            &dir,
            &[
                "study",
                "fundamental-diagram",
                "--densities",
                "2",
                "--warmup",
                "10",
                "--seconds",
                "10",
                "--backend",
                backend,
                "--validation",
                "--csv",
                "fd.csv",
                "--plot",
                "fd.png",
            ],
        );
        assert_eq!(outcome.code, 0, "{}", outcome.stderr);
        let csv = std::fs::read_to_string(dir.join("fd.csv")).unwrap();
        let row: Vec<f64> = csv
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        let (density, speed, weidmann, flow, collisions) = (row[1], row[2], row[3], row[4], row[5]);
        println!("{backend}: {csv}");
        assert!((1.8..2.2).contains(&density), "{backend}: {csv}");
        assert!(speed < 0.8, "{backend}: {csv}");
        assert!((speed / weidmann - 1.0).abs() < 0.2, "{backend}: {csv}");
        assert!((1.0..1.9).contains(&flow), "{backend}: {csv}");
        assert_eq!(collisions, 0.0, "{backend}: {csv}");
        assert!(std::fs::read(dir.join("fd.png"))
            .unwrap()
            .starts_with(b"\x89PNG"));
    }
}

#[test]
fn the_counterflow_study_measures_lanes_and_speeds_on_both_backends() {
    // Two blocks at 0.5 per square metre each meet round a periodic corridor: each walks on
    // its own way in lanes (the experiments' counter-flows do, up to about 2 per m^2).
    for backend in ["cpu", "gpu"] {
        let dir = common::temp_dir(&format!("study-counterflow-{backend}"));
        let outcome = common::run_crowd(
            &dir,
            &[
                "study",
                "counterflow",
                "--densities",
                "0.5",
                "--warmup",
                "20",
                "--seconds",
                "20",
                "--backend",
                backend,
                "--validation",
                "--csv",
                "cf.csv",
                "--plot",
                "cf.png",
            ],
        );
        assert_eq!(outcome.code, 0, "{}", outcome.stderr);
        let csv = std::fs::read_to_string(dir.join("cf.csv")).unwrap();
        let row: Vec<f64> = csv
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        let (plus, minus, lanes, stuck) = (row[1], row[2], row[3], row[6]);
        println!("{backend}: {csv}");
        assert!(plus > 0.9 && minus > 0.9, "{backend}: {csv}");
        assert!(lanes >= 0.6, "{backend}: {csv}");
        assert_eq!(stuck, 0.0, "{backend}: {csv}");
        assert!(std::fs::read(dir.join("cf.png"))
            .unwrap()
            .starts_with(b"\x89PNG"));
    }
}

/// `crowd simulate ARGS --metrics m.json` on `backend`, its metrics.
fn simulate_metrics(name: &str, args: &[&str], backend: &str) -> serde_json::Value {
    let dir = common::temp_dir(&format!("{name}-{backend}"));
    let mut all = vec!["simulate"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--backend", backend, "--validation", "--metrics", "m.json"]);
    let outcome = common::run_crowd(&dir, &all);
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    serde_json::from_str(&std::fs::read_to_string(dir.join("m.json")).unwrap()).unwrap()
}

#[test]
fn a_one_metre_door_empties_fifty_without_anyone_stuck_on_both_backends() {
    for backend in ["cpu", "gpu"] {
        let m = simulate_metrics("door", &["bottleneck"], backend);
        assert_eq!(m["reached"], 1.0, "{backend}: {m}");
        assert_eq!(m["stuck"], 0, "{backend}: {m}");
        assert_eq!(m["obstacle_penetrations"], 0, "{backend}: {m}");
    }
}

#[test]
fn a_dense_block_keeps_its_planted_feet_on_both_backends() {
    // 10 s of a block at 3 per square metre with bodies (the measure once read 3.18 m/s
    // at 5 s and 3.39 at 15 s).
    let file = common::repo_path("tests/data/dense-block.scenario.xml");
    let path = file.to_string_lossy();
    for backend in ["cpu", "gpu"] {
        let m = simulate_metrics(
            "dense-block",
            &[&path, "--bodies", "--seconds", "10"],
            backend,
        );
        let p95 = m["planted_foot_speed_p95"].as_f64().unwrap();
        assert!(p95 < 0.10, "{backend}: planted feet at {p95} m/s: {m}");
        assert_eq!(m["collisions_per_agent_step"], 0.0, "{backend}: {m}");
    }
}

#[test]
fn threads_are_for_the_cpu_backend() {
    let dir = common::temp_dir("threads-gpu");
    let outcome = common::run_crowd(
        &dir,
        &["simulate", "circle", "--backend", "gpu", "--threads", "2"],
    );
    assert_ne!(outcome.code, 0);
    assert!(
        outcome.stderr.contains("--threads is for the CPU backend"),
        "{}",
        outcome.stderr
    );
    let outcome = common::run_crowd(
        &dir,
        &["simulate", "circle", "--seconds", "2", "--threads", "2"],
    );
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    assert!(
        outcome.stdout.contains("on CPU, 2 threads"),
        "{}",
        outcome.stdout
    );
    // By default on every core, writing the same trace bytes as one thread.
    let trace = |threads: Option<&str>, file: &str| {
        let mut args = vec!["simulate", "plaza", "--seconds", "5", "--trace", file];
        if let Some(n) = threads {
            args.extend(["--threads", n]);
        }
        let outcome = common::run_crowd(&dir, &args);
        assert_eq!(outcome.code, 0, "{}", outcome.stderr);
        std::fs::read(dir.join(file)).unwrap()
    };
    assert_eq!(trace(Some("1"), "one.csv"), trace(None, "all.csv"));
}
