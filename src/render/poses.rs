//! The GPU's model-space poses of one character, for `crowd poses --backend gpu`.

use glam::{Mat4, Vec2};

use super::AnimatePass;
use super::RenderError;
use crate::anim::clip::Clip;
use crate::anim::crowd::{Agent, Crowd, Player};
use crate::anim::skeleton::Skeleton;
use crate::vk::GpuContext;

/// The same matrices as [`model_poses`], computed by the GPU compute pass: one agent at the
/// origin with no locomotion, playing the clip from its start at rate 1.
pub fn gpu_model_poses(
    ctx: &GpuContext,
    skeleton: &Skeleton,
    clip: &Clip,
    times: &[f32],
) -> Result<Vec<Vec<Mat4>>, RenderError> {
    let mut in_place = clip.clone();
    in_place
        .set_ground_speed(0.0)
        .expect("0 m/s is a ground speed");
    let agent = Agent {
        player: Player {
            clip: 0,
            phase: 0.0,
            rate: 1.0,
            blend: None,
        },
        start: Vec2::ZERO,
        heading: 0.0,
        scale: 1.0,
    };
    let crowd = Crowd::new(skeleton.clone(), vec![in_place], vec![agent], 1.0)
        .expect("one agent at rate 1 playing the clip is a crowd");
    let pass = AnimatePass::new(ctx, &crowd, true)?;
    times
        .iter()
        .map(|&t| {
            pass.dispatch(ctx, t, true)?;
            Ok(pass.world_matrices())
        })
        .collect()
}
