//! The fast CPU path matches the reference within the GPU tolerance, on the shipped clips and on
//! real motion, at random times, on one thread and on all.

mod common;

use crowd::anim::compare::compare;
use crowd::anim::crowd::{Crowd, CrowdConfig};
use crowd::anim::fast::FastCrowd;
use crowd::anim::matrix::JointMatrix;
use crowd::asset::{self, SHIPPED_CLIPS};

fn check(crowd: &Crowd, times: &[f32], what: &str) {
    let fast = FastCrowd::new(crowd).unwrap();
    let n = crowd.agents().len() * crowd.skeleton().len();
    // Poisoned, so that a matrix the fast path forgets to write cannot pass.
    let mut one = vec![
        JointMatrix {
            rows: [[f32::NAN; 4]; 3]
        };
        n
    ];
    let mut all = one.clone();
    for &t in times {
        fast.animate(t, &mut one);
        fast.animate_parallel(t, &mut all);
        assert!(
            one == all,
            "{what}: one thread and all threads differ at t = {t}"
        );
        let got: Vec<glam::Mat4> = one.iter().map(JointMatrix::to_mat4).collect();
        let c = compare(&crowd.animate(t), &got);
        assert!(c.within_tolerance(), "{what} at t = {t}: {c:?}");
    }
}

#[test]
fn fast_path_matches_the_reference_on_the_shipped_clips() {
    let (skeleton, clips) = asset::load_clips(SHIPPED_CLIPS).unwrap();
    // 1003 agents: the last group of eight is partly filled.
    let crowd = Crowd::generate(skeleton, clips, &CrowdConfig::new(1003, 21)).unwrap();
    check(
        &crowd,
        &[0.0, 0.016, 0.5, 1.37, 12.9, 345.6],
        "shipped clips",
    );
}

#[test]
fn fast_path_matches_the_reference_on_real_motion() {
    for file in [
        "tests/data/gltf/CesiumMan.glb",
        "tests/data/bvh/cmu_cgspeed/02_01.bvh",
    ] {
        let (skeleton, clips) =
            asset::load_clips(&[common::repo_path(file).to_string_lossy()]).unwrap();
        let crowd = Crowd::generate(skeleton, clips, &CrowdConfig::new(200, 4)).unwrap();
        check(&crowd, &[0.0, 0.33, 1.9, 7.25], file);
    }
}

#[test]
fn fast_path_handles_nlerp_and_step_joints() {
    let (skeleton, mut clips) = asset::load_clips(&["walk", "greet"]).unwrap();
    for j in 0..clips[0].joint_count() {
        let mode = [
            crowd::anim::interp::Interpolation::Slerp,
            crowd::anim::interp::Interpolation::Nlerp,
            crowd::anim::interp::Interpolation::Step,
        ][j % 3];
        clips[0].set_interpolation(j, mode);
    }
    let crowd = Crowd::generate(skeleton, clips, &CrowdConfig::new(77, 8)).unwrap();
    check(&crowd, &[0.1, 0.28, 0.9, 3.3], "mixed modes");
}

#[test]
fn fast_path_refuses_crossfading_agents() {
    let (skeleton, clips) = asset::load_clips(&["walk", "run"]).unwrap();
    let mut crowd = Crowd::generate(skeleton, clips, &CrowdConfig::new(10, 1)).unwrap();
    let a = crowd.agents()[4];
    crowd.steer(4, 1.0, a.heading, a.player.rate, 1 - a.player.clip);
    let err = FastCrowd::new(&crowd)
        .err()
        .expect("a crossfade is refused, not ignored");
    assert!(err.to_string().contains("agent 4"), "{err}");
}
