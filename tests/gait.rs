//! Gaits: speeds turned into clip weights and rates so that the blended stride covers the
//! speed, and sync points found from the feet.

mod common;

use crowd::anim::gait::{find_sync_points, Gait, GaitError, SyncPoints};
use crowd::asset;

/// idle, walk and run of the shipped humanoid, with sync points half a cycle apart.
fn humanoid_gait() -> (Vec<crowd::anim::clip::Clip>, Gait) {
    let (_, clips) = asset::load_clips(&["idle", "walk", "run"]).unwrap();
    let sync = |d: f32| {
        Some(SyncPoints {
            left_down: 0.0,
            right_down: d / 2.0,
        })
    };
    let members = vec![
        (0, 0.0, None, 0.0),
        (1, clips[1].ground_speed(), sync(clips[1].duration()), 0.6),
        (2, clips[2].ground_speed(), sync(clips[2].duration()), 0.35),
    ];
    let gait = Gait::new(&clips, members, 0.6, 1.3).unwrap();
    (clips, gait)
}

#[test]
fn weights_add_up_to_one_and_the_blended_stride_covers_the_speed() {
    let (_, gait) = humanoid_gait();
    let max = gait.max_speed();
    assert!((max - 3.3 * 1.3).abs() < 1e-4, "{max}");
    let mut previous: Option<Vec<f32>> = None;
    for i in 0..=2000 {
        let v = max * i as f32 / 2000.0;
        let blend = gait.blend_at(v);
        let layers: Vec<_> = blend.layers.iter().flatten().collect();
        let total: f32 = layers.iter().map(|l| l.weight).sum();
        assert!(
            (total - 1.0).abs() < 1e-5,
            "{v} m/s: weights add up to {total}"
        );
        assert!(
            (blend.speed - v).abs() < 1e-4,
            "{v} m/s: covers {}",
            blend.speed
        );
        // The moving layers' strides, blended, cover the speed over the blended cycle.
        let moving: Vec<_> = layers
            .iter()
            .filter(|l| gait.clips()[l.gait_clip].speed > 0.0)
            .collect();
        let stride: f32 = moving
            .iter()
            .map(|l| {
                l.weight * gait.clips()[l.gait_clip].speed * gait.clips()[l.gait_clip].duration
            })
            .sum();
        let stride_weight: f32 = moving.iter().map(|l| l.weight).sum();
        if v > 0.0 && blend.cycle > 0.0 && layers.len() == 2 && moving.len() == 2 {
            assert!(
                (stride / blend.cycle - v).abs() < 1e-3,
                "{v} m/s: stride {stride}, cycle {}",
                blend.cycle
            );
        }
        assert!(stride_weight <= 1.0 + 1e-6);
        // A clip played alone stays within the gait's rates (in a blend, each clip is
        // stretched to the blended cycle instead).
        if let [l] = moving[..] {
            assert!(
                (0.6 - 1e-5..=1.3 + 1e-5).contains(&l.rate),
                "{v} m/s: rate {}",
                l.rate
            );
        }
        // Weights per clip change continuously with speed.
        let mut per_clip = vec![0.0f32; gait.clips().len()];
        for l in &layers {
            per_clip[l.gait_clip] += l.weight;
        }
        if let Some(p) = &previous {
            let jump = p
                .iter()
                .zip(&per_clip)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f32::max);
            assert!(jump < 0.01, "{v} m/s: weights jump by {jump}");
        }
        previous = Some(per_clip);
    }
    // Beyond the fastest rate, the speed is clamped.
    assert_eq!(gait.blend_at(100.0).speed, gait.max_speed());
    assert_eq!(gait.blend_at(f32::NAN).speed, 0.0);
}

#[test]
fn both_clips_of_a_blend_reach_their_footfalls_at_one_phase() {
    let (_, gait) = humanoid_gait();
    for phase in [0.0f32, 0.5] {
        for (i, c) in gait.clips().iter().enumerate() {
            let Some(sync) = c.sync else { continue };
            let want = if phase == 0.0 {
                sync.left_down
            } else {
                sync.right_down
            };
            assert!(
                (gait.clip_time(i, phase) - want).abs() < 1e-5,
                "clip {i} at phase {phase}"
            );
        }
    }
}

#[test]
fn bad_gaits_are_refused() {
    let (_, mut clips) = asset::load_clips(&["idle", "walk", "run"]).unwrap();
    let mut once = clips[1].clone();
    once.set_looping(false).unwrap();
    clips.push(once);
    let sync = Some(SyncPoints {
        left_down: 0.0,
        right_down: 0.5,
    });
    let new = |members, min, max| Gait::new(&clips, members, min, max).unwrap_err();
    assert!(matches!(
        new(vec![(1, 1.0, sync, 0.6), (2, 1.0, sync, 0.6)], 0.6, 1.3),
        GaitError::SameSpeed { .. }
    ));
    assert!(matches!(
        new(vec![(3, 2.0, sync, 0.5)], 0.6, 1.3),
        GaitError::NotCyclic { .. }
    ));
    assert!(matches!(
        new(vec![(1, 1.0, None, 0.5)], 0.6, 1.3),
        GaitError::NoSync { .. }
    ));
    assert!(matches!(
        new(vec![(0, 0.0, None, 0.5)], 0.6, 1.3),
        GaitError::NoMovingClip
    ));
    assert!(matches!(new(vec![], 0.6, 1.3), GaitError::Empty));
    for speed in [-1.0, f32::NAN, f32::INFINITY] {
        assert!(matches!(
            new(vec![(0, 0.0, None, 1.0), (1, speed, sync, 0.6)], 0.6, 1.3),
            GaitError::BadSpeed { .. }
        ));
    }
    assert!(matches!(
        new(vec![(1, 1.0, sync, 0.5)], 0.0, 1.3),
        GaitError::Rates { .. }
    ));
}

#[test]
fn walk_and_run_come_down_on_alternate_feet_half_a_cycle_apart() {
    let (skeleton, clips) = asset::load_clips(&["walk", "run"]).unwrap();
    for clip in &clips {
        let sync = find_sync_points(&skeleton, clip).unwrap();
        let apart = (sync.right_down - sync.left_down).rem_euclid(clip.duration());
        assert!(
            (apart - clip.duration() / 2.0).abs() < 0.05 * clip.duration(),
            "{}: {sync:?}",
            clip.name()
        );
    }
    // The walk's right heel strikes at its third key (0.28 s), the left half a cycle later.
    let walk = find_sync_points(&skeleton, &clips[0]).unwrap();
    assert!(
        (walk.right_down - 0.28).abs() < 0.01 && (walk.left_down - 0.84).abs() < 0.01,
        "{walk:?}"
    );
    // A clip whose feet do not step has no footfalls to find.
    let (skeleton, clips) = asset::load_clips(&["idle"]).unwrap();
    assert!(find_sync_points(&skeleton, &clips[0]).is_err());
}

#[test]
fn imported_walks_have_footfalls_too() {
    // CesiumMan's feet are found as the lowest joint of each side (leg_joint_L_5, ..._R_5);
    // its clip is one cycle of two steps.
    let path = common::repo_path("tests/data/gltf/CesiumMan.glb");
    let (skeleton, clips) = asset::load_clips(&[path.to_str().unwrap()]).unwrap();
    let feet = skeleton.feet().unwrap();
    assert_eq!(
        (
            skeleton.joints()[feet.0].name.as_str(),
            skeleton.joints()[feet.1].name.as_str()
        ),
        ("leg_joint_L_5", "leg_joint_R_5")
    );
    let clip = &clips[0];
    let sync = find_sync_points(&skeleton, clip).unwrap();
    let apart = (sync.right_down - sync.left_down).rem_euclid(clip.duration());
    assert!(
        (apart - clip.duration() / 2.0).abs() < 0.05 * clip.duration(),
        "{sync:?}"
    );
}

mod files {
    use super::common;
    use crowd::asset::gait;
    use crowd::asset::import::ImportOptions;
    use std::path::Path;

    /// A folder with the shipped keyframe files and `gait` as `g.gait.xml`; the gait's load
    /// error, or its clips' names and speeds.
    fn load(case: &str, gait_xml: &str) -> Result<Vec<(String, f32)>, String> {
        let dir = common::temp_dir(case);
        for (name, text) in crowd::asset::SHIPPED_FILES {
            let file = Path::new(name).file_name().unwrap();
            std::fs::write(dir.join(file), text).unwrap();
        }
        std::fs::write(
            dir.join("stiff.clip.xml"),
            crowd::asset::SHIPPED_FILES[1]
                .1
                .replace("loop=\"true\"", "loop=\"false\""),
        )
        .unwrap();
        std::fs::write(dir.join("g.gait.xml"), gait_xml).unwrap();
        let set = gait::load(&dir.join("g.gait.xml"), &ImportOptions::default())
            .map_err(|e| e.to_string())?;
        Ok(set
            .gait
            .clips()
            .iter()
            .map(|c| (set.clips[c.clip].name().to_string(), c.speed))
            .collect())
    }

    fn gait(clips: &str) -> String {
        format!("<gait name=\"g\">\n{clips}\n</gait>\n")
    }

    #[test]
    fn the_shipped_gait_is_idle_walk_and_run() {
        let set = gait::load(
            Path::new(crowd::asset::SHIPPED_GAIT),
            &ImportOptions::default(),
        )
        .unwrap();
        let got: Vec<(&str, f32)> = set
            .gait
            .clips()
            .iter()
            .map(|c| (set.clips[c.clip].name(), c.speed))
            .collect();
        assert_eq!(got, [("idle", 0.0), ("walk", 1.07), ("run", 3.3)]);
        assert!(set.gait.clips()[0].sync.is_none());
        assert!(set.gait.clips()[1..].iter().all(|c| c.sync.is_some()));
        assert!((set.gait.max_speed() - 4.29).abs() < 1e-4);
    }

    #[test]
    fn speeds_and_footfalls_may_be_given() {
        let got = load(
            "given",
            &gait(r#"<clip file="walk.clip.xml" speed="1.2" left-foot-down="0.84" right-foot-down="0.28"/>"#),
        )
        .unwrap();
        assert_eq!(got, [("walk".to_string(), 1.2)]);
    }

    #[test]
    fn bad_gait_files_name_the_file_the_line_and_what_to_fix() {
        let cases: &[(&str, String, &[&str])] = &[
            ("unknown", gait(r#"  <clip file="crawl.clip.xml"/>"#), &["g.gait.xml:2:", "crawl.clip.xml", "'file'"]),
            (
                "same-speed",
                gait("  <clip file=\"walk.clip.xml\"/>\n  <clip file=\"run.clip.xml\" speed=\"1.07\"/>"),
                &["g.gait.xml:3:", "both cover 1.07 m/s"],
            ),
            ("not-cyclic", gait(r#"  <clip file="stiff.clip.xml"/>"#), &["g.gait.xml:2:", "does not loop"]),
            (
                "no-sync",
                gait(r#"  <clip file="greet.clip.xml" speed="1"/>"#),
                &["g.gait.xml:2:", "no sync point found", "left-foot-down"],
            ),
            (
                "half-sync",
                gait(r#"  <clip file="walk.clip.xml" left-foot-down="0.2"/>"#),
                &["g.gait.xml:2:", "give both"],
            ),
            (
                "sync-outside",
                gait(r#"  <clip file="walk.clip.xml" left-foot-down="5" right-foot-down="0.2"/>"#),
                &["g.gait.xml:2:", "outside the clip"],
            ),
            (
                "rates",
                "<gait min-rate=\"2\"><clip file=\"walk.clip.xml\"/></gait>".to_string(),
                &["g.gait.xml:1:", "min-rate"],
            ),
            ("empty", gait(""), &["g.gait.xml:1:", "no <clip>"]),
            (
                "escape",
                gait(r#"  <clip file="../walk.clip.xml"/>"#),
                &["g.gait.xml:2:", "'..'"],
            ),
        ];
        for (case, xml, needles) in cases {
            let message = load(case, xml).unwrap_err();
            for n in *needles {
                assert!(message.contains(n), "{case}: lacks {n:?}: {message}");
            }
        }
    }
}

mod motion {
    use crowd::asset;
    use crowd::asset::import::ImportOptions;
    use crowd::sim::motion::{looks_for_steps, pose, Feet, GaitScratch, MotionLimits, MotionState};
    use glam::Vec2;
    use std::path::Path;

    #[test]
    fn a_body_follows_its_desired_velocity_within_its_limits() {
        let set =
            asset::gait::load(Path::new(asset::SHIPPED_GAIT), &ImportOptions::default()).unwrap();
        let limits = MotionLimits::default();
        let dt = 1.0 / 60.0;
        let mut state = MotionState::at(Vec2::ZERO, 0.0);
        // Asked to run to the side: it speeds up and turns no faster than it may.
        let desired = Vec2::new(3.0, 0.0);
        let mut travel = 0.0;
        for _ in 0..240 {
            let next = state.step(desired, &set.gait, &limits, dt);
            assert!((next.speed - state.speed).abs() <= limits.acceleration * dt + 1e-5);
            let turn = (next.heading - state.heading).rem_euclid(std::f32::consts::TAU);
            let turn = turn.min(std::f32::consts::TAU - turn);
            assert!(
                turn <= limits.turn_rate * dt + 1e-5,
                "turned {turn} in one step"
            );
            assert!((0.0..1.0).contains(&next.phase));
            travel += (next.position - state.position).length();
            state = next;
        }
        assert!((state.speed - 3.0).abs() < 1e-4, "{state:?}");
        assert!(
            (state.heading - std::f32::consts::FRAC_PI_2).abs() < 1e-4,
            "{state:?}"
        );
        // Travel is the integral of the speed, step by step.
        assert!(travel > 0.0 && state.position.x > 0.0);
        // Asked to stop, it slows down to standing, and its phase stays put there.
        for _ in 0..120 {
            state = state.step(Vec2::ZERO, &set.gait, &limits, dt);
        }
        assert_eq!(state.speed, 0.0);
        let still = state.step(Vec2::ZERO, &set.gait, &limits, dt);
        assert_eq!(still.position, state.position);
    }

    /// The most a joint of each clip moves in a 1/60 s frame, played alone in place at the
    /// fastest rate the gait plays it alone (the fastest clip at the maximum rate).
    fn clips_alone_move(set: &asset::gait::GaitSet) -> f32 {
        let fastest = set.gait.clips().len() - 1;
        let mut worst = 0.0f32;
        for (i, c) in set.gait.clips().iter().enumerate() {
            let rate = if i == fastest && c.speed > 0.0 {
                set.gait.max_rate()
            } else {
                1.0
            };
            let times: Vec<f32> = (0..=(c.duration * 60.0) as usize + 1)
                .map(|k| k as f32 / 60.0 * rate)
                .collect();
            let frames = crowd::anim::poses::model_poses(&set.skeleton, &set.clips[c.clip], &times);
            for w in frames.windows(2) {
                for (a, b) in w[0].iter().zip(&w[1]) {
                    worst = worst.max((b.w_axis - a.w_axis).truncate().length());
                }
            }
        }
        worst
    }

    #[test]
    fn turning_at_the_limit_adds_no_pop() {
        use crowd::sim::motion::{pose, Feet, GaitScratch};
        let set =
            asset::gait::load(Path::new(asset::SHIPPED_GAIT), &ImportOptions::default()).unwrap();
        let (skeleton, clips, gait) = (&set.skeleton, &set.clips, &set.gait);
        let limits = MotionLimits::default();
        let dt = 1.0 / 60.0;
        let bound = clips_alone_move(&set) + 0.01;
        let mut scratch = GaitScratch::new(skeleton);
        let mut worst = 0.0f32;
        // At each speed, the desired direction spins at 360 degrees a second, faster than the
        // body may turn (270), and then reverses: the body turns at its limit both ways, feet
        // locked and released as they come down and lift.
        for speed in [0.0f32, 0.2, 0.6, 1.07, 2.0, 3.3, 4.29] {
            let mut state = MotionState::at(Vec2::ZERO, 0.0);
            let mut world = vec![glam::Mat4::IDENTITY; skeleton.len()];
            let mut before: Option<(MotionState, Vec<glam::Mat4>)> = None;
            for i in 0..360 {
                let spin = if i < 180 { 1.0 } else { -1.0 };
                let angle = spin * std::f32::consts::TAU * i as f32 * dt;
                let desired = Vec2::new(angle.sin(), angle.cos()) * speed;
                let stepped = state.step(desired, gait, &limits, dt);
                let looks = looks_for_steps(0, i as u64);
                state = stepped.lock_feet(&state, skeleton, clips, gait, dt, looks, &mut scratch);
                pose(
                    skeleton,
                    clips,
                    gait,
                    &state,
                    Feet::Held,
                    &mut scratch,
                    &mut world,
                );
                if let Some((was, previous)) = &before {
                    // As `crowd gait` measures it: how far a joint moves beyond the body's
                    // travel in the frame.
                    let travel = (state.position - was.position).length();
                    for (a, b) in previous.iter().zip(&world) {
                        let moved = (b.w_axis - a.w_axis).truncate().length() - travel;
                        worst = worst.max(moved);
                    }
                }
                before = Some((state, world.clone()));
            }
        }
        println!("turning at the limit: a joint moved at most {worst} m beyond the travel");
        assert!(
            worst <= bound,
            "a joint moved {worst} m in a frame beyond the body's travel; the clips alone {bound} m with 1 cm to spare"
        );
    }

    /// A body that shuffles in a queue (stop and go, 0 to 0.3 m/s), is pushed sideways while
    /// standing, or turns on the spot: its feet stand still on the ground and step through the
    /// air, as people's do in a jam, rather than sliding after it.
    #[test]
    fn a_standing_body_steps_its_feet_rather_than_sliding_them() {
        let set =
            asset::gait::load(Path::new(asset::SHIPPED_GAIT), &ImportOptions::default()).unwrap();
        let (skeleton, clips, gait) = (&set.skeleton, &set.clips, &set.gait);
        let (left, right) = skeleton.feet().unwrap();
        let limits = MotionLimits::default();
        let dt = 1.0 / 30.0;
        type Motion = fn(f32) -> (Vec2, Vec2);
        let cases: [(&str, Motion); 3] = [
            ("stop and go", |t| {
                (Vec2::new(0.0, 0.3 * (1.5 * t).sin().max(0.0)), Vec2::ZERO)
            }),
            ("pushed sideways", |_| (Vec2::ZERO, Vec2::new(0.12, 0.0))),
            ("turning on the spot", |t| {
                (Vec2::from_angle(0.4 * t).rotate(Vec2::Y) * 0.04, Vec2::ZERO)
            }),
        ];
        for (case, motion) in cases {
            let mut scratch = GaitScratch::new(skeleton);
            let mut world = vec![glam::Mat4::IDENTITY; skeleton.len()];
            let mut state = MotionState::at(Vec2::ZERO, 0.0);
            let mut tracks = [Vec::new(), Vec::new()];
            let mut steps = 0;
            for i in 0..600 {
                let (desired, push) = motion(i as f32 * dt);
                let before = state;
                state = state.step(desired, gait, &limits, dt);
                state.position += push * dt;
                let looks = looks_for_steps(0, i as u64);
                state = state.lock_feet(&before, skeleton, clips, gait, dt, looks, &mut scratch);
                assert!(
                    gait.stands(&state.blend(gait)),
                    "{case}: walks at {}",
                    state.speed
                );
                steps += (0..2)
                    .filter(|&k| before.steps[k] == 0.0 && state.steps[k] > 0.0)
                    .count();
                pose(
                    skeleton,
                    clips,
                    gait,
                    &state,
                    Feet::Held,
                    &mut scratch,
                    &mut world,
                );
                tracks[0].push(world[left].w_axis.truncate());
                tracks[1].push(world[right].w_axis.truncate());
            }
            // On the ground (within 1.5 cm of its lowest) on a frame and those either side,
            // as `crowd simulate --bodies` measures it.
            let mut fastest = 0.0f32;
            for track in &tracks {
                let low = track.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
                let down = |k: usize| track[k].y <= low + 0.015;
                for k in 1..track.len() - 1 {
                    if down(k - 1) && down(k) && down(k + 1) {
                        let (a, b) = (track[k - 1], track[k]);
                        let v = Vec2::new(b.x - a.x, b.z - a.z).length() / dt;
                        fastest = fastest.max(v);
                    }
                }
            }
            println!("{case}: {steps} steps, planted feet at most {fastest:.4} m/s");
            assert!(
                fastest <= 0.02,
                "{case}: a planted foot slid at {fastest} m/s"
            );
            assert!(steps >= 4, "{case}: only {steps} steps in 20 s");
        }
    }
}

#[test]
fn crowd_gait_prints_its_table_and_writes_json_csv_and_chart() {
    let dir = common::temp_dir("gait-command");
    let outcome = common::run_crowd(
        &dir,
        &[
            "gait", "--ramp", "0:4:6", "--fps", "30", "--json", "g.json", "--csv", "g.csv",
            "--plot", "g.png",
        ],
    );
    assert_eq!(outcome.code, 0, "{}", outcome.stderr);
    for band in [
        "0.0-0.5 m/s",
        "3.5-4.0 m/s",
        "idle",
        "walk",
        "run",
        "planted foot speed over the run",
    ] {
        assert!(
            outcome.stdout.contains(band),
            "lacks {band}:\n{}",
            outcome.stdout
        );
    }
    // The travel is the integral of the speed.
    let travel = outcome.stdout.split("travel").nth(1).unwrap();
    let numbers: Vec<f32> = travel
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .filter_map(|w| w.parse().ok())
        .collect();
    assert!((numbers[0] - numbers[1]).abs() < 1e-2, "{travel}");
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("g.json")).unwrap()).unwrap();
    let frames = doc["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 2 * 6 * 30 + 1);
    assert_eq!(doc["joints"].as_array().unwrap().len(), 17);
    let last_run = frames[180]["weights"]["run"].as_f64().unwrap();
    assert!(
        last_run > 0.9,
        "at the top of the ramp the run weighs {last_run}"
    );
    assert_eq!(
        frames[180]["world"].as_array().unwrap()[0]
            .as_array()
            .unwrap()
            .len(),
        16
    );
    let csv = std::fs::read_to_string(dir.join("g.csv")).unwrap();
    assert!(
        csv.starts_with("time,desired_speed,speed,phase,cycle,weight_idle,weight_walk,weight_run")
    );
    assert!(std::fs::metadata(dir.join("g.png")).unwrap().len() > 1000);
}

/// `crowd gait`'s table rows: (band start, mean, p95) of the planted foot's speed.
fn planted_by_band(stdout: &str) -> Vec<(f32, f32, f32)> {
    stdout
        .lines()
        .filter(|l| {
            l.contains(" m/s ") && l.contains('/') && l.trim_start().as_bytes()[0].is_ascii_digit()
        })
        .filter_map(|l| {
            let from: f32 = l.trim_start().split('-').next()?.parse().ok()?;
            let tail = l.rsplit("m ").next()?;
            let mut parts = tail.split('/').map(|p| p.trim().parse::<f32>());
            Some((from, parts.next()?.ok()?, parts.next()?.ok()?))
        })
        .collect()
}

#[test]
fn locked_feet_stay_put_while_walking_and_running() {
    let dir = common::temp_dir("foot-lock");
    let locked = common::run_crowd(&dir, &["gait"]);
    let free = common::run_crowd(&dir, &["gait", "--no-foot-lock"]);
    let unsynced = common::run_crowd(&dir, &["gait", "--no-phase-sync"]);
    // Phase sync alone already keeps the feet far steadier than blending by weight.
    let whole = |out: &str| -> f32 {
        let line = out
            .lines()
            .find(|l| l.starts_with("planted foot speed over the run"))
            .unwrap();
        line.split("mean ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    assert!(
        whole(&free.stdout) * 2.0 < whole(&unsynced.stdout),
        "{}\n{}",
        free.stdout,
        unsynced.stdout
    );
    assert_eq!(locked.code, 0, "{}", locked.stderr);
    // The targets over the whole ramp: a planted foot moves under 0.03 m/s on average and
    // under 0.10 m/s at the 95th percentile.
    let p95 = |out: &str| -> f32 {
        let line = out
            .lines()
            .find(|l| l.starts_with("planted foot speed over the run"))
            .unwrap();
        let tail = line.split("95th percentile ").nth(1).unwrap();
        tail.split(' ').next().unwrap().parse().unwrap()
    };
    assert!(
        whole(&locked.stdout) <= 0.03 && p95(&locked.stdout) <= 0.10,
        "{}",
        locked.stdout
    );
    let (locked, free) = (
        planted_by_band(&locked.stdout),
        planted_by_band(&free.stdout),
    );
    assert_eq!(locked.len(), 8, "{locked:?}");
    // And so in every band, standing into walking and walking into running included; without
    // locking a foot walking and running (1 m/s and up) slides several times faster.
    for &(band, mean, p95) in &locked {
        assert!(mean <= 0.03 && p95 <= 0.10, "{band} m/s: {mean} / {p95}");
    }
    for (&(band, mean, _), &(_, free_mean, _)) in locked.iter().zip(&free).skip(2) {
        assert!(
            mean * 5.0 < free_mean,
            "{band} m/s: locked {mean}, free {free_mean}"
        );
    }
}

#[test]
fn a_gait_can_be_named_by_its_clips() {
    let dir = common::temp_dir("gait-clips");
    let by_file = common::run_crowd(&dir, &["gait", "--ramp", "0:4:5"]);
    let by_clips = common::run_crowd(
        &dir,
        &["gait", "--ramp", "0:4:5", "--clips", "idle,walk,run"],
    );
    assert_eq!(by_clips.code, 0, "{}", by_clips.stderr);
    // The shipped gait file says no more than the clips do: the same table.
    let table = |out: &str| out.lines().skip(1).collect::<Vec<_>>().join("\n");
    assert_eq!(table(&by_file.stdout), table(&by_clips.stdout));
    let bad = common::run_crowd(&dir, &["gait", "--clips", "walk,walk"]);
    assert_eq!(bad.code, 1);
    assert!(bad.stderr.contains("both cover 1.07 m/s"), "{}", bad.stderr);
}

#[test]
fn blending_and_foot_locking_add_no_jump() {
    let dir = common::temp_dir("no-pop");
    for args in [&["gait"][..], &["gait", "--no-foot-lock"][..]] {
        let out = common::run_crowd(&dir, args);
        let line = out
            .stdout
            .lines()
            .find(|l| l.starts_with("largest move"))
            .unwrap_or_else(|| panic!("{}", out.stdout));
        let cm: Vec<f32> = line
            .split(" cm")
            .filter_map(|part| part.rsplit(' ').next()?.parse().ok())
            .collect();
        // No joint moves between two frames farther, beyond the body's travel, than the clips
        // alone move one, plus 1 cm.
        assert!(cm[0] <= cm[1] + 1.0, "{args:?}: {line}");
    }
}
