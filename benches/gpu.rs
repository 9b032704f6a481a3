//! GPU compute: one dispatch animating the whole crowd (submit and wait, no readback), in every
//! dispatch shape (the agent shapes with the hierarchy unrolled and looped), for the shipped humanoid's walk and CesiumMan, on the default Vulkan device
//! (CROWD_DEVICE picks another). Throughput is agents x joints per second.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use crowd::anim::crowd::{Crowd, CrowdConfig};
use crowd::asset;
use crowd::render::animate::{DispatchShape, Hierarchy};
use crowd::render::AnimatePass;
use crowd::vk::recorder::Recorder;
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
            for (name, shape, hierarchy) in [
                (
                    "agent_unrolled",
                    DispatchShape::AgentPerThread,
                    Hierarchy::Unrolled,
                ),
                (
                    "agent_looped",
                    DispatchShape::AgentPerThread,
                    Hierarchy::Looped,
                ),
                (
                    "agent_coalesced_unrolled",
                    DispatchShape::AgentPerThreadCoalesced,
                    Hierarchy::Unrolled,
                ),
                (
                    "agent_coalesced_looped",
                    DispatchShape::AgentPerThreadCoalesced,
                    Hierarchy::Looped,
                ),
                ("joint", DispatchShape::JointPerThread, Hierarchy::Auto),
            ] {
                let pass = AnimatePass::build(&ctx, &crowd, false, shape, hierarchy).unwrap();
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

/// The walking crowd on the speed wave: one step (steering, motion, foot locks) alone, and a
/// step with the poses (gait blend, forward kinematics, foot IK), each submitted and waited for.
fn gpu_motion_step(c: &mut Criterion) {
    use crowd::render::MotionPass;
    use crowd::sim::walkers::Walkers;
    let ctx = GpuContext::new(&GpuOptions::from_env()).expect("a Vulkan device");
    let set = asset::gait::load(
        std::path::Path::new(asset::SHIPPED_GAIT),
        &asset::import::ImportOptions::default(),
    )
    .expect("the shipped gait");
    let mut group = c.benchmark_group("gpu_motion_step");
    for humans in [1_000usize, 10_000, 100_000] {
        let walkers = Walkers::wave(
            set.skeleton.clone(),
            set.clips.clone(),
            set.gait.clone(),
            humans,
            1,
            1.0 / 60.0,
        )
        .expect("the speed wave");
        let pass = MotionPass::new(&ctx, &walkers, false).expect("the motion pass");
        group.throughput(Throughput::Elements(humans as u64));
        group.bench_with_input(BenchmarkId::new("step", humans), &humans, |b, _| {
            b.iter(|| pass.step(&ctx, 1).unwrap())
        });
        group.bench_with_input(
            BenchmarkId::new("step_and_pose", humans),
            &humans,
            |b, _| {
                b.iter(|| {
                    ctx.submit_and_wait(|cmd| {
                        let mut rec = Recorder::new(&ctx, cmd);
                        pass.record_step(&mut rec);
                        pass.record_pose(&mut rec);
                    })
                    .unwrap()
                })
            },
        );
    }
    group.finish();
}

criterion_group!(benches, gpu_compute, gpu_motion_step);
criterion_main!(benches);
