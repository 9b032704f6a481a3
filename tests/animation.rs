//! Sampling, forward kinematics, the shipped clips and the crowd model.

mod common;

use common::orthonormal_error;
use crowd::anim::clip::Clip;
use crowd::anim::crowd::{wrap_square, Crowd, CrowdConfig};
use crowd::anim::interp::Interpolation;
use crowd::anim::poses::model_poses;
use crowd::anim::sampling::{
    clip_local_time, key_interval, rest_model, JobError, LocalToModelJob, SamplingJob,
};
use crowd::anim::skeleton::{JointDesc, Skeleton};
use crowd::anim::transform::Transform;
use crowd::asset::{self, SHIPPED_CLIPS};
use glam::{Mat4, Quat, Vec2, Vec3};

fn shipped(name: &str) -> (Skeleton, Clip) {
    asset::load_clip(&asset::clip_path(name), None).expect("shipped clip loads")
}

fn joint(name: &str, parent: Option<&str>, offset: Vec3, rotation: Quat) -> JointDesc {
    JointDesc {
        name: name.into(),
        parent: parent.map(Into::into),
        rest: Transform::from_translation_rotation(offset, rotation),
        bone: None,
    }
}

fn assert_mat_near(a: &Mat4, b: &Mat4, tol: f32) {
    let d = a
        .to_cols_array()
        .iter()
        .zip(b.to_cols_array())
        .fold(0.0f32, |m, (x, y)| m.max((x - y).abs()));
    assert!(d <= tol, "matrices differ by {d}:\n{a}\n{b}");
}

#[test]
fn forward_kinematics_of_an_arm_bent_90_degrees() {
    // Shoulder at (0, 1, 0), upper arm of 0.3 m along +x; the elbow turns 90 degrees about z,
    // so the forearm of 0.25 m points along +y.
    let arm = Skeleton::new(
        "arm",
        vec![
            joint("shoulder", None, Vec3::new(0.0, 1.0, 0.0), Quat::IDENTITY),
            joint(
                "elbow",
                Some("shoulder"),
                Vec3::new(0.3, 0.0, 0.0),
                Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
            ),
            joint(
                "wrist",
                Some("elbow"),
                Vec3::new(0.25, 0.0, 0.0),
                Quat::IDENTITY,
            ),
        ],
    )
    .unwrap();
    let model = rest_model(&arm);
    let elbow = Mat4::from_cols_array(&[
        0., 1., 0., 0., -1., 0., 0., 0., 0., 0., 1., 0., 0.3, 1., 0., 1.,
    ]);
    let wrist = Mat4::from_cols_array(&[
        0., 1., 0., 0., -1., 0., 0., 0., 0., 0., 1., 0., 0.3, 1.25, 0., 1.,
    ]);
    assert_mat_near(
        &model[0],
        &Mat4::from_translation(Vec3::new(0.0, 1.0, 0.0)),
        0.0,
    );
    assert_mat_near(&model[1], &elbow, 1e-7);
    assert_mat_near(&model[2], &wrist, 1e-7);
}

#[test]
fn forward_kinematics_applies_the_root_placement() {
    let (skeleton, clip) = shipped("walk");
    let mut locals = vec![Transform::IDENTITY; skeleton.len()];
    SamplingJob {
        clip: &clip,
        time: 0.3,
        output: &mut locals,
    }
    .run()
    .unwrap();
    let placement = Mat4::from_scale_rotation_translation(
        Vec3::splat(1.1),
        Quat::from_rotation_y(0.7),
        Vec3::new(3.0, 0.0, -2.0),
    );
    let mut model = vec![Mat4::IDENTITY; skeleton.len()];
    let mut world = vec![Mat4::IDENTITY; skeleton.len()];
    LocalToModelJob {
        skeleton: &skeleton,
        input: &locals,
        root: Mat4::IDENTITY,
        output: &mut model,
    }
    .run()
    .unwrap();
    LocalToModelJob {
        skeleton: &skeleton,
        input: &locals,
        root: placement,
        output: &mut world,
    }
    .run()
    .unwrap();
    for (m, w) in model.iter().zip(&world) {
        assert_mat_near(&(placement * *m), w, 1e-5);
    }
}

#[test]
fn jobs_reject_outputs_that_are_too_small() {
    let (skeleton, clip) = shipped("walk");
    let mut short = vec![Transform::IDENTITY; skeleton.len() - 1];
    let err = SamplingJob {
        clip: &clip,
        time: 0.0,
        output: &mut short,
    }
    .run()
    .unwrap_err();
    assert_eq!(
        err,
        JobError::OutputSize {
            needed: skeleton.len(),
            got: skeleton.len() - 1
        }
    );
    let locals = vec![Transform::IDENTITY; skeleton.len()];
    let mut out = vec![Mat4::IDENTITY; 3];
    let err = LocalToModelJob {
        skeleton: &skeleton,
        input: &locals,
        root: Mat4::IDENTITY,
        output: &mut out,
    }
    .run()
    .unwrap_err();
    assert_eq!(
        err,
        JobError::OutputSize {
            needed: skeleton.len(),
            got: 3
        }
    );
}

#[test]
fn skeleton_is_ordered_parents_first() {
    let s = Skeleton::new(
        "shuffled",
        vec![
            joint("hand", Some("arm"), Vec3::X, Quat::IDENTITY),
            joint("arm", Some("root"), Vec3::X, Quat::IDENTITY),
            joint("root", None, Vec3::ZERO, Quat::IDENTITY),
        ],
    )
    .unwrap();
    let names: Vec<&str> = s.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["root", "arm", "hand"]);
    assert_eq!(s.parent_indices(), [-1, 0, 1]);
}

#[test]
fn the_humanoid_is_an_adult_of_about_1_75_m() {
    let skeleton =
        asset::load_skeleton(std::path::Path::new("keyframes/humanoid.skeleton.xml")).unwrap();
    assert!((15..=20).contains(&skeleton.len()));
    for name in [
        "pelvis",
        "spine",
        "chest",
        "neck",
        "head",
        "l_shoulder",
        "l_elbow",
        "l_wrist",
        "r_hip",
        "r_knee",
        "r_ankle",
    ] {
        assert!(skeleton.find(name).is_some(), "no joint {name}");
    }
    let model = rest_model(&skeleton);
    let (lo, hi) = skeleton
        .bone_corners(&model)
        .fold((f32::MAX, f32::MIN), |(lo, hi), c| {
            (lo.min(c.y), hi.max(c.y))
        });
    assert!(lo.abs() < 0.01, "feet at {lo} m, not on the ground");
    assert!((1.70..=1.80).contains(&hi), "height {hi} m");
}

#[test]
fn sampling_at_a_key_time_gives_that_key() {
    for name in SHIPPED_CLIPS {
        let (_, clip) = shipped(name);
        for (k, &t) in clip.key_times().iter().enumerate() {
            let mut out = vec![Transform::IDENTITY; clip.joint_count()];
            SamplingJob {
                clip: &clip,
                time: t,
                output: &mut out,
            }
            .run()
            .unwrap();
            for (j, (got, want)) in out.iter().zip(clip.key_pose(k)).enumerate() {
                let err = common::angle_between(got.rotation, want.rotation);
                assert!(err < 1e-6, "{name} key {k} joint {j}: {err} rad off");
                assert!((got.translation - want.translation).abs().max_element() < 1e-6);
            }
        }
    }
}

#[test]
fn key_interval_holds_the_ends() {
    let times = [0.5f32, 1.0, 2.0];
    for t in [-3.0f32, 0.0, 0.5] {
        let before = key_interval(&times, t);
        assert_eq!((before.first, before.alpha), (0, 0.0), "at {t}");
    }
    let mid = key_interval(&times, 1.5);
    assert_eq!((mid.first, mid.second, mid.alpha), (1, 2, 0.5));
    let after = key_interval(&times, 9.0);
    assert_eq!((after.first, after.second), (2, 2));
}

#[test]
fn looping_clips_wrap_and_others_hold() {
    let (skeleton, walk) = shipped("walk");
    let d = walk.duration();
    for t in [0.05f32, 0.3, 0.77] {
        let a = model_poses(&skeleton, &walk, &[t])[0].clone();
        let b = model_poses(&skeleton, &walk, &[t + 2.0 * d])[0].clone();
        let c = model_poses(&skeleton, &walk, &[t - d])[0].clone();
        for j in 0..skeleton.len() {
            assert_mat_near(&a[j], &b[j], 2e-6);
            assert_mat_near(&a[j], &c[j], 2e-6);
        }
    }
    let mut once = walk.clone();
    once.set_looping(false).unwrap();
    assert_eq!(clip_local_time(&once, d + 5.0), d + 5.0);
    let end = model_poses(&skeleton, &once, &[d])[0].clone();
    let late = model_poses(&skeleton, &once, &[d + 5.0])[0].clone();
    let first = model_poses(&skeleton, &once, &[0.0])[0].clone();
    let early = model_poses(&skeleton, &once, &[-1.0])[0].clone();
    assert_eq!(end, late);
    assert_eq!(first, early);
}

#[test]
fn step_interpolation_holds_each_key() {
    let (skeleton, walk) = shipped("walk");
    let mut stepped = Clip::new(
        "stepped",
        skeleton.name(),
        true,
        0.0,
        vec![Interpolation::Step; skeleton.len()],
        (0..walk.key_count())
            .map(|k| (walk.key_times()[k], walk.key_pose(k).to_vec()))
            .collect(),
    )
    .unwrap();
    stepped.set_looping(true).unwrap();
    let t1 = walk.key_times()[1];
    let t2 = walk.key_times()[2];
    let at_key = model_poses(&skeleton, &stepped, &[t1]);
    let before_next = model_poses(&skeleton, &stepped, &[t2 - 1e-3]);
    assert_eq!(at_key, before_next);
    assert_ne!(at_key, model_poses(&skeleton, &stepped, &[t2]));
}

#[test]
fn every_shipped_clip_samples_to_finite_orthonormal_matrices() {
    for name in SHIPPED_CLIPS {
        let (skeleton, clip) = shipped(name);
        let times: Vec<f32> = (0..200)
            .map(|i| i as f32 * clip.duration() / 199.0)
            .collect();
        for (t, frame) in times.iter().zip(model_poses(&skeleton, &clip, &times)) {
            for (j, m) in frame.iter().enumerate() {
                assert!(m.is_finite(), "{name} at {t}: joint {j} not finite");
                let e = orthonormal_error(m);
                assert!(e < 1e-5, "{name} at {t}: joint {j} off orthonormal by {e}");
            }
        }
    }
}

/// Speed at which the lower foot moves backwards in model space while it does so: the speed the
/// ground must pass under the character for the planted foot to stay put. (Spans where the
/// lower foot moves forwards are a swing foot brushing the ground, not a planted one.)
fn stance_foot_speed(skeleton: &Skeleton, clip: &Clip) -> f32 {
    let feet = [
        skeleton.find("l_ankle").unwrap(),
        skeleton.find("r_ankle").unwrap(),
    ];
    let n = 400;
    let dt = clip.duration() / n as f32;
    let times: Vec<f32> = (0..=n).map(|i| i as f32 * dt).collect();
    let frames = model_poses(skeleton, clip, &times);
    let (mut travelled, mut time) = (0.0, 0.0);
    for w in frames.windows(2) {
        let lower = *feet
            .iter()
            .min_by(|&&a, &&b| w[0][a].w_axis.y.total_cmp(&w[0][b].w_axis.y))
            .unwrap();
        let back = w[0][lower].w_axis.z - w[1][lower].w_axis.z;
        if back > 0.0 {
            travelled += back;
            time += dt;
        }
    }
    travelled / time
}

#[test]
fn walk_and_run_ground_speeds_match_their_strides() {
    for name in ["walk", "run"] {
        let (skeleton, clip) = shipped(name);
        let feet = stance_foot_speed(&skeleton, &clip);
        let ratio = clip.ground_speed() / feet;
        eprintln!(
            "{name}: ground speed {} m/s, planted foot moves at {feet} m/s",
            clip.ground_speed()
        );
        assert!(
            (0.85..=1.15).contains(&ratio),
            "{name}: ground speed {} m/s, planted foot moves at {feet} m/s",
            clip.ground_speed()
        );
    }
    let (_, walk) = shipped("walk");
    let (_, run) = shipped("run");
    assert!(
        run.duration() < walk.duration(),
        "a run cycle is shorter than a walk cycle"
    );
    assert!(
        run.ground_speed() * run.duration() > walk.ground_speed() * walk.duration(),
        "a run stride is longer"
    );
}

fn walk_and_run_crowd(humans: usize, seed: u64) -> Crowd {
    let (skeleton, walk) = shipped("walk");
    let (_, run) = shipped("run");
    Crowd::generate(skeleton, vec![walk, run], &CrowdConfig::new(humans, seed)).unwrap()
}

#[test]
fn a_seed_names_one_crowd() {
    let a = walk_and_run_crowd(500, 7);
    let b = walk_and_run_crowd(500, 7);
    let c = walk_and_run_crowd(500, 8);
    assert_eq!(a.agents(), b.agents());
    assert_ne!(a.agents(), c.agents());
    let runners = a.agents().iter().filter(|ag| ag.player.clip == 1).count();
    assert!(
        (150..350).contains(&runners),
        "{runners} of 500 run: the mix is not even"
    );
    for ag in a.agents() {
        assert!(
            (0.0..1.0).contains(&ag.player.phase)
                && (0.9..=1.1).contains(&ag.player.rate)
                && (0.9..=1.1).contains(&ag.scale)
        );
        assert!(ag.start.abs().max_element() <= a.ground_size() / 2.0);
    }
}

#[test]
fn locomotion_is_stateless_and_wraps_around_the_ground() {
    let crowd = walk_and_run_crowd(50, 3);
    let half = crowd.ground_size() / 2.0;
    for i in 0..crowd.agents().len() {
        let a = crowd.agents()[i];
        let speed = crowd.clips()[a.player.clip].ground_speed() * a.player.rate * a.scale;
        for t in [0.0f32, 1.0, 10.0, 100.0] {
            let p = crowd.placement(i, t).w_axis;
            assert!(p.x.abs() <= half && p.z.abs() <= half && p.y == 0.0);
            let expected = wrap_square(a.start + a.direction() * speed * t, crowd.ground_size());
            assert!((Vec2::new(p.x, p.z) - expected).length() < 1e-3);
        }
        // Over a short time the agent moves along its heading at its speed.
        let p0 = crowd.placement(i, 2.0).w_axis;
        let p1 = crowd.placement(i, 2.01).w_axis;
        let v = Vec2::new(p1.x - p0.x, p1.z - p0.z) / 0.01;
        if v.length() < speed * 2.0 {
            assert!(
                (v - a.direction() * speed).length() < 0.01 * speed.max(1.0),
                "agent {i}: velocity {v}"
            );
        }
    }
}

#[test]
fn a_joint_world_transform_is_placement_times_model() {
    let crowd = walk_and_run_crowd(20, 11);
    let t = 1.7;
    let world = crowd.animate(t);
    let joints = crowd.skeleton().len();
    for i in 0..crowd.agents().len() {
        let clip = &crowd.clips()[crowd.agents()[i].player.clip];
        let model = model_poses(crowd.skeleton(), clip, &[crowd.agent_clip_time(i, t)]).remove(0);
        for j in 0..joints {
            assert_mat_near(
                &world[i * joints + j],
                &(crowd.placement(i, t) * model[j]),
                1e-4,
            );
        }
    }
}

#[test]
fn a_slerped_joint_turns_at_constant_angular_velocity_between_two_keys() {
    // Walk keys 2 and 3 (0.14 s and 0.28 s): the right knee goes from 60 to 4 degrees.
    let (skeleton, clip) = shipped("walk");
    let knee = skeleton.find("r_knee").unwrap();
    let (t0, t1) = (clip.key_times()[1], clip.key_times()[2]);
    let (a, b) = (
        clip.key_pose(1)[knee].rotation,
        clip.key_pose(2)[knee].rotation,
    );
    let total = common::angle_between(a, b);
    assert!(
        (total.to_degrees() - 56.0).abs() < 1e-3,
        "the keys are 56 degrees apart"
    );
    let mut locals = vec![Transform::IDENTITY; skeleton.len()];
    for i in 0..=14 {
        let t = t0 + (t1 - t0) * i as f32 / 14.0;
        SamplingJob {
            clip: &clip,
            time: t,
            output: &mut locals,
        }
        .run()
        .unwrap();
        let turned = common::angle_between(a, locals[knee].rotation);
        let expected = total * ((t - t0) / (t1 - t0)) as f64;
        assert!(
            (turned - expected).abs() < 2e-6,
            "at {t} s the knee has turned {turned} rad, expected {expected}"
        );
    }
}

#[test]
fn steering_carries_on_from_where_the_agent_is() {
    let mut crowd = walk_and_run_crowd(10, 5);
    let t = 7.3;
    let before = crowd.placement(3, t).w_axis;
    let clip_time = crowd.agent_clip_time(3, t);
    let heading = crowd.agents()[3].heading + 1.0;
    let clip = crowd.agents()[3].player.clip;
    crowd.steer(3, t, heading, 1.4, clip);
    let after = crowd.placement(3, t).w_axis;
    assert!(
        (after - before).truncate().length() < 1e-3,
        "the agent jumped from {before} to {after}"
    );
    assert!(
        (crowd.agent_clip_time(3, t) - clip_time).abs() < 1e-4,
        "the clip time jumped"
    );
    // It walks on along the new heading at the new rate.
    let a = crowd.agents()[3];
    let later = crowd.placement(3, t + 0.5).w_axis;
    let speed = crowd.clips()[a.player.clip].ground_speed() * 1.4 * a.scale;
    let expected = Vec2::new(after.x, after.z) + a.direction() * speed * 0.5;
    assert!(
        (Vec2::new(later.x, later.z) - wrap_square(expected, crowd.ground_size())).length() < 1e-3
    );
    // Switching clips keeps the place and starts the new clip from its beginning.
    crowd.steer(3, t, heading, 1.0, 1 - clip);
    assert!((crowd.placement(3, t).w_axis - before).truncate().length() < 1e-3);
    assert!(crowd.agent_clip_time(3, t).abs() < 1e-3);
}

#[test]
fn a_clip_switch_crossfades_from_the_old_pose_to_the_new() {
    let mut crowd = walk_and_run_crowd(4, 9);
    let t = 3.0;
    let old_clip = crowd.agents()[2].player.clip;
    let before = crowd.animate(t);
    let a = crowd.agents()[2];
    crowd.steer(2, t, a.heading, a.player.rate, 1 - old_clip);
    let joints = crowd.skeleton().len();
    let at = |crowd: &Crowd, time: f32| crowd.animate(time)[2 * joints..3 * joints].to_vec();
    // At the switch the pose is the old clip's (placement unchanged), at the end of the fade the
    // new clip's, and in between neither.
    for (j, (m, was)) in at(&crowd, t)
        .iter()
        .zip(&before[2 * joints..3 * joints])
        .enumerate()
    {
        assert_mat_near(m, was, 2e-4);
        let _ = j;
    }
    let end = t + crowd::anim::crowd::CROSSFADE_SECONDS;
    let mut agents = crowd.agents().to_vec();
    agents[2].player.blend = None;
    let unblended = Crowd::new(
        crowd.skeleton().clone(),
        crowd.clips().to_vec(),
        agents,
        crowd.ground_size(),
    )
    .unwrap();
    for (m, want) in at(&crowd, end + 0.01)
        .iter()
        .zip(at(&unblended, end + 0.01))
    {
        assert_mat_near(m, &want, 0.0);
    }
    let mid = t + crowd::anim::crowd::CROSSFADE_SECONDS / 2.0;
    let (blended, plain) = (at(&crowd, mid), at(&unblended, mid));
    let differs = blended
        .iter()
        .zip(&plain)
        .any(|(a, b)| (*a - *b).abs().to_cols_array().iter().any(|v| *v > 1e-3));
    assert!(
        differs,
        "halfway through the fade the pose is still blended"
    );
    assert!(crowd
        .agent_blend(2, mid)
        .is_some_and(|(clip, _, w)| clip == old_clip && (w - 0.5).abs() < 1e-4));
}

mod blending {
    use crowd::anim::blending::{BlendError, BlendLayer, BlendingJob, BLEND_THRESHOLD};
    use crowd::anim::transform::Transform;
    use glam::{Quat, Vec3};

    fn pose(x: f32, angle: f32, s: f32) -> Vec<Transform> {
        vec![Transform {
            translation: Vec3::new(x, 1.0, 0.0),
            rotation: Quat::from_rotation_y(angle),
            scale: Vec3::splat(s),
        }]
    }

    fn blend(layers: &[BlendLayer], rest: &[Transform]) -> Result<Transform, BlendError> {
        let mut out = vec![Transform::IDENTITY; 1];
        BlendingJob {
            layers,
            rest,
            output: &mut out,
        }
        .run()?;
        Ok(out[0])
    }

    fn near(a: Transform, b: Transform) -> bool {
        a.translation.abs_diff_eq(b.translation, 1e-6)
            && a.scale.abs_diff_eq(b.scale, 1e-6)
            && a.rotation.dot(b.rotation).abs() > 1.0 - 1e-6
    }

    #[test]
    fn weights_give_the_weighted_mean_and_the_shortest_rotation() {
        let (a, b, c) = (
            pose(0.0, 0.0, 1.0),
            pose(2.0, 0.8, 2.0),
            pose(4.0, 1.6, 3.0),
        );
        let rest = pose(9.0, 0.0, 1.0);
        let layer = |pose, weight| BlendLayer { pose, weight };
        // Weights need not add up to 1: they are normalised.
        let t = blend(&[layer(&a, 1.0), layer(&b, 2.0), layer(&c, 1.0)], &rest).unwrap();
        assert!((t.translation.x - 2.0).abs() < 1e-6 && (t.scale.x - 2.0).abs() < 1e-6);
        let (axis, angle) = t.rotation.to_axis_angle();
        assert!(
            (angle - 0.8).abs() < 1e-3 && axis.y > 0.99,
            "{axis} {angle}"
        );
        // One layer alone is that layer.
        assert!(near(blend(&[layer(&b, 0.7)], &rest).unwrap(), b[0]));
        // A rotation given as -q blends the short way, as q would.
        let flipped = vec![Transform {
            rotation: -b[0].rotation,
            ..b[0]
        }];
        let one = blend(&[layer(&a, 1.0), layer(&b, 1.0)], &rest).unwrap();
        let other = blend(&[layer(&a, 1.0), layer(&flipped, 1.0)], &rest).unwrap();
        assert!(near(one, other), "{one:?} {other:?}");
    }

    #[test]
    fn too_little_weight_is_made_up_by_the_rest_pose() {
        let layer_pose = pose(2.0, 0.0, 1.0);
        let rest = pose(0.0, 0.0, 1.0);
        let none = blend(&[], &rest).unwrap();
        assert!(near(none, rest[0]));
        let light = blend(
            &[BlendLayer {
                pose: &layer_pose,
                weight: BLEND_THRESHOLD / 4.0,
            }],
            &rest,
        )
        .unwrap();
        // A quarter of the threshold's weight on the layer, the rest on the rest pose.
        assert!((light.translation.x - 0.5).abs() < 1e-5, "{light:?}");
    }

    #[test]
    fn bad_layers_are_refused() {
        let rest = pose(0.0, 0.0, 1.0);
        let p = pose(1.0, 0.0, 1.0);
        for weight in [-1.0, f32::NAN, f32::INFINITY] {
            let e = blend(&[BlendLayer { pose: &p, weight }], &rest).unwrap_err();
            assert!(matches!(e, BlendError::Weight { layer: 0, .. }), "{e}");
        }
        let mut out = vec![Transform::IDENTITY; 2];
        let e = BlendingJob {
            layers: &[BlendLayer {
                pose: &p,
                weight: 1.0,
            }],
            rest: &rest,
            output: &mut out,
        }
        .run()
        .unwrap_err();
        assert!(matches!(e, BlendError::Size(_)), "{e}");
    }
}

mod two_bone_ik {
    use crowd::anim::ik::TwoBoneIkJob;
    use crowd::anim::poses::model_poses;
    use crowd::asset;
    use glam::Vec3;

    #[test]
    fn the_ankle_reaches_the_target_and_the_bones_keep_their_lengths() {
        let (skeleton, clip) = asset::load_clip(&asset::clip_path("walk"), None).unwrap();
        let (hip, knee, ankle) = (
            skeleton.find("l_hip").unwrap(),
            skeleton.find("l_knee").unwrap(),
            skeleton.find("l_ankle").unwrap(),
        );
        for t in [0.0, 0.3, 0.7] {
            let pose = model_poses(&skeleton, &clip, &[t]).remove(0);
            let p = |m: &[glam::Mat4], j: usize| m[j].w_axis.truncate();
            let target = p(&pose, ankle) + Vec3::new(0.01, 0.03, 0.05);
            let mut world = pose.clone();
            assert!(TwoBoneIkJob {
                skeleton: &skeleton,
                start: hip,
                mid: knee,
                end: ankle,
                target,
                weight: 1.0,
                world: &mut world,
            }
            .run());
            assert!((p(&world, ankle) - target).length() < 1e-4, "t = {t}");
            assert!((p(&world, hip) - p(&pose, hip)).length() < 1e-6);
            for (a, b) in [(hip, knee), (knee, ankle)] {
                let before = (p(&pose, a) - p(&pose, b)).length();
                let after = (p(&world, a) - p(&world, b)).length();
                assert!((before - after).abs() < 1e-5);
            }
            // Joints off the chain stay where they were.
            let right = skeleton.find("r_ankle").unwrap();
            assert_eq!(world[right], pose[right]);
            // Half the weight goes part of the way.
            let mut half = pose.clone();
            TwoBoneIkJob {
                skeleton: &skeleton,
                start: hip,
                mid: knee,
                end: ankle,
                target,
                weight: 0.5,
                world: &mut half,
            }
            .run();
            let gone = (p(&half, ankle) - p(&pose, ankle)).length();
            assert!(
                gone > 0.01 && gone < (target - p(&pose, ankle)).length(),
                "{gone}"
            );
        }
    }

    #[test]
    fn a_chain_that_is_not_one_is_refused() {
        let (skeleton, clip) = asset::load_clip(&asset::clip_path("walk"), None).unwrap();
        let mut world = model_poses(&skeleton, &clip, &[0.0]).remove(0);
        let (hip, ankle) = (
            skeleton.find("l_hip").unwrap(),
            skeleton.find("l_ankle").unwrap(),
        );
        assert!(!TwoBoneIkJob {
            skeleton: &skeleton,
            start: hip,
            mid: ankle,
            end: hip,
            target: Vec3::ZERO,
            weight: 1.0,
            world: &mut world,
        }
        .run());
    }
}
