//! What an export holds, whatever its format (`gltf_export`, `usd_export`): agents of one
//! skeleton drawn as boxes, the walls and the ground, and each frame's joint world matrices
//! turned into the local translations and rotations the formats animate.

use std::path::Path;

use glam::{Mat4, Quat, Vec3};

use crate::anim::skeleton::Skeleton;
use crate::anim::skinning::SkinnedMesh;
use crate::error::{Error, Result};

/// A box fixed to one joint of every agent: `rotation * (size * corner) + center` in the
/// joint's frame, for corners of the unit cube about the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointBox {
    pub joint: usize,
    pub center: Vec3,
    pub size: Vec3,
    pub rotation: Quat,
    pub color: [f32; 4],
}

/// A box standing in the world (an obstacle's wall): turned `yaw` radians about +Y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldBox {
    pub center: Vec3,
    pub size: Vec3,
    pub yaw: f32,
    pub color: [f32; 4],
}

/// The two-colour ground: a square of side `size` about the origin in cells of `cell`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ground {
    pub size: f32,
    pub cell: f32,
    pub light: [f32; 4],
    pub dark: [f32; 4],
}

/// What an export holds: agents of one skeleton drawn as boxes, over `frames` frames at `fps`.
pub struct ExportCrowd<'a> {
    pub name: &'a str,
    pub skeleton: &'a Skeleton,
    pub agents: usize,
    /// A skinned mesh every agent wears (with its texture), drawn instead of `boxes`.
    pub mesh: Option<&'a SkinnedMesh>,
    pub boxes: &'a [JointBox],
    pub walls: &'a [WorldBox],
    pub ground: Option<Ground>,
    pub frames: usize,
    pub fps: f32,
}

/// A colour as crowd draws it (the display's sRGB values, written straight to an 8-bit
/// target) in the linear values glTF's base colours and USD's display colours hold, so that
/// a reader's renderer shows the same colour.
pub fn linear(color: [f32; 4]) -> [f32; 4] {
    let channel = |c: f32| {
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    [
        channel(color[0]),
        channel(color[1]),
        channel(color[2]),
        color[3],
    ]
}

/// How far a joint's scale may drift from its first frame's: the exports keep each joint's
/// scale fixed, and a drift beyond this would break their 1e-4 promise.
const SCALE_TOLERANCE: f32 = 1e-4;

/// Turns each frame's world matrices into every joint's local translation and rotation (its
/// scale fixed by the first frame), rotations kept on the hemisphere of the previous frame's
/// so that every reader's slerp between them takes the short way.
pub struct Locals {
    agents: usize,
    parents: Vec<Option<usize>>,
    /// Each joint's scale in the first frame, agent-major.
    scales: Vec<Vec3>,
    last_rotation: Vec<Quat>,
    frames: usize,
}

impl Locals {
    /// From the first frame (`first`: every agent's joint world matrices, agent-major) of an
    /// export to `path`, which errors name.
    pub fn new(path: &Path, skeleton: &Skeleton, agents: usize, first: &[Mat4]) -> Result<Locals> {
        let parents: Vec<Option<usize>> = skeleton.joints().iter().map(|j| j.parent).collect();
        check_frame(path, first, agents, parents.len())?;
        let scales = first_scales(first, &parents, agents);
        Ok(Locals {
            agents,
            last_rotation: vec![Quat::IDENTITY; scales.len()],
            parents,
            scales,
            frames: 0,
        })
    }

    /// Each joint's fixed scale, agent-major.
    pub fn scales(&self) -> &[Vec3] {
        &self.scales
    }

    /// The next frame's local translations and rotations, agent-major, into `out`.
    pub fn push(&mut self, path: &Path, world: &[Mat4], out: &mut Vec<(Vec3, Quat)>) -> Result<()> {
        let joints = self.parents.len();
        check_frame(path, world, self.agents, joints)?;
        for agent in 0..self.agents {
            let body = &world[agent * joints..(agent + 1) * joints];
            for (j, parent) in self.parents.iter().enumerate() {
                let local = match parent {
                    Some(p) => body[*p].inverse() * body[j],
                    None => body[j],
                };
                let (scale, rotation, translation) = local.to_scale_rotation_translation();
                let k = agent * joints + j;
                let fixed = self.scales[k];
                if (scale - fixed).abs().max_element()
                    > SCALE_TOLERANCE * fixed.abs().max_element().max(1.0)
                {
                    return Err(Error::in_file(
                        path,
                        format!(
                            "agent {agent}, joint {j}: its scale changes from {fixed} to {scale} at frame {}; exports keep each joint's scale fixed",
                            self.frames
                        ),
                    ));
                }
                let mut rotation = rotation.normalize();
                if rotation.dot(self.last_rotation[k]) < 0.0 {
                    rotation = -rotation;
                }
                self.last_rotation[k] = rotation;
                out.push((translation, rotation));
            }
        }
        self.frames += 1;
        Ok(())
    }
}

pub fn check_frame(path: &Path, world: &[Mat4], agents: usize, joints: usize) -> Result<()> {
    if world.len() != agents * joints {
        return Err(Error::in_file(
            path,
            format!(
                "a frame of {} matrices for {agents} agents of {joints} joints",
                world.len()
            ),
        ));
    }
    if let Some(k) = world.iter().position(|m| !m.is_finite()) {
        return Err(Error::in_file(
            path,
            format!(
                "agent {}, joint {}: its matrix is not finite",
                k / joints,
                k % joints
            ),
        ));
    }
    Ok(())
}

fn first_scales(first: &[Mat4], parents: &[Option<usize>], agents: usize) -> Vec<Vec3> {
    let joints = parents.len();
    (0..agents * joints)
        .map(|k| {
            let (agent, j) = (k / joints, k % joints);
            let body = &first[agent * joints..(agent + 1) * joints];
            let local = match parents[j] {
                Some(p) => body[p].inverse() * body[j],
                None => body[j],
            };
            let scale = local.to_scale_rotation_translation().0;
            // A joint that does not scale reads 1 within rounding: keep it 1 exactly.
            Vec3::select(
                (scale - Vec3::ONE).abs().cmplt(Vec3::splat(1e-5)),
                Vec3::ONE,
                scale,
            )
        })
        .collect()
}
