//! Two-bone IK, in the manner of ozz-animation's two-bone IK sample: the start and middle
//! joints of a chain (hip and knee) turn so that its end (the ankle) reaches a target, the
//! middle joint bending in the chain's own plane. It works on model- or world-space matrices
//! and moves every joint below the chain's start with it.

use glam::{Mat4, Quat, Vec3};

use crate::anim::interp::acos_signed;
use crate::anim::skeleton::Skeleton;

/// How far short of a straight (or folded) chain IK stops, in the skeleton's units (1 cm of a
/// human leg, a knee bent by a few degrees): nearer, the angles change faster than f32 can
/// hold the distance, and the CPU and the GPU part by more than their tolerance.
pub const REACH_MARGIN: f32 = 1e-2;

/// Reaches `target` with the end of `start` -> `mid` -> `end`. `run` says whether the inputs
/// fit together (see `validate`).
pub struct TwoBoneIkJob<'a> {
    pub skeleton: &'a Skeleton,
    pub start: usize,
    pub mid: usize,
    pub end: usize,
    pub target: Vec3,
    /// 0 leaves the pose as it is, 1 reaches the target; between, the rotations are scaled.
    pub weight: f32,
    /// The joints' matrices, changed in place.
    pub world: &'a mut [Mat4],
}

impl TwoBoneIkJob<'_> {
    /// Whether `end` hangs below `mid` below `start`.
    pub fn validate(&self) -> bool {
        let joints = self.skeleton.joints();
        self.world.len() >= joints.len()
            && self.end < joints.len()
            && joints[self.end].parent == Some(self.mid)
            && joints[self.mid].parent == Some(self.start)
            && self.target.is_finite()
            && (0.0..=1.0).contains(&self.weight)
    }

    pub fn run(mut self) -> bool {
        if !self.validate() {
            return false;
        }
        if self.weight <= 0.0 {
            return true;
        }
        let p = |j: usize| self.world[j].w_axis.truncate();
        let (a, b, c) = (p(self.start), p(self.mid), p(self.end));
        let (lab, lcb) = ((b - a).length(), (c - b).length());
        if lab < 1e-6 || lcb < 1e-6 {
            return true;
        }
        // The distance to reach, kept 1 mm short of the chain's full length and above its
        // folded length, where the angles change faster than the distance can be rounded.
        let lat = (self.target - a)
            .length()
            .clamp((lab - lcb).abs() + REACH_MARGIN, lab + lcb - REACH_MARGIN);
        // The angles the chain makes now, by atan2 of the sine and cosine, which stays exact for
        // a straight leg (acos loses half its digits there); the angles it should make, by the
        // law of cosines and the same polynomial acos as the compute shader, away from the
        // straight leg by the reach margin.
        let angle = |u: Vec3, v: Vec3| u.cross(v).length().atan2(u.dot(v));
        let (ac_ab_0, ba_bc_0) = (angle(c - a, b - a), angle(a - b, c - b));
        let cos = |x: f32| acos_signed(x.clamp(-1.0, 1.0));
        let ac_ab_1 = cos((lcb * lcb - lab * lab - lat * lat) / (-2.0 * lab * lat));
        let ba_bc_1 = cos((lat * lat - lab * lab - lcb * lcb) / (-2.0 * lab * lcb));
        // The plane the knee bends in: the chain's own, or, for a straight leg, the plane
        // through the start joint's forward (+Z) axis.
        let plane = (c - a).cross(b - a);
        let axis = if plane.length() > 1e-6 {
            plane.normalize()
        } else {
            let forward = self.world[self.start].z_axis.truncate();
            (c - a).cross(forward).normalize_or(Vec3::X)
        };
        let w = self.weight;
        let r0 = Quat::from_axis_angle(axis, (ac_ab_1 - ac_ab_0) * w);
        let r1 = Quat::from_axis_angle(axis, (ba_bc_1 - ba_bc_0) * w);
        // The knee bends about itself, then the whole chain turns about the hip, first in the
        // plane and then so that the end points at the target.
        self.rotate_below(self.mid, b, r1);
        self.rotate_below(self.start, a, r0);
        // The shortest turn from the end to the target (the half-way quaternion), scaled by
        // the weight by nlerp from no turn: no trigonometry, so that the compute shader agrees.
        let c1 = self.world[self.end].w_axis.truncate();
        let (from, to) = ((c1 - a).normalize(), (self.target - a).normalize());
        let arc = from.cross(to);
        let half = 1.0 + from.dot(to);
        if half > 1e-6 {
            let r2 = Quat::from_xyzw(arc.x, arc.y, arc.z, half).normalize();
            let r2 = (Quat::IDENTITY * (1.0 - w) + r2 * w).normalize();
            self.rotate_below(self.start, a, r2);
        }
        true
    }

    /// Turns joint `top` and every joint below it by `r` about `pivot`.
    fn rotate_below(&mut self, top: usize, pivot: Vec3, r: Quat) {
        let turn =
            Mat4::from_translation(pivot) * Mat4::from_quat(r) * Mat4::from_translation(-pivot);
        let joints = self.skeleton.joints();
        // Parents first: every joint below `top` comes after it.
        for j in top..joints.len() {
            if j == top || descends_from(joints, j, top) {
                self.world[j] = turn * self.world[j];
            }
        }
    }
}

fn descends_from(joints: &[crate::anim::skeleton::Joint], mut j: usize, ancestor: usize) -> bool {
    while let Some(p) = joints[j].parent {
        if p == ancestor {
            return true;
        }
        j = p;
    }
    false
}
