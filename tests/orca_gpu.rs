//! ORCA's new velocities on the GPU against the CPU reference, from the same state: RVO2's
//! Circle of 10,000 in its jam, and the Blocks among their obstacles.

mod common;

use crowd::asset;
use crowd::render::orca::OrcaPass;
use crowd::sim::scenario::Simulation;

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
        let pass = OrcaPass::new(ctx, &sim).unwrap();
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

#[test]
fn whole_runs_agree_on_the_metrics() {
    let file = asset::scenario::load(&asset::scenario_path("circle")).unwrap();
    let scenario = file.scenario.with_agents(100);
    let mut cpu = Simulation::new(&scenario, 1).unwrap();
    let mut gpu = Simulation::new(&scenario, 1).unwrap();
    common::gpu_test(|ctx| {
        let pass = OrcaPass::new(ctx, &gpu).unwrap();
        for _ in 0..3000 {
            if !cpu.finished() {
                cpu.step();
            }
            if !gpu.finished() {
                gpu.prefer();
                let v = pass.new_velocities(ctx, &gpu).unwrap();
                gpu.advance(&v);
            }
        }
    });
    let (c, g) = (cpu.metrics(), gpu.metrics());
    println!("cpu {c:?}\ngpu {g:?}");
    assert_eq!((c.reached, g.reached), (1.0, 1.0));
    assert_eq!((c.stuck, g.stuck), (0, 0));
    assert!(c.collisions_per_agent_step <= 0.002 && g.collisions_per_agent_step <= 0.002);
    // Rounding parts the runs a little in the jam: the detours agree within 5%.
    assert!(
        (c.time_ratio / g.time_ratio - 1.0).abs() < 0.05,
        "{c:?}\n{g:?}"
    );
    assert!(
        (c.path_ratio / g.path_ratio - 1.0).abs() < 0.05,
        "{c:?}\n{g:?}"
    );
}
