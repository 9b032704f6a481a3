//! Making imported motion (mocap, glTF) usable by a crowd, whose agents carry their own
//! locomotion: the clip loops in place, faces +Z, and says how fast it travels.

use glam::{Quat, Vec2, Vec3};

use crate::anim::clip::{Clip, MAX_GROUND_SPEED};
use crate::anim::poses::model_poses;
use crate::anim::skeleton::Skeleton;

/// Below this the root is taken not to travel, in metres.
const TRAVEL_THRESHOLD: f32 = 0.01;
/// Below this the feet are taken to stand still, in m/s.
const STILL_SPEED: f32 = 0.05;

/// Loops the clip in place and sets its ground speed, from the root's travel when the root
/// moves over the clip (the travel is then taken out of it at a constant rate), or else from
/// the speed at which the planted foot moves backwards (motion captured on a treadmill, or
/// animated in place). The root starts over the origin, and the direction of travel is turned
/// to +Z, the way agents face. A clip that would travel faster than any runner is refused:
/// its units are wrong.
pub fn make_in_place(clip: &mut Clip, skeleton: &Skeleton) -> Result<(), String> {
    clip.set_looping(clip.key_count() >= 2)
        .expect("a loop of two keys or more");
    let times = clip.key_times();
    let (t0, span) = (times[0], clip.duration() - times[0]);
    if span <= 0.0 {
        return Ok(());
    }
    let root = |clip: &Clip, k: usize| clip.key_pose(k)[0].translation;
    let start = root(clip, 0);
    let travel = root(clip, clip.key_count() - 1) - start;
    let travel = Vec2::new(travel.x, travel.z);
    let (forward, speed, drift) = if travel.length() >= TRAVEL_THRESHOLD {
        (travel.normalize(), travel.length() / span, true)
    } else {
        match planted_foot_velocity(clip, skeleton) {
            Some(v) if v.length() >= STILL_SPEED => (-v.normalize(), v.length(), false),
            _ => (Vec2::Y, 0.0, false),
        }
    };
    if !speed.is_finite() || speed > MAX_GROUND_SPEED {
        return Err(format!(
            "the clip travels at {speed} units per second, faster than the {MAX_GROUND_SPEED} m/s crowd allows; pass --scale with the metres per file unit"
        ));
    }
    let turn = Quat::from_rotation_y(-forward.x.atan2(forward.y));
    clip.map_root(|t, root| {
        let mut p = root.translation - Vec3::new(start.x, 0.0, start.z);
        p = turn * p;
        if drift {
            p.z -= speed * (t - t0);
        }
        root.translation = p;
        root.rotation = (turn * root.rotation).normalize();
    });
    clip.set_ground_speed(speed).map_err(|e| e.to_string())?;
    Ok(())
}

/// Mean ground velocity (x, z) of the lowest joint while it moves against the body's travel:
/// the planted foot. A first pass over all samples gives the direction of travel; the second
/// leaves out a swing foot brushing the ground.
fn planted_foot_velocity(clip: &Clip, skeleton: &Skeleton) -> Option<Vec2> {
    let samples = 240;
    let t0 = clip.key_times()[0];
    let dt = (clip.duration() - t0) / samples as f32;
    let times: Vec<f32> = (0..=samples).map(|i| t0 + i as f32 * dt).collect();
    let frames = model_poses(skeleton, clip, &times);
    let lowest: Vec<usize> = frames
        .iter()
        .map(|f| {
            (0..f.len())
                .min_by(|&a, &b| f[a].w_axis.y.total_cmp(&f[b].w_axis.y))
                .unwrap_or(0)
        })
        .collect();
    let steps: Vec<Vec2> = (0..samples)
        .map(|i| {
            let j = lowest[i];
            let (a, b) = (frames[i][j].w_axis, frames[i + 1][j].w_axis);
            Vec2::new(b.x - a.x, b.z - a.z) / dt
        })
        .collect();
    let overall: Vec2 = steps.iter().sum::<Vec2>() / samples as f32;
    if overall.length() < 1e-6 {
        return None;
    }
    let backwards: Vec<Vec2> = steps.into_iter().filter(|v| v.dot(overall) > 0.0).collect();
    (!backwards.is_empty()).then(|| backwards.iter().sum::<Vec2>() / backwards.len() as f32)
}
