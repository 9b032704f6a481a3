//! What an export holds, whatever its format (`gltf_export`, `usd_export`): agents of one
//! skeleton drawn as boxes, the walls and the ground, and each frame's joint world matrices
//! turned into the local translations and rotations the formats animate.

use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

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

impl Ground {
    /// The ground's cells by colour: light cells' quads, then dark ones', as positions
    /// (normals all +Y) and indices.
    pub fn cells(&self) -> [(Vec<[f32; 3]>, Vec<u32>); 2] {
        let cells = (self.size / self.cell).ceil().max(1.0) as i32;
        let half = self.size / 2.0;
        let mut out = [(Vec::new(), Vec::new()), (Vec::new(), Vec::new())];
        for i in 0..cells {
            for k in 0..cells {
                let x0 = -half + i as f32 * self.cell;
                let z0 = -half + k as f32 * self.cell;
                let (x1, z1) = ((x0 + self.cell).min(half), (z0 + self.cell).min(half));
                let (positions, indices) = &mut out[((i + k) % 2) as usize];
                let base = positions.len() as u32;
                // Seen from above (+Y), counter-clockwise.
                positions.extend([[x0, 0.0, z0], [x0, 0.0, z1], [x1, 0.0, z1], [x1, 0.0, z0]]);
                indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
            }
        }
        out
    }
}

/// What an export holds: agents of one skeleton drawn as boxes, over `frames` frames at `fps`.
#[derive(Clone)]
pub struct ExportCrowd {
    pub name: String,
    pub skeleton: Skeleton,
    pub agents: usize,
    /// A skinned mesh every agent wears (with its texture), drawn instead of `boxes`.
    pub mesh: Option<SkinnedMesh>,
    pub boxes: Vec<JointBox>,
    pub walls: Vec<WorldBox>,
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

/// Bytes a joint's sample takes in a spool: translation and rotation, 7 floats.
const SPOOLED: usize = 28;

/// An export's local samples on disk, frame by frame as they come, until the writer reads
/// them back agent by agent: memory stays one frame whatever the run's length. It lies hidden
/// beside the output and goes with the export.
pub struct FrameSpool {
    path: PathBuf,
    output: PathBuf,
    writer: Option<BufWriter<File>>,
    reader: Option<BufReader<File>>,
    agents: usize,
    joints: usize,
    frames: usize,
}

impl FrameSpool {
    /// A spool for an export to `output` of `agents` agents of `joints` joints.
    pub fn create(output: &Path, agents: usize, joints: usize) -> Result<FrameSpool> {
        let path = super::output::temporary_beside(output, "spool")?;
        let file = File::create(&path)
            .map_err(|e| Error::in_file(output, format!("cannot create its spool file: {e}")))?;
        Ok(FrameSpool {
            path,
            output: output.to_path_buf(),
            writer: Some(BufWriter::new(file)),
            reader: None,
            agents,
            joints,
            frames: 0,
        })
    }

    fn error(&self, e: std::io::Error) -> Error {
        Error::in_file(&self.output, format!("cannot use its spool file: {e}"))
    }

    /// Appends a frame of local samples, agent-major.
    pub fn push(&mut self, frame: &[(Vec3, Quat)]) -> Result<()> {
        let writer = self.writer.as_mut().expect("pushed before it is read");
        let mut bytes = Vec::with_capacity(frame.len() * SPOOLED);
        for (t, r) in frame {
            bytes.extend_from_slice(bytemuck::cast_slice(&[t.x, t.y, t.z, r.x, r.y, r.z, r.w]));
        }
        if let Err(e) = writer.write_all(&bytes) {
            return Err(self.error(e));
        }
        self.frames += 1;
        Ok(())
    }

    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Agent `agent`'s samples at every frame, frame-major (frame, then joint), into `out`.
    pub fn agent(&mut self, agent: usize, out: &mut Vec<(Vec3, Quat)>) -> Result<()> {
        if let Some(writer) = self.writer.take() {
            writer
                .into_inner()
                .map_err(|e| self.error(e.into_error()))?;
            let file = File::open(&self.path).map_err(|e| self.error(e))?;
            self.reader = Some(BufReader::new(file));
        }
        let (agents, joints, frames) = (self.agents, self.joints, self.frames);
        let mut block = vec![0u8; joints * SPOOLED];
        out.clear();
        for f in 0..frames {
            let at = ((f * agents + agent) * joints * SPOOLED) as u64;
            let reader = self.reader.as_mut().expect("opened above");
            let read = reader
                .seek(SeekFrom::Start(at))
                .and_then(|_| reader.read_exact(&mut block));
            if let Err(e) = read {
                return Err(self.error(e));
            }
            let floats: &[f32] = bytemuck::cast_slice(&block);
            out.extend(floats.chunks_exact(7).map(|v| {
                (
                    Vec3::new(v[0], v[1], v[2]),
                    Quat::from_xyzw(v[3], v[4], v[5], v[6]),
                )
            }));
        }
        Ok(())
    }
}

impl Drop for FrameSpool {
    fn drop(&mut self) {
        self.writer.take();
        self.reader.take();
        let _ = std::fs::remove_file(&self.path);
    }
}
