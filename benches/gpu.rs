//! GPU compute: one dispatch animating the whole crowd (submit and wait, no readback), in both
//! dispatch shapes, for the shipped humanoid's walk and CesiumMan, on the default Vulkan device
//! (CROWD_DEVICE picks another). Throughput is agents x joints per second.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use crowd::asset;
use crowd::render::animate::DispatchShape;
use crowd::render::AnimatePass;
use crowd::sim::crowd::{Crowd, CrowdConfig};
use crowd::vk::{GpuContext, GpuOptions};

fn gpu_compute(c: &mut Criterion) {
    let ctx = GpuContext::new(&GpuOptions::from_env()).expect("a Vulkan device");
    eprintln!("gpu_compute on {}", ctx.device_name());
    for (clip, file) in [
        ("humanoid_walk", "walk"),
        ("cesium_man", "tests/data/gltf/CesiumMan.glb"),
    ] {
        let (skeleton, clips) = asset::load_clips(&[file]).expect("bench clips load");
        let mut group = c.benchmark_group(format!("gpu_compute/{clip}"));
        group.sample_size(10);
        for humans in [1_000usize, 10_000, 100_000] {
            let config = CrowdConfig::new(humans, 1);
            let crowd = Crowd::generate(skeleton.clone(), clips.clone(), &config).unwrap();
            group.throughput(Throughput::Elements(
                (humans * crowd.skeleton().len()) as u64,
            ));
            for (name, shape) in [
                ("agent", DispatchShape::AgentPerThread),
                ("joint", DispatchShape::JointPerThread),
            ] {
                let pass = AnimatePass::with_shape(&ctx, &crowd, false, shape).unwrap();
                pass.dispatch(&ctx, 0.0, false).unwrap(); // compiles the pipeline on first use
                let mut t = 0.0f32;
                group.bench_with_input(BenchmarkId::new(name, humans), &humans, |b, _| {
                    b.iter(|| {
                        t += 1.0 / 60.0;
                        pass.dispatch(&ctx, t, false).unwrap()
                    })
                });
            }
        }
        group.finish();
    }
}

/// One motion step of the whole crowd towards random desired velocities (submit and wait).
fn gpu_motion_step(c: &mut Criterion) {
    use crowd::render::motion::MotionPass;
    use crowd::sim::motion::{MotionLimits, MotionState};
    let ctx = GpuContext::new(&GpuOptions::from_env()).expect("a Vulkan device");
    let set = asset::gait::load(
        std::path::Path::new(asset::SHIPPED_GAIT),
        &asset::import::ImportOptions::default(),
    )
    .expect("the shipped gait");
    let mut group = c.benchmark_group("gpu_motion_step");
    for humans in [1_000usize, 10_000, 100_000] {
        let states: Vec<MotionState> = (0..humans)
            .map(|i| MotionState::at(glam::Vec2::new(i as f32 * 0.01, 0.0), 0.0))
            .collect();
        let desired: Vec<glam::Vec2> = (0..humans)
            .map(|i| glam::Vec2::from_angle(i as f32 * 0.37) * (i % 50) as f32 * 0.1)
            .collect();
        let pass = MotionPass::new(
            &ctx,
            &set.gait,
            &MotionLimits::default(),
            &states,
            &desired,
            1.0 / 60.0,
        )
        .expect("the motion pass");
        group.throughput(Throughput::Elements(humans as u64));
        group.bench_with_input(BenchmarkId::from_parameter(humans), &humans, |b, _| {
            b.iter(|| pass.step(&ctx, 1).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, gpu_compute, gpu_motion_step);
criterion_main!(benches);
