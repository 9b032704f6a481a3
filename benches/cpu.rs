//! CPU animation of a whole crowd, one frame per iteration: the reference, and the fast path on
//! one thread and on all, for the shipped humanoid's walk and for CesiumMan (19 joints, 48 keys).
//! Throughput is agents x joints per second.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use crowd::anim::crowd::{Crowd, CrowdConfig};
use crowd::anim::fast::FastCrowd;
use crowd::anim::matrix::JointMatrix;
use crowd::asset;
use glam::Mat4;

const SIZES: [usize; 3] = [1_000, 10_000, 100_000];

fn crowds() -> Vec<(&'static str, usize, Crowd)> {
    let sources = [
        ("humanoid_walk", "walk"),
        ("cesium_man", "tests/data/gltf/CesiumMan.glb"),
    ];
    let mut out = Vec::new();
    for (name, clip) in sources {
        let (skeleton, clips) = asset::load_clips(&[clip]).expect("bench clips load");
        for humans in SIZES {
            let config = CrowdConfig::new(humans, 1);
            out.push((
                name,
                humans,
                Crowd::generate(skeleton.clone(), clips.clone(), &config).unwrap(),
            ));
        }
    }
    out
}

/// Frame times: advancing 1/60 s, or jumping anywhere in the first minute.
fn next_time(t: &mut f32, frame: &mut u32, random: bool) -> f32 {
    *frame = frame.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
    *t = if random {
        (*frame >> 8) as f32 / (1u32 << 24) as f32 * 60.0
    } else {
        *t + 1.0 / 60.0
    };
    *t
}

fn cpu(c: &mut Criterion) {
    for (clip, humans, crowd) in crowds() {
        let joints = crowd.skeleton().len();
        let mut group = c.benchmark_group(format!("cpu/{clip}"));
        group.throughput(Throughput::Elements((humans * joints) as u64));
        group.sample_size(if humans >= 100_000 { 10 } else { 20 });

        let mut out = vec![Mat4::IDENTITY; humans * joints];
        let mut scratch = crowd::anim::crowd::AgentScratch::new(joints);
        let (mut t, mut frame) = (0.0f32, 0u32);
        group.bench_with_input(BenchmarkId::new("reference", humans), &humans, |b, _| {
            b.iter(|| {
                let now = next_time(&mut t, &mut frame, false);
                for (i, chunk) in out.chunks_exact_mut(joints).enumerate() {
                    crowd.animate_agent(i, black_box(now), &mut scratch, chunk);
                }
            })
        });

        let fast = FastCrowd::new(&crowd).expect("no crossfades");
        let mut matrices = vec![
            JointMatrix {
                rows: [[0.0; 4]; 3]
            };
            humans * joints
        ];
        for (name, random) in [
            ("fast_1thread_advancing", false),
            ("fast_1thread_random", true),
        ] {
            group.bench_with_input(BenchmarkId::new(name, humans), &humans, |b, _| {
                b.iter(|| {
                    fast.animate(
                        black_box(next_time(&mut t, &mut frame, random)),
                        &mut matrices,
                    )
                })
            });
        }
        group.bench_with_input(
            BenchmarkId::new("fast_all_threads", humans),
            &humans,
            |b, _| {
                b.iter(|| {
                    fast.animate_parallel(
                        black_box(next_time(&mut t, &mut frame, false)),
                        &mut matrices,
                    )
                })
            },
        );
        group.finish();
    }
}

criterion_group!(benches, cpu);
criterion_main!(benches);
