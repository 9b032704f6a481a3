//! CPU reference: sampling plus forward kinematics for a whole crowd, one frame.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use crowd::assets;
use crowd::crowd::{Crowd, CrowdConfig};
use glam::Mat4;
use std::hint::black_box;

fn cpu_reference(c: &mut Criterion) {
    let (skeleton, clips) = assets::load_clips(&["walk", "run"]).unwrap();
    let mut group = c.benchmark_group("cpu_reference");
    for humans in [1_000usize, 10_000] {
        let config = CrowdConfig {
            humans,
            seed: 1,
            ground_size: None,
        };
        let crowd = Crowd::generate(skeleton.clone(), clips.clone(), &config).unwrap();
        let joints = crowd.skeleton.len();
        let mut out = vec![Mat4::IDENTITY; humans * joints];
        let mut locals = vec![crowd::transform::Transform::IDENTITY; joints];
        group.throughput(Throughput::Elements((humans * joints) as u64));
        let mut t = 0.0f32;
        group.bench_with_input(BenchmarkId::new("humanoid", humans), &humans, |b, _| {
            b.iter(|| {
                t += 1.0 / 60.0;
                for (i, chunk) in out.chunks_exact_mut(joints).enumerate() {
                    crowd.animate_agent(i, black_box(t), &mut locals, chunk);
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, cpu_reference);
criterion_main!(benches);
