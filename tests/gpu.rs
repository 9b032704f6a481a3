//! The GPU compute pass against the CPU reference, on whatever Vulkan device there is (lavapipe
//! in CI), with validation (synchronization validation included) on and fatal. No device is a
//! failure, never a skip.

mod common;

use crowd::anim::clip::Clip;
use crowd::anim::compare::{compare, Comparison};
use crowd::anim::interp::Interpolation;
use crowd::anim::poses::model_poses;
use crowd::anim::skeleton::{JointDesc, Skeleton};
use crowd::anim::transform::Transform;
use crowd::asset::{self, SHIPPED_CLIPS};
use crowd::render::animate::{check_crowd_fits, DispatchShape, Hierarchy};

/// Every dispatch shape of the animate pass, the agent shapes walking the hierarchy as they do
/// by default (the humanoid's 17 joints looped).
const SHAPES: [(DispatchShape, Hierarchy); 3] = [
    (DispatchShape::AgentPerThread, Hierarchy::Auto),
    (DispatchShape::AgentPerThreadCoalesced, Hierarchy::Auto),
    (DispatchShape::JointPerThread, Hierarchy::Auto),
];
use crowd::anim::crowd::{Crowd, CrowdConfig};
use crowd::render::layout::JointMatrix;
use crowd::render::poses::gpu_model_poses;
use crowd::render::AnimatePass;
use crowd::render::RenderError;
use glam::{Mat4, Quat, Vec3};

fn shipped_clips() -> (Skeleton, Vec<Clip>) {
    asset::load_clips(SHIPPED_CLIPS).unwrap()
}

fn compare_frames(cpu: &[Vec<Mat4>], gpu: &[Vec<Mat4>]) -> Comparison {
    let mut total = Comparison::default();
    for (c, g) in cpu.iter().zip(gpu) {
        total.merge(&compare(c, g));
    }
    total
}

/// Key times, midpoints between keys, the loop wrap and times before the start.
fn interesting_times(clip: &Clip) -> Vec<f32> {
    let keys = clip.key_times();
    let d = clip.duration();
    let mut times = keys.to_vec();
    times.extend(keys.windows(2).map(|w| (w[0] + w[1]) / 2.0));
    times.extend(keys.windows(2).map(|w| w[0] + (w[1] - w[0]) * 0.137));
    times.extend([d - 1e-3, d, d + 1e-3, 2.0 * d + 0.01, -0.25, -d - 0.1, 57.3]);
    times
}

#[test]
fn gpu_matches_cpu_for_every_shipped_clip_at_keys_between_keys_and_across_the_wrap() {
    common::gpu_test(|ctx| {
        let (skeleton, clips) = shipped_clips();
        for clip in &clips {
            let times = interesting_times(clip);
            let cpu = model_poses(&skeleton, clip, &times);
            let gpu = gpu_model_poses(ctx, &skeleton, clip, &times).unwrap();
            let c = compare_frames(&cpu, &gpu);
            assert_eq!(c.matrices, times.len() * skeleton.len());
            assert!(c.within_tolerance(), "{}: {c:?}", clip.name());
        }
    });
}

#[test]
fn gpu_matches_cpu_for_a_crowd_of_10000_with_random_parameters_in_every_dispatch_shape() {
    common::gpu_test(|ctx| {
        let (skeleton, clips) = shipped_clips();
        let config = CrowdConfig::new(10_000, 42).with_ground_size(80.0);
        let crowd = Crowd::generate(skeleton, clips, &config).unwrap();
        let times = [0.0f32, 0.5, 1.23, 7.77, 123.4];
        let references: Vec<Vec<Mat4>> = times.iter().map(|&t| crowd.animate(t)).collect();
        for shape in SHAPES {
            let pass = AnimatePass::build(ctx, &crowd, true, shape.0, shape.1).unwrap();
            for (&t, reference) in times.iter().zip(&references) {
                pass.dispatch(ctx, t, true).unwrap();
                let c = compare(reference, &pass.world_matrices());
                assert_eq!(c.matrices, 10_000 * crowd.skeleton().len());
                assert!(c.within_tolerance(), "{shape:?}, t = {t}: {c:?}");
            }
        }
    });
}

/// Five joints in two chains from the root (a spine and a leg), which the agent shapes unroll
/// by default, and a looping clip of four keys turning each joint its own way.
fn branching_clip() -> (Skeleton, Clip) {
    let names = ["hips", "spine", "head", "thigh", "knee"];
    let parents = [None, Some(0), Some(1), Some(0), Some(3)];
    let joints = names
        .iter()
        .zip(parents)
        .map(|(name, parent)| JointDesc {
            name: (*name).into(),
            parent: parent.map(|p: usize| names[p].into()),
            rest: Transform::from_translation_rotation(Vec3::new(0.0, 0.3, 0.05), Quat::IDENTITY),
            bone: None,
        })
        .collect();
    let skeleton = Skeleton::new("branching", joints).unwrap();
    let keys = (0..4)
        .map(|k| {
            let pose = (0..names.len())
                .map(|j| {
                    let axis = Vec3::new(1.0 + j as f32, 0.3 * k as f32, 2.0 - j as f32);
                    Transform {
                        translation: Vec3::new(0.02 * k as f32, 0.3, 0.05 * j as f32),
                        rotation: Quat::from_axis_angle(axis.normalize(), 0.4 * (k + j) as f32),
                        scale: Vec3::ONE,
                    }
                })
                .collect();
            (0.3 * k as f32, pose)
        })
        .collect();
    let modes = vec![Interpolation::Slerp; names.len()];
    let clip = Clip::new("branching", "branching", true, 0.0, modes, keys).unwrap();
    (skeleton, clip)
}

#[test]
fn the_unrolled_and_looped_hierarchies_match_the_cpu() {
    common::gpu_test(|ctx| {
        let (skeleton, clip) = branching_clip();
        let config = CrowdConfig::new(1000, 9).with_ground_size(40.0);
        let crowd = Crowd::generate(skeleton, vec![clip], &config).unwrap();
        let times = [0.0f32, 0.13, 0.45, 0.9, 7.31];
        let references: Vec<Vec<Mat4>> = times.iter().map(|&t| crowd.animate(t)).collect();
        // The coalesced shape looped is the humanoid's (the tests above); unrolled, it is
        // this one's. (Lavapipe compiles it for 14-23 s at this size, 64 agents a workgroup.)
        for (shape, hierarchy) in [
            (DispatchShape::AgentPerThread, Hierarchy::Unrolled),
            (DispatchShape::AgentPerThread, Hierarchy::Looped),
            (DispatchShape::AgentPerThreadCoalesced, Hierarchy::Unrolled),
        ] {
            let pass = AnimatePass::build(ctx, &crowd, true, shape, hierarchy).unwrap();
            for (&t, reference) in times.iter().zip(&references) {
                pass.dispatch(ctx, t, true).unwrap();
                let c = compare(reference, &pass.world_matrices());
                assert_eq!(c.matrices, 1000 * 5);
                assert!(
                    c.within_tolerance(),
                    "{shape:?}, {hierarchy:?}, t = {t}: {c:?}"
                );
            }
        }
        assert!(Hierarchy::Auto.unrolls(8) && !Hierarchy::Auto.unrolls(9));
    });
}

/// A two-joint skeleton and a clip whose keys are chosen to be awkward.
fn edge_case_clip(looping: bool, mode: Interpolation, rotations: &[Quat]) -> (Skeleton, Clip) {
    let skeleton = Skeleton::new(
        "edge",
        vec![
            JointDesc {
                name: "root".into(),
                parent: None,
                rest: Transform::IDENTITY,
                bone: None,
            },
            JointDesc {
                name: "child".into(),
                parent: Some("root".into()),
                rest: Transform::from_translation_rotation(
                    Vec3::new(0.0, 0.5, 0.0),
                    Quat::IDENTITY,
                ),
                bone: None,
            },
        ],
    )
    .unwrap();
    let keys = rotations
        .iter()
        .enumerate()
        .map(|(k, &q)| {
            let root = Transform {
                translation: Vec3::new(0.1 * k as f32, 1.0, 0.0),
                rotation: q,
                scale: Vec3::ONE,
            };
            let child =
                Transform::from_translation_rotation(Vec3::new(0.0, 0.5, 0.0), q.conjugate());
            (0.25 + 0.5 * k as f32, vec![root, child])
        })
        .collect();
    let clip = Clip::new("edge", "edge", looping, 0.0, vec![mode; 2], keys).unwrap();
    (skeleton, clip)
}

#[test]
fn gpu_matches_cpu_on_edge_cases() {
    common::gpu_test(|ctx| {
        let q = Quat::from_axis_angle(Vec3::new(0.2, 0.9, -0.4).normalize(), 1.3);
        let cases = [
            ("identical neighbours", vec![q, q, q]),
            ("antipodal neighbours", vec![q, -q, q]),
            (
                "nearly identical",
                vec![
                    q,
                    q * Quat::from_rotation_x(2e-4),
                    q * Quat::from_rotation_x(3e-3),
                ],
            ),
            (
                "almost opposite rotations",
                vec![
                    Quat::IDENTITY,
                    Quat::from_rotation_y(3.1),
                    Quat::from_rotation_y(-3.1),
                ],
            ),
            (
                "right angles",
                vec![
                    Quat::IDENTITY,
                    Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
                    Quat::from_rotation_x(std::f32::consts::PI),
                ],
            ),
        ];
        for (name, rotations) in cases {
            for mode in [
                Interpolation::Slerp,
                Interpolation::Nlerp,
                Interpolation::Step,
            ] {
                for looping in [false, true] {
                    let (skeleton, clip) = edge_case_clip(looping, mode, &rotations);
                    // The first key is at 0.25 s: earlier times hold it.
                    let times: Vec<f32> = (-8..=40).map(|i| i as f32 * 0.0625).collect();
                    let cpu = model_poses(&skeleton, &clip, &times);
                    let gpu = gpu_model_poses(ctx, &skeleton, &clip, &times).unwrap();
                    let c = compare_frames(&cpu, &gpu);
                    assert!(
                        c.within_tolerance(),
                        "{name}, {mode:?}, loop {looping}: {c:?}"
                    );
                    assert!(
                        gpu.iter().flatten().all(|m| m.is_finite()),
                        "{name}: non-finite output"
                    );
                }
            }
        }
    });
}

#[test]
fn gpu_matches_cpu_while_agents_crossfade_between_clips() {
    common::gpu_test(|ctx| {
        let (skeleton, clips) = shipped_clips();
        // Not a multiple of any workgroup: the last group of each shape is part full.
        let config = CrowdConfig::new(2003, 77);
        let mut crowd = Crowd::generate(skeleton, clips, &config).unwrap();
        // Every third agent switches clips at a time of its own in the first two seconds.
        for i in (0..crowd.agents().len()).step_by(3) {
            let a = crowd.agents()[i];
            let switch = (i % 20) as f32 * 0.1;
            crowd.steer(
                i,
                switch,
                a.heading + 0.3,
                a.player.rate * 1.1,
                (a.player.clip + 1 + i % 4) % 5,
            );
        }
        let times = [0.05f32, 0.5, 1.01, 1.15, 1.9, 2.2, 9.0];
        let references: Vec<Vec<Mat4>> = times.iter().map(|&t| crowd.animate(t)).collect();
        assert!(times.iter().any(|&t| (0..crowd.agents().len())
            .filter(|&i| crowd.agent_blend(i, t).is_some())
            .count()
            > 50));
        for shape in SHAPES {
            let pass = AnimatePass::build(ctx, &crowd, true, shape.0, shape.1).unwrap();
            for (&t, reference) in times.iter().zip(&references) {
                pass.dispatch(ctx, t, true).unwrap();
                let c = compare(reference, &pass.world_matrices());
                assert!(c.within_tolerance(), "{shape:?}, t = {t}: {c:?}");
            }
        }
    });
}

#[test]
fn a_perturbed_gpu_result_is_caught() {
    common::gpu_test(|ctx| {
        let (skeleton, clips) = shipped_clips();
        let config = CrowdConfig::new(64, 5);
        let crowd = Crowd::generate(skeleton, clips, &config).unwrap();
        let pass = AnimatePass::new(ctx, &crowd, true).unwrap();
        let reference = crowd.animate(2.0);
        pass.dispatch(ctx, 2.0, true).unwrap();
        assert!(compare(&reference, &pass.world_matrices()).within_tolerance());

        // The read-back output with one element of one matrix changed by `delta`, read as
        // every comparison reads it.
        let corrupted = |index: usize, row: usize, col: usize, delta: f32| {
            let mut output = pass.joint_matrices().to_vec();
            output[index].rows[row][col] += delta;
            output.iter().map(JointMatrix::to_mat4).collect::<Vec<_>>()
        };
        // Just over the rotation tolerance in one element of one matrix.
        let c = compare(&reference, &corrupted(300, 1, 2, 5e-6));
        assert!(!c.within_tolerance() && c.worst == 300, "{c:?}");

        // A translation error relative to the position, in another matrix.
        let p = reference[700].w_axis.truncate().length();
        let c = compare(&reference, &corrupted(700, 0, 3, 3e-6 * (1.0 + p)));
        assert!(!c.within_tolerance() && c.worst == 700, "{c:?}");
        drop(pass);
    });
}

#[test]
fn a_crowd_too_large_for_the_device_names_the_limit() {
    common::gpu_test(|ctx| {
        let joints = 17;
        let err = check_crowd_fits(ctx, 100_000_000, joints).unwrap_err();
        let RenderError::CrowdTooLarge {
            max_humans,
            limit_name,
            ..
        } = &err
        else {
            panic!("{err}")
        };
        assert_eq!(*limit_name, "maxStorageBufferRange");
        let message = err.to_string();
        assert!(
            message.contains("maxStorageBufferRange")
                && message.contains(&format!("{max_humans} humans")),
            "{message}"
        );
        assert!(check_crowd_fits(ctx, *max_humans as usize, joints).is_ok());
        assert!(check_crowd_fits(ctx, *max_humans as usize + 1, joints).is_err());
    });
}

/// The runner's check is live: a validation error fails the test.
#[test]
#[should_panic(expected = "1 Vulkan validation errors")]
fn the_test_runner_fails_a_test_that_breaks_a_validation_rule() {
    common::gpu_test(|ctx| {
        use ash::vk;
        // Size 0 breaks VUID-VkBufferCreateInfo-size-00912.
        let info = vk::BufferCreateInfo::default()
            .size(0)
            .usage(vk::BufferUsageFlags::STORAGE_BUFFER);
        // SAFETY: the create info lives until the call returns; the buffer, made only to be
        // reported, is freed unused when its owner drops at once.
        if let Ok(buffer) = unsafe { ctx.device.create_buffer(&info, None) } {
            drop(crowd::vk::Owned::new(&ctx.device, buffer));
        }
    });
}

/// A panicking body still closes the context, and the panic is the test's failure.
#[test]
#[should_panic(expected = "the body's own failure")]
fn the_test_runner_reports_the_bodys_panic() {
    common::gpu_test(|_| panic!("the body's own failure"));
}

#[test]
fn the_pipeline_cache_is_kept_per_device_and_a_foreign_or_corrupt_file_is_replaced() {
    use crowd::vk::pipeline_cache::{file_name, fits};
    use crowd::vk::{GpuContext, GpuOptions};
    let folder = common::temp_dir("pipeline-cache");
    let options = GpuOptions {
        validation: true,
        device: std::env::var("CROWD_DEVICE").ok(),
        pipeline_cache: Some(folder.clone()),
    };
    let animate = |ctx: &GpuContext| {
        let (skeleton, clips) = shipped_clips();
        let crowd = Crowd::generate(skeleton, clips, &CrowdConfig::new(64, 3)).unwrap();
        let pass = AnimatePass::new(ctx, &crowd, true).unwrap();
        pass.dispatch(ctx, 1.0, true).unwrap();
        assert!(compare(&crowd.animate(1.0), &pass.world_matrices()).within_tolerance());
    };
    let run = || {
        let ctx = GpuContext::new(&options).unwrap();
        animate(&ctx);
        let properties = ctx.properties;
        assert_eq!(ctx.close(), 0, "validation errors or leaks");
        let path = folder.join(file_name(&properties));
        (std::fs::read(&path).unwrap(), properties, path)
    };
    // Written when the context closes, and read back by the next.
    let (data, properties, path) = run();
    assert!(fits(&data, &properties), "{} bytes", data.len());
    assert!(fits(&run().0, &properties));
    // Another device's cache, a truncated file and noise are not given to the driver; the run
    // works and writes its own.
    let mut foreign = data.clone();
    foreign[8] ^= 0xff;
    assert!(!fits(&foreign, &properties));
    for bad in [foreign, data[..20].to_vec(), vec![0xA5; 4096]] {
        std::fs::write(&path, &bad).unwrap();
        let (written, ..) = run();
        assert!(fits(&written, &properties));
    }
}
