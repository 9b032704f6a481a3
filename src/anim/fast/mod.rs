//! The fast CPU path: the same sampling, interpolation and forward kinematics as the reference,
//! laid out for the CPU, in the manner of ozz-animation's SoA runtime.
//!
//! - Key data is prepared once per key interval and joint: both end rotations (the second on
//!   the first one's hemisphere), both translations, the angle between the rotations and the
//!   inverse of its sine. A frame then needs two sines per joint, not an arc cosine and three.
//! - Agents go eight at a time through every step as arrays of eight lanes, which the compiler
//!   turns into 8-wide SIMD (AVX2 with FMA, chosen at run time; SSE2 otherwise). Each lane's
//!   record is one 64-byte line, brought into lanes by a transpose.
//! - Threads take groups of 64 agents (rayon).
//!
//! Like the reference it is stateless: each frame finds every agent's key interval afresh, so a
//! random time costs what time moving forward does. It differs from the reference by rounding:
//! a polynomial sine (error <= 6e-8 on [0, pi/2]), fused multiply-adds and the order of
//! operations, well inside the GPU tolerance (a test holds it to that).
//!
//! One file of about 640 lines: the lane math stays beside the loop it is inlined into, so
//! that what the compiler vectorises can be read in one place; the AVX2 intrinsics are in
//! `simd.rs`.

use rayon::prelude::*;

use crate::anim::crowd::Crowd;
use crate::anim::interp::{acos_unit, Interpolation, SLERP_NLERP_DOT};
use crate::anim::matrix::JointMatrix;
use crate::error::Error;

mod simd;

pub use simd::Avx2Fma;

const LANES: usize = 8;
type Lanes = [f32; LANES];
/// Groups of eight agents per rayon task (64 agents).
const TASK_GROUPS: usize = 8;

/// Marks in a segment's angle for joints that do not slerp.
const LINEAR_WEIGHTS: f32 = -1.0;
const STEP_WEIGHTS: f32 = -2.0;

/// One joint over one key interval, in one 64-byte line:
/// `[a.xyzw, b.xyzw, ta.xyz, tb.xyz, theta, 1 / sin(theta)]`, with `b` on `a`'s hemisphere and
/// `theta` < 0 marking nlerp (linear weights) or step.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct Segment([f32; 16]);

/// Scales at both ends of a segment, kept apart since most clips never scale:
/// `[sa.xyz, sb.xyz, 0, ...]`.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(32))]
struct ScaleSegment([f32; 8]);

/// A joint's scale over every key of every clip.
#[derive(Debug, Clone, Copy, PartialEq)]
enum JointScale {
    One,
    /// The same in every key (a lerp between equal values is that value, exactly).
    Constant([f32; 3]),
    Animated,
}

/// A joint's scale in one group's lanes.
#[derive(Clone, Copy)]
enum ScaleLanes<'a> {
    One,
    Constant([f32; 3]),
    /// Both ends of the segment in each lane: `[sa.xyz, sb.xyz, ...]`.
    Lerp(&'a [Lanes; 8]),
}

#[derive(Debug, Clone, Copy)]
struct ClipInfo {
    first_key: u32,
    key_count: u32,
    /// Index of the clip's first segment; segment `k` of joint `j` is at
    /// `(first_segment + k) * joints + j`.
    first_segment: u32,
    looping: bool,
    duration: f32,
}

/// A crowd repacked for the fast path. Build it once; `animate` any time.
pub struct FastCrowd {
    joints: usize,
    parents: Vec<i32>,
    clips: Vec<ClipInfo>,
    key_times: Vec<f32>,
    segments: Vec<Segment>,
    /// How each joint is scaled; scale segments exist only when some joint's scale changes.
    joint_scale: Vec<JointScale>,
    scale_segments: Vec<ScaleSegment>,
    agents: AgentLanes,
    ground_size: f32,
    /// AVX2 and FMA, when this CPU has them.
    simd: Option<Avx2Fma>,
}

/// Agent parameters as arrays, padded to whole groups of eight; derived values are the
/// reference's own expressions, computed once.
#[derive(Default)]
struct AgentLanes {
    count: usize,
    clip: Vec<u32>,
    rate: Vec<f32>,
    time_offset: Vec<f32>,
    start_x: Vec<f32>,
    start_z: Vec<f32>,
    dir_x: Vec<f32>,
    dir_z: Vec<f32>,
    speed: Vec<f32>,
    /// Rotation-and-scale part of the placement: rows (r00, r02), (r20, r22); r11 = scale.
    r00: Vec<f32>,
    r02: Vec<f32>,
    r20: Vec<f32>,
    r22: Vec<f32>,
    scale: Vec<f32>,
}

impl FastCrowd {
    /// Repacks a crowd. Crossfades between clips are the reference's and the GPU's alone so
    /// far: a crowd with an agent in one is refused.
    pub fn new(crowd: &Crowd) -> Result<FastCrowd, Error> {
        if let Some(i) = crowd.agents().iter().position(|a| a.player.blend.is_some()) {
            return Err(Error::Invalid(format!(
                "the fast CPU path does not crossfade clips yet, and agent {i} crossfades"
            )));
        }
        let joints = crowd.skeleton().len();
        let joint_scale: Vec<JointScale> = (0..joints)
            .map(|j| {
                let mut all = crowd
                    .clips()
                    .iter()
                    .flat_map(|c| (0..c.key_count()).map(move |k| c.key_pose(k)[j].scale));
                let first = all.next().unwrap_or(glam::Vec3::ONE);
                match (all.all(|s| s == first), first == glam::Vec3::ONE) {
                    (true, true) => JointScale::One,
                    (true, false) => JointScale::Constant(first.to_array()),
                    (false, _) => JointScale::Animated,
                }
            })
            .collect();
        let scales = joint_scale.contains(&JointScale::Animated);
        let mut clips = Vec::new();
        let mut key_times = Vec::new();
        let mut segments = Vec::new();
        let mut scale_segments = Vec::new();
        for clip in crowd.clips() {
            clips.push(ClipInfo {
                first_key: key_times.len() as u32,
                key_count: clip.key_count() as u32,
                first_segment: (segments.len() / joints.max(1)) as u32,
                looping: clip.looping(),
                duration: clip.duration(),
            });
            key_times.extend_from_slice(clip.key_times());
            // A clip of one key gets one segment from that key to itself.
            let intervals = (clip.key_count() - 1).max(1);
            for k in 0..intervals {
                let next = (k + 1).min(clip.key_count() - 1);
                for (j, (a, b)) in clip.key_pose(k).iter().zip(clip.key_pose(next)).enumerate() {
                    segments.push(segment(a, b, clip.interpolation()[j]));
                    if scales {
                        let (sa, sb) = (a.scale, b.scale);
                        scale_segments
                            .push(ScaleSegment([sa.x, sa.y, sa.z, sb.x, sb.y, sb.z, 0.0, 0.0]));
                    }
                }
            }
        }
        let mut a = AgentLanes {
            count: crowd.agents().len(),
            ..AgentLanes::default()
        };
        let padded = crowd.agents().len().div_ceil(LANES) * LANES;
        for i in 0..padded {
            // Padding lanes repeat agent 0 and are never written out.
            let agent = crowd.agents()[if i < crowd.agents().len() { i } else { 0 }];
            let clip = &crowd.clips()[agent.player.clip];
            // The placement rotation as Transform::to_mat4 computes it from the quaternion.
            let q = agent.rotation();
            let (yy, wy) = (q.y * (q.y + q.y), q.w * (q.y + q.y));
            let s = agent.scale;
            let dir = agent.direction();
            a.clip.push(agent.player.clip as u32);
            a.rate.push(agent.player.rate);
            a.time_offset.push(agent.player.phase * clip.duration());
            a.start_x.push(agent.start.x);
            a.start_z.push(agent.start.y);
            a.dir_x.push(dir.x);
            a.dir_z.push(dir.y);
            a.speed
                .push(clip.ground_speed() * agent.player.rate * agent.scale);
            a.r00.push((1.0 - yy) * s);
            a.r02.push(wy * s);
            a.r20.push(-wy * s);
            a.r22.push((1.0 - yy) * s);
            a.scale.push(s);
        }
        Ok(FastCrowd {
            joints,
            parents: crowd.skeleton().parent_indices(),
            clips,
            key_times,
            segments,
            joint_scale,
            scale_segments,
            agents: a,
            ground_size: crowd.ground_size(),
            simd: Avx2Fma::detect(),
        })
    }

    pub fn agent_count(&self) -> usize {
        self.agents.count
    }

    pub fn joint_count(&self) -> usize {
        self.joints
    }

    /// World matrices of every joint of every agent at time `t`, agent-major, on this thread.
    pub fn animate(&self, t: f32, out: &mut [JointMatrix]) {
        let per_group = LANES * self.joints;
        assert!(
            out.len() >= self.agents.count * self.joints,
            "output holds every joint of every agent"
        );
        let mut scratch = Scratch::new(self.joints);
        for (g, chunk) in out[..self.agents.count * self.joints]
            .chunks_mut(per_group)
            .enumerate()
        {
            self.animate_group_dispatch(t, g, chunk, &mut scratch);
        }
    }

    /// The same as [`FastCrowd::animate`], spread over rayon's threads.
    pub fn animate_parallel(&self, t: f32, out: &mut [JointMatrix]) {
        let per_group = LANES * self.joints;
        assert!(
            out.len() >= self.agents.count * self.joints,
            "output holds every joint of every agent"
        );
        out[..self.agents.count * self.joints]
            .par_chunks_mut(per_group * TASK_GROUPS)
            .enumerate()
            .for_each_init(
                || Scratch::new(self.joints),
                |scratch, (task, chunk)| {
                    for (g, group) in chunk.chunks_mut(per_group).enumerate() {
                        self.animate_group_dispatch(t, task * TASK_GROUPS + g, group, scratch);
                    }
                },
            );
    }

    fn animate_group_dispatch(
        &self,
        t: f32,
        group: usize,
        out: &mut [JointMatrix],
        scratch: &mut Scratch,
    ) {
        match self.simd {
            #[cfg(target_arch = "x86_64")]
            Some(token) => {
                // SAFETY: the token proves that this CPU runs AVX2 and FMA, the features the
                // function is compiled for.
                unsafe { self.animate_group_avx2(t, group, out, scratch, token) }
            }
            _ => self.animate_group::<false>(t, group, out, scratch, None),
        }
    }

    /// # Safety
    /// The CPU must run AVX2 and FMA (which `token` proves).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn animate_group_avx2(
        &self,
        t: f32,
        group: usize,
        out: &mut [JointMatrix],
        scratch: &mut Scratch,
        token: Avx2Fma,
    ) {
        self.animate_group::<true>(t, group, out, scratch, Some(token));
    }

    /// Eight agents (fewer in the last group) through sampling and forward kinematics. `FMA`
    /// fuses multiply-adds (code compiled for it); `simd` transposes with AVX2 where the CPU
    /// has it.
    #[inline(always)]
    fn animate_group<const FMA: bool>(
        &self,
        t: f32,
        group: usize,
        out: &mut [JointMatrix],
        scratch: &mut Scratch,
        simd: Option<Avx2Fma>,
    ) {
        let a = &self.agents;
        let base = group * LANES;
        let lanes_out = out.len() / self.joints;
        let lane = |v: &Vec<f32>| -> Lanes {
            v[base..base + LANES]
                .try_into()
                .expect("padded to whole groups")
        };

        // Clip-local time, key interval (as a segment) and position in it, per lane.
        let (rate, offset) = (lane(&a.rate), lane(&a.time_offset));
        let mut segment = [0usize; LANES];
        let mut alpha: Lanes = [0.0; LANES];
        for l in 0..LANES {
            let clip = &self.clips[a.clip[base + l] as usize];
            let mut time = t * rate[l] + offset[l];
            if clip.looping {
                time -= floor(time / clip.duration) * clip.duration;
            }
            let keys = &self.key_times
                [clip.first_key as usize..(clip.first_key + clip.key_count) as usize];
            let at_or_before = keys.partition_point(|&k| k <= time);
            // Before the first key: the first segment's start; after the last: the last one's end.
            let (k, al) = if at_or_before == 0 || keys.len() == 1 {
                (0, 0.0)
            } else if at_or_before == keys.len() {
                (keys.len() - 2, 1.0)
            } else {
                let f = at_or_before - 1;
                (f, (time - keys[f]) / (keys[f + 1] - keys[f]))
            };
            segment[l] = (clip.first_segment as usize + k) * self.joints;
            alpha[l] = al;
        }

        // Placement of each lane, wrapped around the ground.
        let (sx, sz, dx, dz, sp) = (
            lane(&a.start_x),
            lane(&a.start_z),
            lane(&a.dir_x),
            lane(&a.dir_z),
            lane(&a.speed),
        );
        let size = self.ground_size;
        let half = size / 2.0;
        let mut px: Lanes = [0.0; LANES];
        let mut pz: Lanes = [0.0; LANES];
        for l in 0..LANES {
            let d = sp[l] * t;
            let (x, z) = (sx[l] + dx[l] * d + half, sz[l] + dz[l] * d + half);
            px[l] = x - floor(x / size) * size - half;
            pz[l] = z - floor(z / size) * size - half;
        }
        let placement = Affine {
            m: [
                [lane(&a.r00), [0.0; LANES], lane(&a.r02), px],
                [[0.0; LANES], lane(&a.scale), [0.0; LANES], [0.0; LANES]],
                [lane(&a.r20), [0.0; LANES], lane(&a.r22), pz],
            ],
        };

        for j in 0..self.joints {
            let seg = self.gather(&segment, j, simd);
            let animated;
            let scale = match self.joint_scale[j] {
                JointScale::One => ScaleLanes::One,
                JointScale::Constant(s) => ScaleLanes::Constant(s),
                JointScale::Animated => {
                    animated = self.gather_scales(&segment, j, simd);
                    ScaleLanes::Lerp(&animated)
                }
            };
            let local = local_matrix::<FMA>(&seg, scale, &alpha);
            let world = match self.parents[j] {
                p if p < 0 => placement.mul::<FMA>(&local),
                p => scratch.world[p as usize].mul::<FMA>(&local),
            };
            scatter(&world, out, j, self.joints, lanes_out, simd);
            scratch.world[j] = world;
        }
    }

    /// The sixteen components of joint `j`'s segment in each lane (segment `index[l] + j`).
    #[inline(always)]
    fn gather(&self, index: &[usize; LANES], j: usize, simd: Option<Avx2Fma>) -> [Lanes; 16] {
        into_lanes(
            std::array::from_fn(|l| &self.segments[index[l] + j].0),
            simd,
        )
    }

    /// Scales at both ends of joint `j`'s segment in each lane: `[sa.xyz, sb.xyz, ...]`.
    #[inline(always)]
    fn gather_scales(&self, index: &[usize; LANES], j: usize, simd: Option<Avx2Fma>) -> [Lanes; 8] {
        into_lanes(
            std::array::from_fn(|l| &self.scale_segments[index[l] + j].0),
            simd,
        )
    }
}

/// Eight lanes' records of `N` floats (N a multiple of 4) as `N` vectors of eight lanes.
#[inline(always)]
fn into_lanes<const N: usize>(rows: [&[f32; N]; LANES], simd: Option<Avx2Fma>) -> [Lanes; N] {
    let mut out = [[0.0f32; LANES]; N];
    #[cfg(target_arch = "x86_64")]
    if let Some(token) = simd {
        for group in 0..N / 4 {
            simd::transpose4(token, &rows, group, &mut out);
        }
        return out;
    }
    let _ = simd;
    for (l, row) in rows.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            out[c][l] = *v;
        }
    }
    out
}

/// The segment of one joint from key pose `a` to `b`.
fn segment(
    a: &crate::anim::transform::Transform,
    b: &crate::anim::transform::Transform,
    mode: Interpolation,
) -> Segment {
    let (qa, mut qb) = (glam::Vec4::from(a.rotation), glam::Vec4::from(b.rotation));
    let mut d = qa.dot(qb);
    if d < 0.0 {
        qb = -qb;
        d = -d;
    }
    let (theta, inv_sin) = match mode {
        Interpolation::Step => (STEP_WEIGHTS, 0.0),
        Interpolation::Nlerp => (LINEAR_WEIGHTS, 0.0),
        Interpolation::Slerp if d > SLERP_NLERP_DOT => (LINEAR_WEIGHTS, 0.0),
        Interpolation::Slerp => {
            let theta = acos_unit(d);
            (theta, 1.0 / sin_quadrant(theta))
        }
    };
    let (ta, tb) = (a.translation, b.translation);
    Segment([
        qa.x, qa.y, qa.z, qa.w, qb.x, qb.y, qb.z, qb.w, ta.x, ta.y, ta.z, tb.x, tb.y, tb.z, theta,
        inv_sin,
    ])
}

/// World matrices of one group's joints, kept for their children.
struct Scratch {
    world: Vec<Affine>,
}

impl Scratch {
    fn new(joints: usize) -> Scratch {
        Scratch {
            world: vec![
                Affine {
                    m: [[[0.0; LANES]; 4]; 3]
                };
                joints
            ],
        }
    }
}

/// Eight 3x4 affine matrices (the bottom row is 0 0 0 1): `m[row][col][lane]`.
#[derive(Clone, Copy)]
struct Affine {
    m: [[Lanes; 4]; 3],
}

/// `a * b + c`, fused where the code is compiled for FMA (elsewhere `mul_add` is a library call).
#[inline(always)]
fn mad<const FMA: bool>(a: f32, b: f32, c: f32) -> f32 {
    if FMA {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

impl Affine {
    #[inline(always)]
    fn mul<const FMA: bool>(&self, b: &Affine) -> Affine {
        let mut out = Affine {
            m: [[[0.0; LANES]; 4]; 3],
        };
        for r in 0..3 {
            for c in 0..4 {
                for l in 0..LANES {
                    let start = if c == 3 { self.m[r][3][l] } else { 0.0 };
                    let v = mad::<FMA>(self.m[r][0][l], b.m[0][c][l], start);
                    let v = mad::<FMA>(self.m[r][1][l], b.m[1][c][l], v);
                    out.m[r][c][l] = mad::<FMA>(self.m[r][2][l], b.m[2][c][l], v);
                }
            }
        }
        out
    }
}

/// `floor` from a truncation, so that it vectorises without SSE4.1.
#[inline(always)]
fn floor(x: f32) -> f32 {
    let t = x as i32 as f32;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// sin(x) for x in [0, pi/2]: Taylor to x^11, error <= 6e-8 there.
#[inline(always)]
fn sin_quadrant(x: f32) -> f32 {
    sin_quadrant_with::<false>(x)
}

#[inline(always)]
fn sin_quadrant_with<const FMA: bool>(x: f32) -> f32 {
    let x2 = x * x;
    let p = mad::<FMA>(-x2, 1.0 / 39_916_800.0, 1.0 / 362_880.0);
    let p = mad::<FMA>(x2, p, -1.0 / 5_040.0);
    let p = mad::<FMA>(x2, p, 1.0 / 120.0);
    let p = mad::<FMA>(x2, p, -1.0 / 6.0);
    x * mad::<FMA>(x2, p, 1.0)
}

/// The local matrices of one joint in eight lanes: the rotation weighted by slerp's sines (or
/// linearly, for nlerp and step), then normalised; translation and scale by lerp (step under
/// step); then `T * R * S`.
#[inline(always)]
fn local_matrix<const FMA: bool>(seg: &[Lanes; 16], scale: ScaleLanes, alpha: &Lanes) -> Affine {
    let mut q = [[0.0f32; LANES]; 4];
    let mut tr = [[0.0f32; LANES]; 3];
    let mut sc = [[1.0f32; LANES]; 3];
    let mut ts: Lanes = [0.0; LANES];
    for l in 0..LANES {
        let theta = seg[14][l];
        let step = theta < -1.5;
        let t = if step {
            if alpha[l] < 1.0 {
                0.0
            } else {
                1.0
            }
        } else {
            alpha[l]
        };
        // Both weightings are computed and one is picked, which keeps the lanes in step.
        let slerp_a = sin_quadrant_with::<FMA>((1.0 - t) * theta) * seg[15][l];
        let slerp_b = sin_quadrant_with::<FMA>(t * theta) * seg[15][l];
        let (wa, wb) = if theta >= 0.0 {
            (slerp_a, slerp_b)
        } else {
            (1.0 - t, t)
        };
        let mut len2 = 0.0;
        for c in 0..4 {
            let v = mad::<FMA>(seg[c][l], wa, seg[4 + c][l] * wb);
            q[c][l] = v;
            len2 = mad::<FMA>(v, v, len2);
        }
        let inv = 1.0 / len2.sqrt();
        for c in &mut q {
            c[l] *= inv;
        }
        for c in 0..3 {
            tr[c][l] = mad::<FMA>(seg[11 + c][l] - seg[8 + c][l], t, seg[8 + c][l]);
        }
        ts[l] = t;
    }
    // Outside the loop above, so that it stays free of per-lane conditions.
    match scale {
        ScaleLanes::One => {}
        ScaleLanes::Constant(s) => {
            for c in 0..3 {
                sc[c] = [s[c]; LANES];
            }
        }
        ScaleLanes::Lerp(s) => {
            for c in 0..3 {
                for l in 0..LANES {
                    sc[c][l] = mad::<FMA>(s[3 + c][l] - s[c][l], ts[l], s[c][l]);
                }
            }
        }
    }
    let mut m = Affine {
        m: [[[0.0; LANES]; 4]; 3],
    };
    for l in 0..LANES {
        let (x, y, z, w) = (q[0][l], q[1][l], q[2][l], q[3][l]);
        let (x2, y2, z2) = (x + x, y + y, z + z);
        let (xx, xy, xz) = (x * x2, x * y2, x * z2);
        let (yy, yz, zz) = (y * y2, y * z2, z * z2);
        let (wx, wy, wz) = (w * x2, w * y2, w * z2);
        let (sx, sy, sz) = (sc[0][l], sc[1][l], sc[2][l]);
        m.m[0][0][l] = (1.0 - (yy + zz)) * sx;
        m.m[1][0][l] = (xy + wz) * sx;
        m.m[2][0][l] = (xz - wy) * sx;
        m.m[0][1][l] = (xy - wz) * sy;
        m.m[1][1][l] = (1.0 - (xx + zz)) * sy;
        m.m[2][1][l] = (yz + wx) * sy;
        m.m[0][2][l] = (xz + wy) * sz;
        m.m[1][2][l] = (yz - wx) * sz;
        m.m[2][2][l] = (1.0 - (xx + yy)) * sz;
        m.m[0][3][l] = tr[0][l];
        m.m[1][3][l] = tr[1][l];
        m.m[2][3][l] = tr[2][l];
    }
    m
}

/// Writes joint `j` of the group's lanes into their agents' output, as three rows each.
#[inline(always)]
fn scatter(
    world: &Affine,
    out: &mut [JointMatrix],
    j: usize,
    joints: usize,
    lanes: usize,
    simd: Option<Avx2Fma>,
) {
    #[cfg(target_arch = "x86_64")]
    if let (Some(token), LANES) = (simd, lanes) {
        simd::scatter_rows(token, world, out, j, joints);
        return;
    }
    let _ = simd;
    for l in 0..lanes {
        out[l * joints + j] = JointMatrix {
            rows: std::array::from_fn(|r| std::array::from_fn(|c| world.m[r][c][l])),
        };
    }
}
