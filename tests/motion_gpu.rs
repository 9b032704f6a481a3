//! A walking crowd on the GPU against the CPU reference (`sim::walkers`): 10,000 members with
//! random desired velocities, 600 steps of 1/60 s, then their states, foot locks and poses;
//! and the speed wave, whose desired velocities the GPU makes itself.

mod common;

use std::path::Path;

use crowd::anim::compare::compare;
use crowd::anim::crowd::SplitMix64;
use crowd::asset;
use crowd::asset::import::ImportOptions;
use crowd::render::layout::GpuMotionState;
use crowd::render::MotionPass;
use crowd::sim::motion::{GaitScratch, MotionState, MAX_HOLD, STEP_MOVES, STEP_TIME};
use crowd::sim::walkers::{Steering, Walkers};
use glam::Vec2;

fn shipped_gait() -> asset::gait::GaitSet {
    asset::gait::load(Path::new(asset::SHIPPED_GAIT), &ImportOptions::default()).unwrap()
}

/// The largest differences of position (x (1 + |p|)), speed, heading and phase, after
/// asserting each within its tolerance, for members stepped at `dt`.
fn compare_states(cpu: &[MotionState], gpu: &[GpuMotionState], dt: f32) -> [f32; 5] {
    let mut worst = [0.0f32; 5];
    // A standing body steps a foot once the clips' foot is STEP_AFTER from it, a distance
    // the GPU reaches by other arithmetic (forward kinematics down the leg alone): where it
    // crosses within rounding of a step's end, one begins the step a step before the other.
    // Such a foot is one stretch of its step apart, and its hold at most that stretch's
    // travel: the step's steepest ease (1.5 / the moving part) of the farthest a hold gets
    // from the clips' foot (MAX_HOLD).
    let stretch = dt / STEP_TIME;
    let stretch_travel = 1.5 / (STEP_MOVES.1 - STEP_MOVES.0) * stretch * MAX_HOLD;
    let mut offset = 0;
    for (i, (c, g)) in cpu.iter().zip(gpu).enumerate() {
        let relative = |p: Vec2, q: Vec2| (p - q).length() / (1.0 + q.length());
        let position = relative(Vec2::from(g.position), c.position);
        let speed = (g.speed - c.speed).abs();
        let heading = {
            let d = (g.heading - c.heading).rem_euclid(std::f32::consts::TAU);
            d.min(std::f32::consts::TAU - d)
        };
        let phase = {
            let d = (g.phase - c.phase).rem_euclid(1.0);
            d.min(1.0 - d)
        };
        assert!(
            position <= 1e-4 && speed <= 1e-4 && heading <= 1e-4 && phase <= 1e-3,
            "member {i}: {c:?} on the CPU, {g:?} on the GPU"
        );
        // The same feet held, at the same places, as far through the same steps.
        let mut lock = 0.0f32;
        let steps = [g.left_step, g.right_step];
        for (k, (held_cpu, held_gpu)) in c.locks.iter().zip(g.locks()).enumerate() {
            let apart = (steps[k] - c.steps[k]).abs();
            let one_stretch = (apart - stretch).abs() <= 1e-4
                || (steps[k].min(c.steps[k]) == 0.0 && apart >= 1.0 - stretch - 1e-4);
            let bound = if apart <= 1e-4 {
                1e-4
            } else if one_stretch {
                offset += 1;
                stretch_travel
            } else {
                panic!("member {i}, foot {k}: {c:?} on the CPU, {g:?} on the GPU")
            };
            match (held_cpu, held_gpu) {
                (None, None) => {}
                (Some(p), Some(q)) => {
                    let d = (*p - q).length() / (1.0 + p.length());
                    assert!(d <= bound, "member {i}, foot {k}: {c:?} / {g:?}");
                    if bound == 1e-4 {
                        lock = lock.max(d);
                    }
                }
                _ => panic!(
                    "member {i}, foot {k}: held {held_cpu:?} on the CPU, {held_gpu:?} on the GPU"
                ),
            }
        }
        for (w, v) in worst
            .iter_mut()
            .zip([position, speed, heading, phase, lock])
        {
            *w = w.max(v);
        }
    }
    // Rare: a crossing that close to a step's end.
    assert!(
        offset <= cpu.len() / 1000,
        "{offset} feet began their steps a step apart"
    );
    println!("{offset} feet began a step one step apart");
    worst
}

#[test]
fn gpu_states_and_poses_match_the_cpu_after_600_steps_of_10000_members() {
    let set = shipped_gait();
    let mut rng = SplitMix64(2026);
    let n = 10_000;
    let states: Vec<MotionState> = (0..n)
        .map(|_| {
            let p = Vec2::new(rng.unit() * 200.0 - 100.0, rng.unit() * 200.0 - 100.0);
            let mut s = MotionState::at(p, rng.unit() * std::f32::consts::TAU);
            s.phase = rng.unit();
            s
        })
        .collect();
    // Standing, walking and running, in every direction; some stay still.
    let desired: Vec<Vec2> = (0..n)
        .map(|_| {
            let speed = if rng.unit() < 0.1 {
                0.0
            } else {
                rng.unit() * 5.0
            };
            let angle = rng.unit() * std::f32::consts::TAU;
            Vec2::new(angle.sin(), angle.cos()) * speed
        })
        .collect();
    let mut walkers = Walkers::new(
        set.skeleton,
        set.clips,
        set.gait,
        1.0 / 60.0,
        states,
        vec![Steering::Held; n],
        200.0,
    )
    .unwrap();
    for (i, &velocity) in desired.iter().enumerate() {
        walkers.set_desired(i, velocity);
    }
    common::gpu_test(|ctx| {
        let pass = MotionPass::new(ctx, &walkers, true).unwrap();
        pass.step(ctx, 600).unwrap();
        let gpu = pass.read_states(ctx).unwrap();
        pass.pose_and_read(ctx).unwrap();
        let gpu_poses = pass.world_matrices();
        let mut scratch = GaitScratch::new(walkers.skeleton());
        for _ in 0..600 {
            walkers.step(&mut scratch);
        }
        let held = walkers
            .states()
            .iter()
            .flat_map(|s| s.locks)
            .filter(Option::is_some)
            .count();
        assert!(held > n / 2, "only {held} feet held of {}", 2 * n);
        let stepping = walkers
            .states()
            .iter()
            .filter(|s| s.steps != [0.0; 2])
            .count();
        assert!(stepping > 50, "only {stepping} standing bodies mid-step");
        let worst = compare_states(walkers.states(), &gpu, walkers.dt());
        // Posing is a pure function of the state: the GPU's states posed on the CPU give the
        // GPU's poses, within the project's tolerances (the trajectories themselves drift
        // apart by the rounding of 600 steps, above).
        let mut reposed = walkers.clone();
        reposed.set_states(gpu.iter().map(GpuMotionState::to_state).collect());
        let poses = compare(&reposed.poses(), &gpu_poses);
        assert!(poses.within_tolerance(), "{poses:?}");
        println!(
            "largest differences: position {:.2e} x (1 + |p|), speed {:.2e} m/s, heading {:.2e} rad, phase {:.2e}, foot lock {:.2e} x (1 + |p|); poses {poses:?}; {held} feet held",
            worst[0], worst[1], worst[2], worst[3], worst[4]
        );
    });
}

#[test]
fn the_speed_wave_steps_alike_on_the_gpu() {
    let set = shipped_gait();
    let mut walkers =
        Walkers::wave(set.skeleton, set.clips, set.gait, 2_000, 7, 1.0 / 60.0).unwrap();
    common::gpu_test(|ctx| {
        let pass = MotionPass::new(ctx, &walkers, false).unwrap();
        pass.step(ctx, 300).unwrap();
        let gpu = pass.read_states(ctx).unwrap();
        let mut scratch = GaitScratch::new(walkers.skeleton());
        for _ in 0..300 {
            walkers.step(&mut scratch);
        }
        let moving = walkers.states().iter().filter(|s| s.speed > 0.5).count();
        let standing = walkers.states().iter().filter(|s| s.speed < 0.05).count();
        assert!(
            moving > 100 && standing > 100,
            "{moving} moving, {standing} standing"
        );
        let worst = compare_states(walkers.states(), &gpu, walkers.dt());
        println!("largest differences: {worst:?}; {moving} moving, {standing} standing");
    });
}

#[test]
fn a_recorded_state_poses_alike_on_the_gpu_and_the_cpu() {
    use crowd::asset::recording::{Recording, RecordingHeader, RecordingWriter};
    use crowd::sim::scenario::Simulation;
    // The crossing with bodies, recorded for 2 s (frames 0 and 30 and 60 written), read back.
    let file =
        asset::scenario::load(&common::repo_path("scenarios/crossing.scenario.xml")).unwrap();
    let mut sim = Simulation::new(&file.scenario.with_agents(40), 3).unwrap();
    let set = shipped_gait();
    sim.with_bodies(set.skeleton, set.clips, set.gait).unwrap();
    let dir = common::temp_dir("recorded-poses");
    let path = dir.join("run.crowdrun");
    let header = RecordingHeader {
        scenario: "crossing".into(),
        scenario_hash: 0,
        scaled_agents: Some(40),
        overrides: Vec::new(),
        agents: sim.len(),
        fps: 1.0,
        frames: 0,
        seed: 3,
        gait: asset::SHIPPED_GAIT.into(),
        gait_hash: 0,
        joints: 17,
    };
    let mut writer = RecordingWriter::create(&path, header).unwrap();
    let per_second = (1.0 / sim.dt()).round() as usize;
    for _ in 0..3 {
        writer.push(sim.bodies().unwrap().states()).unwrap();
        for _ in 0..per_second {
            sim.step();
        }
    }
    writer.finish().unwrap();
    let mut run = Recording::open(&path).unwrap();
    let walkers = sim.bodies().unwrap().clone();
    common::gpu_test(|ctx| {
        let pass = MotionPass::new(ctx, &walkers, true).unwrap();
        for frame in [1, 2] {
            let states = run.frame(frame).unwrap();
            let moving = states.iter().filter(|s| s.speed > 0.5).count();
            assert!(moving > 20, "frame {frame}: only {moving} of 40 walking");
            pass.upload_states(ctx, &states).unwrap();
            pass.pose_and_read(ctx).unwrap();
            let mut cpu = walkers.clone();
            cpu.set_states(states);
            let poses = compare(&cpu.poses(), &pass.world_matrices());
            assert!(poses.within_tolerance(), "frame {frame}: {poses:?}");
        }
    });
}
