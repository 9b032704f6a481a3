//! The motion step on the GPU against the CPU reference: 10,000 agents with random desired
//! velocities, 600 steps of 1/60 s.

mod common;

use std::path::Path;

use common::Rng;
use crowd::asset;
use crowd::asset::import::ImportOptions;
use crowd::render::motion::MotionPass;
use crowd::sim::motion::{MotionLimits, MotionState};
use glam::Vec2;

#[test]
fn gpu_steps_match_the_cpu_after_600_steps_of_10000_agents() {
    let set = asset::gait::load(Path::new(asset::SHIPPED_GAIT), &ImportOptions::default()).unwrap();
    let limits = MotionLimits::default();
    let dt = 1.0 / 60.0;
    let mut rng = Rng(2026);
    let n = 10_000;
    let mut states: Vec<MotionState> = (0..n)
        .map(|_| {
            let p = Vec2::new(rng.unit() * 200.0 - 100.0, rng.unit() * 200.0 - 100.0);
            MotionState::at(p, rng.unit() * std::f32::consts::TAU)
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
    common::gpu_test(|ctx| {
        let pass = MotionPass::new(ctx, &set.gait, &limits, &states, &desired, dt).unwrap();
        pass.step(ctx, 600).unwrap();
        let gpu = pass.read_states(ctx).unwrap();
        for _ in 0..600 {
            for (s, d) in states.iter_mut().zip(&desired) {
                *s = s.step(*d, &set.gait, &limits, dt);
            }
        }
        let mut worst = (0.0f32, 0.0f32, 0.0f32, 0.0f32);
        for (i, (c, g)) in states.iter().zip(&gpu).enumerate() {
            let p = Vec2::from(g.position);
            let position = (p - c.position).length() / (1.0 + c.position.length());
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
                position <= 1e-4,
                "agent {i}: {c:?} on the CPU, {g:?} on the GPU"
            );
            assert!(
                speed <= 1e-4 && heading <= 1e-4 && phase <= 1e-3,
                "agent {i}: {c:?} / {g:?}"
            );
            worst = (
                worst.0.max(position),
                worst.1.max(speed),
                worst.2.max(heading),
                worst.3.max(phase),
            );
        }
        println!("largest differences: position {:.2e} x (1 + |p|), speed {:.2e} m/s, heading {:.2e} rad, phase {:.2e}", worst.0, worst.1, worst.2, worst.3);
    });
}
