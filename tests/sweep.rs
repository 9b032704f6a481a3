//! `crowd simulate --set` and `crowd sweep`: a sweep's CSV holds the metrics separate
//! `crowd simulate` runs of its variants give, and bad overrides and sweep files are refused
//! with what to fix.

mod common;

use common::{repo_path, run_crowd};

/// The CSV's rows as (column, cell) pairs; cells here hold no quotes but the device's name.
fn read_csv(text: &str) -> Vec<Vec<(String, String)>> {
    let split = |line: &str| {
        let mut cells = Vec::new();
        let mut cell = String::new();
        let mut quoted = false;
        for c in line.chars() {
            match c {
                '"' => quoted = !quoted,
                ',' if !quoted => cells.push(std::mem::take(&mut cell)),
                c => cell.push(c),
            }
        }
        cells.push(cell);
        cells
    };
    let mut lines = text.lines();
    let header = split(lines.next().expect("a header"));
    lines
        .map(|line| header.iter().cloned().zip(split(line)).collect())
        .collect()
}

/// A metrics JSON as the sweep's columns name its values: `key`, or `MEASURE.FIELD`.
fn metrics_cells(json: &serde_json::Value) -> Vec<(String, String)> {
    let text = |v: &serde_json::Value| match v {
        serde_json::Value::Null => String::new(),
        serde_json::Value::String(s) => s.clone(),
        v => v.to_string(),
    };
    let mut cells = Vec::new();
    for (key, value) in json.as_object().unwrap() {
        if key == "measures" {
            for m in value.as_array().unwrap() {
                for (field, v) in m.as_object().unwrap() {
                    if field != "name" && field != "kind" {
                        cells.push((format!("{}.{field}", m["name"].as_str().unwrap()), text(v)));
                    }
                }
            }
        } else {
            cells.push((key.clone(), text(value)));
        }
    }
    cells
}

#[test]
fn a_sweeps_rows_are_the_metrics_of_separate_runs() {
    let repo = repo_path("");
    let dir = common::temp_dir("sweep-doors");
    let out = dir.join("sweep");
    let sweep = "scenarios/bottleneck-doors.sweep.xml";
    let ran = run_crowd(
        &repo,
        &[
            "sweep",
            sweep,
            "--out",
            out.to_str().unwrap(),
            "--",
            "--threads",
            "1",
        ],
    );
    assert_eq!(ran.code, 0, "{}", ran.stderr);
    let rows = read_csv(&std::fs::read_to_string(out.join("sweep.csv")).unwrap());
    assert_eq!(rows.len(), 6);
    let png = std::fs::read(out.join("sweep.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");

    let listed = run_crowd(&repo, &["sweep", sweep, "--list"]);
    assert_eq!(listed.code, 0, "{}", listed.stderr);
    let runs: Vec<serde_json::Value> = listed
        .stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(runs.len(), 6);
    let mut widths = Vec::new();
    for (row, run) in rows.iter().zip(&runs) {
        let mut args: Vec<String> = vec!["simulate".into()];
        args.extend(
            run["args"]
                .as_array()
                .unwrap()
                .iter()
                .map(|a| a.as_str().unwrap().to_string()),
        );
        let metrics = dir.join(format!("alone-{}.json", run["run"]));
        args.extend(["--metrics".into(), metrics.to_str().unwrap().to_string()]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let alone = run_crowd(&repo, &args);
        assert_eq!(alone.code, 0, "{}", alone.stderr);
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&metrics).unwrap()).unwrap();
        let cells = metrics_cells(&json);
        assert!(cells.len() > 20, "{cells:?}");
        for (column, value) in cells {
            // The time a step took, and the threads the sweep ran on, are the run's own.
            if column == "ms_per_step" || column == "device" {
                continue;
            }
            let cell = row.iter().find(|(c, _)| *c == column);
            assert_eq!(
                cell.map(|(_, v)| v.as_str()),
                Some(value.as_str()),
                "run {}: {column}",
                run["name"]
            );
        }
        let width = row
            .iter()
            .find(|(c, _)| c == "door.width")
            .unwrap()
            .1
            .clone();
        assert_eq!(
            json["measures"][0]["right"], 50,
            "door {width}: everyone out through the door"
        );
        widths.push(width);
    }
    assert_eq!(widths, ["0.8", "1.0", "1.2", "1.6", "2.0", "2.5"]);
    // The wider door flows faster: the override reached the walls.
    let flow = |k: usize| -> f64 {
        let cell = rows[k]
            .iter()
            .find(|(c, _)| c == "door.crossing_flow")
            .unwrap();
        cell.1.parse().unwrap()
    };
    assert!(flow(5) > 3.0 * flow(0), "{} against {}", flow(5), flow(0));

    // --gather alone rebuilds the same CSV from the runs' files, and names those missing.
    let csv = std::fs::read(out.join("sweep.csv")).unwrap();
    let gathered = run_crowd(
        &repo,
        &["sweep", sweep, "--out", out.to_str().unwrap(), "--gather"],
    );
    assert_eq!(gathered.code, 0, "{}", gathered.stderr);
    assert_eq!(std::fs::read(out.join("sweep.csv")).unwrap(), csv);
    std::fs::remove_file(out.join("runs/run-0003.json")).unwrap();
    let gathered = run_crowd(
        &repo,
        &["sweep", sweep, "--out", out.to_str().unwrap(), "--gather"],
    );
    assert_eq!(gathered.code, 1);
    assert!(gathered.stderr.contains("runs [3]"), "{}", gathered.stderr);
}

#[test]
fn bad_overrides_and_sweeps_say_what_to_fix() {
    let repo = repo_path("");
    let dir = common::temp_dir("sweep-bad");
    let refused = |args: &[&str], expected: &[&str]| {
        let out = run_crowd(&repo, args);
        assert_ne!(out.code, 0, "{args:?} was taken");
        for e in expected {
            assert!(out.stderr.contains(e), "{args:?}: {}", out.stderr);
        }
    };
    refused(
        &["simulate", "bottleneck", "--set", "door.width=12"],
        &[
            "with --set door.width=12",
            "bottleneck.scenario.xml:",
            "narrower than its wall",
        ],
    );
    refused(
        &["simulate", "bottleneck", "--set", "door.width=abc"],
        &["door.width=abc", "width"],
    );
    refused(
        &["simulate", "bottleneck", "--set", "wall.points=0 0, 1 1"],
        &["3 <wall>s", "wall[0] to wall[2]"],
    );
    refused(
        &["simulate", "bottleneck", "--set", "group.sped=1"],
        &["unknown attribute 'sped'"],
    );
    refused(
        &["simulate", "bottleneck", "--set", "door.width"],
        &["has no '='"],
    );

    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_string()
    };
    let bad_value = write(
        "bad-value.sweep.xml",
        r#"<sweep scenario="bottleneck"><vary path="door.width" values="1.0, 20"/></sweep>"#,
    );
    // The second run's scenario is refused before the first runs.
    refused(
        &[
            "sweep",
            &bad_value,
            "--out",
            dir.join("o").to_str().unwrap(),
        ],
        &["run 1 (door.width=20 seed=1)", "narrower than its wall"],
    );
    assert!(!dir.join("o").exists());
    let bad_chart = write(
        "bad-chart.sweep.xml",
        r#"<sweep scenario="bottleneck"><vary path="door.width" values="1"/><chart x="door.width" y="door.nothing"/></sweep>"#,
    );
    refused(
        &[
            "sweep",
            &bad_chart,
            "--out",
            dir.join("c").to_str().unwrap(),
        ],
        &["door.nothing", "is not a column", "door.crossing_flow"],
    );
    let malformed = write(
        "malformed.sweep.xml",
        "<sweep scenario=\"bottleneck\">\n  <vary path=\"door.width\" values=\"1\">\n</sweep>",
    );
    refused(&["sweep", &malformed], &["malformed.sweep.xml:3:"]);
}
