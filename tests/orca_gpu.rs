//! The simulation step on the GPU against the CPU reference: ORCA's new velocities from the
//! same state, whole steps from the same state (positions, goals, the metrics' sums), and
//! whole runs with the state kept on the GPU.

mod common;

use crowd::asset;
use crowd::render::simulation::SimulationPass;
use crowd::render::MotionPass;
use crowd::sim::scenario::{Metrics, Simulation};

/// After `steps` CPU steps of `name` (scaled to `agents`), one step's new velocities on both;
/// (agents compared, agents differing by more than 1e-4 m/s, the largest difference).
fn compare(name: &str, agents: Option<usize>, steps: usize) -> (usize, usize, f32) {
    let file = asset::scenario::load(&asset::scenario_path(name)).unwrap();
    let scenario = match agents {
        Some(n) => file.scenario.with_agents(n),
        None => file.scenario,
    };
    let mut sim = Simulation::new(&scenario, 1).unwrap();
    for _ in 0..steps {
        sim.step();
    }
    sim.prefer();
    let mut result = (0, 0, 0.0);
    common::gpu_test(|ctx| {
        let pass = SimulationPass::new(ctx, &sim, None).unwrap();
        let gpu = pass.new_velocities(ctx, &sim).unwrap();
        let cpu = sim.new_velocities();
        let mut differ = 0;
        let mut worst = 0.0f32;
        for (c, g) in cpu.iter().zip(&gpu) {
            let d = (*c - *g).length();
            assert!(d.is_finite(), "{c} / {g}");
            if d > 1e-4 {
                differ += 1;
            }
            worst = worst.max(d);
        }
        // A state where agents avoid: not all of them go where they prefer.
        let turned = cpu
            .iter()
            .zip(&sim.preferred)
            .filter(|(v, p)| (**v - **p).length() > 0.01)
            .count();
        assert!(
            turned * 10 >= cpu.len(),
            "{name}: only {turned} agents avoid anything"
        );
        result = (cpu.len(), differ, worst);
    });
    result
}

#[test]
fn one_step_gives_the_same_new_velocities_on_gpu_and_cpu() {
    // RVO2's Circle of 1000 in its jam (3000 steps in), the Blocks among their obstacles,
    // the bottleneck at its door and the plaza's wanderers.
    let cases = [
        ("circle-rvo2", Some(1000), 3000),
        ("blocks", None, 200),
        ("bottleneck", None, 300),
        ("plaza", None, 300),
        // Pedestrians slowed by the density ahead, round a periodic corridor's ends.
        ("periodic", None, 300),
        // Two blocks of them meeting there, who do not count those coming against them.
        ("counterflow", None, 150),
        // Agents aiming through a portal at its point nearest them.
        ("tests/data/portal-room.scenario.xml", None, 200),
        // Pedestrians taking turns at a narrow door.
        ("tests/data/narrow-door.scenario.xml", None, 400),
    ];
    for (name, agents, steps) in cases {
        let (n, differ, worst) = compare(name, agents, steps);
        println!(
            "{name}: {n} agents, {differ} differ by more than 1e-4 m/s (largest {worst:.2e} m/s)"
        );
        // The rest only where a linear program's branch flips by rounding.
        assert!(
            differ * 1000 <= n,
            "{name}: {differ} of {n} differ; largest {worst}"
        );
    }
}

fn load(name: &str, agents: Option<usize>) -> Simulation {
    let file = asset::scenario::load(&asset::scenario_path(name)).unwrap();
    let scenario = match agents {
        Some(n) => file.scenario.with_agents(n),
        None => file.scenario,
    };
    Simulation::new(&scenario, 1).unwrap()
}

#[test]
fn one_whole_step_from_the_same_state_agrees() {
    // Contacts in RVO2's Circle jam, a waypoint at the bottleneck's door, and the plaza's
    // wanderers drawing new goals.
    let cases = [
        ("circle-rvo2", Some(1000), 3000),
        ("bottleneck", None, 300),
        ("plaza", Some(300), 600),
        ("periodic", None, 300),
        ("tests/data/portal-room.scenario.xml", None, 300),
        ("tests/data/narrow-door.scenario.xml", None, 400),
    ];
    for (name, agents, steps) in cases {
        let mut cpu = load(name, agents);
        for _ in 0..steps {
            cpu.step();
        }
        let mut gpu = load(name, agents);
        common::gpu_test(|ctx| {
            let pass = SimulationPass::new(ctx, &cpu, None).unwrap();
            pass.run(ctx, 1, None).unwrap();
            pass.download(ctx, &mut gpu, None).unwrap();
        });
        cpu.step();
        assert_eq!((gpu.steps, gpu.time), (cpu.steps, cpu.time), "{name}");
        let n = cpu.len();
        // A velocity within 1e-4 m/s for a step, and the rounding of a position.
        let tolerance = |i: usize| 1e-4 * cpu.dt() + 1e-6 * (1.0 + cpu.positions[i].length());
        let moved = (0..n)
            .filter(|&i| (gpu.positions[i] - cpu.positions[i]).length() > tolerance(i))
            .count();
        let worst = (0..n)
            .map(|i| (gpu.positions[i] - cpu.positions[i]).length())
            .fold(0.0f32, f32::max);
        let same_goal = cpu
            .progress()
            .iter()
            .zip(gpu.progress())
            .filter(|(c, g)| {
                (c.goal - g.goal).length() < 1e-4
                    && c.done == g.done
                    && c.draws == g.draws
                    && c.waypoint == g.waypoint
            })
            .count();
        println!("{name}: {moved} of {n} positions differ beyond 1e-4 m/s x dt (largest {worst:.2e} m); {same_goal} same goals");
        // Only where a linear program's branch flips by rounding, and those it pushes.
        assert!(
            moved * 100 <= n,
            "{name}: {moved} of {n} moved apart; largest {worst}"
        );
        assert_eq!(same_goal, n, "{name}");
        let (c, g) = (cpu.metrics(), gpu.metrics());
        assert_eq!((c.reached, c.stuck), (g.reached, g.stuck), "{name}");
        // After one step most scenarios have no completed leg: both say none then.
        let close = |a: Option<f32>, b: Option<f32>| match (a, b) {
            (Some(a), Some(b)) => (a - b).abs() < 1e-3,
            (a, b) => a == b,
        };
        assert!(close(c.time_ratio, g.time_ratio), "{c:?}\n{g:?}");
        assert!(close(c.path_ratio, g.path_ratio), "{c:?}\n{g:?}");
    }
}

#[test]
fn overlapping_agents_are_pushed_apart_alike() {
    // Pairs placed into each other, some deeper than one pass of contact resolution mends:
    // every contact pass runs, on both backends, and measures the same.
    let mut cpu = load("circle", Some(100));
    let pairs = [(0usize, 0.05f32), (10, 0.3), (20, 0.55), (30, 0.59)];
    for (pair, overlap) in pairs {
        let (a, b) = (cpu.positions[pair], cpu.positions[pair + 1]);
        let away = (b - a).normalize();
        cpu.positions[pair + 1] = a + away * (2.0 * 0.3 - overlap);
    }
    // Three in a row, the middle one overlapping both: its pushes average, so one pass is
    // not enough.
    let (a, c) = (cpu.positions[50], cpu.positions[52]);
    cpu.positions[51] = (a + c) / 2.0;
    cpu.positions[52] = cpu.positions[51] + (c - a).normalize() * 0.4;
    cpu.positions[50] = cpu.positions[51] - (c - a).normalize() * 0.4;
    let mut gpu = load("circle", Some(100));
    common::gpu_test(|ctx| {
        let pass = SimulationPass::new(ctx, &cpu, None).unwrap();
        pass.run(ctx, 1, None).unwrap();
        pass.download(ctx, &mut gpu, None).unwrap();
    });
    cpu.step();
    for i in 0..cpu.len() {
        let apart = (cpu.positions[i] - gpu.positions[i]).length();
        assert!(
            apart < 1e-5,
            "agent {i}: {} / {}",
            cpu.positions[i],
            gpu.positions[i]
        );
    }
    for (pair, _) in pairs {
        let gap = (gpu.positions[pair + 1] - gpu.positions[pair]).length();
        assert!(gap > 0.6 - 1e-3, "pair {pair} still {gap} m apart");
    }
    let (c, g) = (cpu.metrics(), gpu.metrics());
    println!("cpu {c:?}\ngpu {g:?}");
    assert_eq!(c.collisions_per_agent_step, g.collisions_per_agent_step);
    assert!(
        (c.max_penetration_m - g.max_penetration_m).abs() < 1e-5,
        "{c:?}\n{g:?}"
    );
}

/// A whole run of `name` on both backends, the GPU's kept on the GPU from start to end; their
/// metrics.
fn both_runs(name: &str, agents: Option<usize>, seconds: f32) -> (Metrics, Metrics) {
    let mut cpu = load(name, agents);
    let mut gpu = load(name, agents);
    let steps = (seconds / cpu.dt()).round() as usize;
    for _ in 0..steps {
        cpu.step();
        if cpu.finished() {
            break;
        }
    }
    common::gpu_test(|ctx| {
        let pass = SimulationPass::new(ctx, &gpu, None).unwrap();
        let mut left = steps;
        while left > 0 && !pass.finished(ctx).unwrap() {
            let run = left.min(100);
            pass.run(ctx, run, None).unwrap();
            left -= run;
        }
        pass.download(ctx, &mut gpu, None).unwrap();
    });
    let (c, g) = (cpu.metrics(), gpu.metrics());
    println!("{name}\ncpu {c:?}\ngpu {g:?}");
    (c, g)
}

#[test]
fn whole_runs_on_the_gpu_agree_on_the_metrics() {
    let (c, g) = both_runs("circle", Some(100), 100.0);
    assert_eq!((c.reached, g.reached), (1.0, 1.0));
    assert_eq!((c.stuck, g.stuck), (0, 0));
    assert!(c.collisions_per_agent_step <= 0.002 && g.collisions_per_agent_step <= 0.002);
    // Rounding parts the runs a little in the jam: the step counts and detours agree within 5%.
    assert!(
        (c.steps as f32 / g.steps as f32 - 1.0).abs() < 0.05,
        "{c:?}\n{g:?}"
    );
    assert!(
        (c.time_ratio.unwrap() / g.time_ratio.unwrap() - 1.0).abs() < 0.05,
        "{c:?}\n{g:?}"
    );
    assert!(
        (c.path_ratio.unwrap() / g.path_ratio.unwrap() - 1.0).abs() < 0.05,
        "{c:?}\n{g:?}"
    );
    // Obstacles, waypoints and wanderers with new goals and pauses.
    let (c, g) = both_runs("plaza", Some(200), 20.0);
    assert_eq!((c.steps, g.steps), (600, 600));
    assert!((c.reached - g.reached).abs() <= 0.05, "{c:?}\n{g:?}");
    assert_eq!((c.obstacle_penetrations, g.obstacle_penetrations), (0, 0));
    assert!(
        (c.time_ratio.unwrap() / g.time_ratio.unwrap() - 1.0).abs() < 0.1,
        "{c:?}\n{g:?}"
    );
}

/// `name` with bodies on the shipped humanoid gait.
fn with_bodies(name: &str, agents: Option<usize>) -> Simulation {
    let mut sim = load(name, agents);
    let set = asset::gait::load(
        &common::repo_path(asset::SHIPPED_GAIT),
        &asset::import::ImportOptions::default(),
    )
    .unwrap();
    sim.with_bodies(set.skeleton, set.clips, set.gait).unwrap();
    sim
}

#[test]
fn bodies_step_on_the_gpu_as_on_the_cpu() {
    // One step from the same state, in the crossing's flows.
    let mut cpu = with_bodies("crossing", Some(120));
    for _ in 0..400 {
        cpu.step();
    }
    let mut gpu = with_bodies("crossing", Some(120));
    common::gpu_test(|ctx| {
        let bodies = MotionPass::new(ctx, cpu.bodies().unwrap(), false).unwrap();
        let pass = SimulationPass::new(ctx, &cpu, Some(&bodies)).unwrap();
        pass.run(ctx, 1, Some(&bodies)).unwrap();
        pass.download(ctx, &mut gpu, Some(&bodies)).unwrap();
    });
    cpu.step();
    let (c, g) = (cpu.bodies().unwrap(), gpu.bodies().unwrap());
    let mut worst = 0.0f32;
    for i in 0..cpu.len() {
        let (a, b) = (c.states()[i], g.states()[i]);
        // The motion step's tolerance (tests/motion_gpu.rs), on positions and headings.
        let tolerance = 5.4e-5 * (1.0 + a.position.length());
        let apart = (a.position - b.position).length();
        assert!(apart <= tolerance, "body {i}: {a:?} / {b:?}");
        assert!(
            (a.heading - b.heading).abs() <= 1e-4,
            "body {i}: {a:?} / {b:?}"
        );
        assert!(
            (cpu.positions[i] - gpu.positions[i]).length() <= tolerance,
            "agent {i}"
        );
        assert_eq!(
            a.locks.map(|l| l.is_some()),
            b.locks.map(|l| l.is_some()),
            "body {i}"
        );
        worst = worst.max(apart);
    }
    println!(
        "{} bodies: largest position difference {worst:.2e} m",
        cpu.len()
    );
    // A whole run: both arrive, without collisions, with detours within 10%. The last
    // arrives after 62 s on the CPU (creeping the last metre, a body turns slowly).
    let mut cpu = with_bodies("crossing", Some(60));
    let mut gpu = with_bodies("crossing", Some(60));
    let steps = (70.0 / cpu.dt()) as usize;
    for _ in 0..steps {
        cpu.step();
    }
    common::gpu_test(|ctx| {
        let bodies = MotionPass::new(ctx, gpu.bodies().unwrap(), false).unwrap();
        let pass = SimulationPass::new(ctx, &gpu, Some(&bodies)).unwrap();
        pass.run(ctx, steps, Some(&bodies)).unwrap();
        pass.download(ctx, &mut gpu, Some(&bodies)).unwrap();
    });
    let (c, g) = (cpu.metrics(), gpu.metrics());
    println!("cpu {c:?}\ngpu {g:?}");
    assert_eq!((c.reached, g.reached), (1.0, 1.0));
    assert_eq!(
        (c.collisions_per_agent_step, g.collisions_per_agent_step),
        (0.0, 0.0)
    );
    assert!(
        (c.time_ratio.unwrap() / g.time_ratio.unwrap() - 1.0).abs() < 0.1,
        "{c:?}\n{g:?}"
    );
}

#[test]
fn a_simulation_too_big_for_the_device_names_the_limit() {
    use crowd::render::simulation::check_simulation_fits;
    use crowd::render::RenderError;
    common::gpu_test(|ctx| {
        check_simulation_fits(ctx, 100_000).unwrap();
        let Err(e) = check_simulation_fits(ctx, 50_000_000) else {
            panic!("50 million agents fit");
        };
        let message = e.to_string();
        println!("{message}");
        let RenderError::SimulationTooLarge { max_agents, .. } = e else {
            panic!("{message}");
        };
        assert!(
            message.contains("maxStorageBufferRange")
                || message.contains("maxComputeWorkGroupCount")
        );
        // The most that fit do, and one more does not.
        check_simulation_fits(ctx, max_agents as usize).unwrap();
        assert!(check_simulation_fits(ctx, max_agents as usize + 1).is_err());
    });
}

/// A forest of 100 pillars (400 edges, more than are scanned, so both backends go through
/// the obstacles' grid) with 300 wanderers among them and walls round it; the file's path.
fn forest() -> String {
    let dir = common::temp_dir("forest");
    let mut pillars = String::new();
    for k in 0..100 {
        let (x, z) = (-27.0 + 6.0 * (k % 10) as f32, -27.0 + 6.0 * (k / 10) as f32);
        pillars += &format!(
            "  <obstacle points=\"{} {}, {} {}, {} {}, {} {}\"/>\n",
            x - 0.5,
            z - 0.5,
            x + 0.5,
            z - 0.5,
            x + 0.5,
            z + 0.5,
            x - 0.5,
            z + 0.5
        );
    }
    let text = format!(
        r#"<scenario name="forest" dt="0.0333333" seconds="60">
  <group count="300" speed="1.3" speed-spread="0.2" max-speed="2" radius="0.25">
    <random min="-29 -29" max="29 29"/>
    <wander min="-29 -29" max="29 29" stand="0.2" pause="2"/>
  </group>
{pillars}  <wall points="-30 -30, 30 -30"/>
  <wall points="30 -30, 30 30"/>
  <wall points="30 30, -30 30"/>
  <wall points="-30 30, -30 -30"/>
</scenario>
"#
    );
    let path = dir.join("forest.scenario.xml");
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn the_obstacles_grid_gives_the_same_step_on_both() {
    let path = forest();
    let (n, differ, worst) = compare(&path, None, 300);
    println!("forest: {n} agents, {differ} differ by more than 1e-4 m/s (largest {worst:.2e} m/s)");
    assert!(
        differ * 1000 <= n,
        "{differ} of {n} differ; largest {worst}"
    );
    // A whole step: pushes out of the pillars, new goals clear of them, sight lines.
    let mut cpu = load(&path, None);
    for _ in 0..300 {
        cpu.step();
    }
    let mut gpu = load(&path, None);
    common::gpu_test(|ctx| {
        let pass = SimulationPass::new(ctx, &cpu, None).unwrap();
        pass.run(ctx, 1, None).unwrap();
        pass.download(ctx, &mut gpu, None).unwrap();
    });
    cpu.step();
    let tolerance = |i: usize| 1e-4 * cpu.dt() + 1e-6 * (1.0 + cpu.positions[i].length());
    let moved = (0..cpu.len())
        .filter(|&i| (gpu.positions[i] - cpu.positions[i]).length() > tolerance(i))
        .count();
    assert!(moved * 100 <= cpu.len(), "{moved} moved apart");
    for (c, g) in cpu.progress().iter().zip(gpu.progress()) {
        assert!(
            (c.goal - g.goal).length() < 1e-4 && c.draws == g.draws,
            "{c:?}\n{g:?}"
        );
    }
}

#[test]
fn a_crowd_walking_one_way_keeps_to_the_middle_on_both_backends() {
    // Keeping right only when meeting someone, a block of 120 at 2 per square metre ends as
    // many on each side of the corridor's axis as it began (when it kept right among any
    // neighbours, 96% ended in the right half).
    let steps = 900;
    let mut cpu = load("one-way", None);
    for _ in 0..steps {
        cpu.step();
    }
    let mut gpu = load("one-way", None);
    common::gpu_test(|ctx| {
        let pass = SimulationPass::new(ctx, &gpu, None).unwrap();
        pass.run(ctx, steps, None).unwrap();
        pass.download(ctx, &mut gpu, None).unwrap();
    });
    for (backend, sim) in [("cpu", &cpu), ("gpu", &gpu)] {
        let left = sim.positions.iter().filter(|p| p.y > 0.0).count();
        let share = left as f32 / sim.len() as f32;
        println!("{backend}: {left} of {} on the left", sim.len());
        assert!(
            (0.45..=0.55).contains(&share),
            "{backend}: {left} of {} on the left",
            sim.len()
        );
        let m = sim.metrics();
        assert_eq!(
            (m.collisions_per_agent_step, m.obstacle_penetrations),
            (0.0, 0),
            "{backend}: {m:?}"
        );
    }
}
