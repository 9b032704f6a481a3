//! Properties of the reference interpolation functions.

mod common;

use common::angle_between;
use crowd::anim::interp::{lerp, nlerp, slerp, step, SLERP_NLERP_DOT};
use glam::{Quat, Vec3};

fn rotations() -> Vec<(Quat, Quat)> {
    let a = Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.4);
    vec![
        (Quat::IDENTITY, Quat::from_rotation_x(1.0)),
        (
            a,
            Quat::from_axis_angle(Vec3::new(-1.0, 0.5, 0.2).normalize(), 2.5),
        ),
        (Quat::from_rotation_y(-0.3), Quat::from_rotation_z(1.5)),
        (a, a * Quat::from_rotation_x(3.0)),
    ]
}

#[test]
fn slerp_hits_both_endpoints() {
    for (a, b) in rotations() {
        assert!(angle_between(slerp(a, b, 0.0), a) < 1e-6);
        assert!(angle_between(slerp(a, b, 1.0), b) < 1e-6);
    }
}

#[test]
fn slerp_stays_unit_length() {
    for (a, b) in rotations() {
        for i in 0..=100 {
            let q = slerp(a, b, i as f32 / 100.0);
            assert!((q.length() - 1.0).abs() < 1e-6, "length {}", q.length());
        }
    }
}

#[test]
fn slerp_has_constant_angular_velocity() {
    for (a, b) in rotations() {
        let total = angle_between(a, b);
        for i in 0..=20 {
            let t = i as f64 / 20.0;
            let q = slerp(a, b, t as f32);
            let from_a = angle_between(a, q);
            assert!(
                (from_a - t * total).abs() < 2e-6,
                "at t={t}: {from_a} rad from the start, expected {}",
                t * total
            );
        }
    }
}

#[test]
fn nlerp_does_not_have_constant_angular_velocity() {
    // The control for the test above: the same measurement tells nlerp apart.
    let (a, b) = (Quat::IDENTITY, Quat::from_rotation_x(2.5));
    let q = nlerp(a, b, 0.25);
    assert!((angle_between(a, q) - 0.25 * 2.5).abs() > 0.05);
}

#[test]
fn slerp_takes_the_shortest_path() {
    let a = Quat::from_rotation_y(0.2);
    let b = Quat::from_rotation_y(1.0);
    let far = -b; // the same rotation, other hemisphere
    for t in [0.25f32, 0.5, 0.75] {
        let near = slerp(a, b, t);
        let via_far = slerp(a, far, t);
        assert!(angle_between(near, via_far) < 1e-6);
        assert!((angle_between(a, via_far) - t as f64 * 0.8).abs() < 1e-6);
    }
}

#[test]
fn slerp_of_identical_keys_is_that_key() {
    let a = Quat::from_axis_angle(Vec3::new(0.3, -0.4, 0.5).normalize(), 1.1);
    for t in [0.0f32, 0.3, 1.0] {
        let q = slerp(a, a, t);
        assert!(q.is_finite());
        assert!(angle_between(q, a) < 1e-6);
    }
}

#[test]
fn slerp_of_antipodal_keys_is_that_rotation() {
    // q and -q are the same rotation: no motion, and no NaN from a zero sine.
    let a = Quat::from_rotation_z(0.7);
    for t in [0.0f32, 0.5, 1.0] {
        let q = slerp(a, -a, t);
        assert!(q.is_finite());
        assert!(angle_between(q, a) < 1e-6);
    }
}

#[test]
fn slerp_of_nearly_identical_keys_is_finite_and_between() {
    for angle in [1e-7f32, 1e-5, 1e-3, 2e-3] {
        let a = Quat::from_rotation_x(0.5);
        let b = a * Quat::from_rotation_x(angle);
        let below_threshold = a.dot(b) > SLERP_NLERP_DOT;
        let q = slerp(a, b, 0.5);
        assert!(q.is_finite() && (q.length() - 1.0).abs() < 1e-6);
        let err = (angle_between(a, q) - 0.5 * angle_between(a, b)).abs();
        assert!(
            err < 1e-6,
            "angle {angle} (nlerp fallback: {below_threshold}): off by {err}"
        );
    }
}

#[test]
fn lerp_and_step() {
    let (a, b) = (Vec3::new(0.0, 1.0, 2.0), Vec3::new(2.0, 3.0, -2.0));
    assert_eq!(lerp(a, b, 0.0), a);
    assert_eq!(lerp(a, b, 1.0), b);
    assert_eq!(lerp(a, b, 0.25), Vec3::new(0.5, 1.5, 1.0));
    assert_eq!(step(a, b, 0.0), a);
    assert_eq!(step(a, b, 0.999), a);
    assert_eq!(step(a, b, 1.0), b);
}
