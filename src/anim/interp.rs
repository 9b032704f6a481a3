//! Interpolation between keys: lerp, nlerp, slerp and step.
//!
//! This is the reference algorithm. `shaders/animate.wgsl` implements the same steps in the same
//! order (shortest-path flip, small-angle fallback, polynomial acos, sin weights, normalisation),
//! so the GPU can be held to a tight tolerance against it. glam's `Quat::slerp` has thresholds of
//! its own and is deliberately not used.

use glam::{Quat, Vec3, Vec4};

/// Above this dot product (an angle under about 0.16 degrees between the keys) slerp falls back
/// to nlerp: the two differ there by less than 1e-9 rad, while `sin(theta)` loses precision.
pub const SLERP_NLERP_DOT: f32 = 1.0 - 1e-6;

/// How a joint's rotation moves from one key to the next. Translations and scales always lerp,
/// except under `Step`, where every channel holds its key's value until the next key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Spherical linear interpolation: constant angular velocity along the shortest arc.
    #[default]
    Slerp,
    /// Normalised lerp: cheaper, same path, uneven speed for large angles.
    Nlerp,
    /// Hold the key's value until the next key.
    Step,
}

impl Interpolation {
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Slerp => "slerp",
            Interpolation::Nlerp => "nlerp",
            Interpolation::Step => "step",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "slerp" => Some(Interpolation::Slerp),
            "nlerp" => Some(Interpolation::Nlerp),
            "step" => Some(Interpolation::Step),
            _ => None,
        }
    }

    /// The code the GPU data layout stores for this mode.
    pub fn code(self) -> u32 {
        match self {
            Interpolation::Slerp => 0,
            Interpolation::Nlerp => 1,
            Interpolation::Step => 2,
        }
    }
}

/// `a + (b - a) * t`.
pub fn lerp(a: Vec3, b: Vec3, t: f32) -> Vec3 {
    a + (b - a) * t
}

/// `a` until `t` reaches 1, then `b`.
pub fn step<T: Copy>(a: T, b: T, t: f32) -> T {
    if t < 1.0 {
        a
    } else {
        b
    }
}

/// `b`, negated when that brings it nearer to `a`, and the dot product of the pair: the two
/// signs of a quaternion are the same rotation, and the nearer one gives the shorter arc.
fn shortest_path(a: Vec4, b: Vec4) -> (Vec4, f32) {
    let d = a.dot(b);
    if d < 0.0 {
        (-b, -d)
    } else {
        (b, d)
    }
}

/// Normalised linear interpolation along the shortest path.
pub fn nlerp(a: Quat, b: Quat, t: f32) -> Quat {
    let a = Vec4::from(a);
    let (b, _) = shortest_path(a, Vec4::from(b));
    Quat::from_vec4((a * (1.0 - t) + b * t).normalize())
}

/// Spherical linear interpolation along the shortest path, at constant angular velocity.
///
/// Keys closer than [`SLERP_NLERP_DOT`] fall back to [`nlerp`]. The result is normalised.
pub fn slerp(a: Quat, b: Quat, t: f32) -> Quat {
    let a = Vec4::from(a);
    let (b, d) = shortest_path(a, Vec4::from(b));
    if d > SLERP_NLERP_DOT {
        return Quat::from_vec4((a * (1.0 - t) + b * t).normalize());
    }
    let theta = acos_unit(d);
    let sin_theta = theta.sin();
    let wa = ((1.0 - t) * theta).sin() / sin_theta;
    let wb = (t * theta).sin() / sin_theta;
    Quat::from_vec4((a * wa + b * wb).normalize())
}

/// `acos(x)` for `x` in `[0, 1]`, Abramowitz and Stegun 4.4.46 (absolute error <= 2e-8).
///
/// Written out rather than calling `f32::acos` because the GPU's built-in acos is not accurate
/// enough on every driver (Mesa lavapipe is off by up to 6e-5 near 90 degrees); the shader uses
/// this same polynomial, so both sides agree to f32 rounding.
// The coefficients are kept as published; the shader has the same digits.
#[allow(clippy::excessive_precision)]
pub fn acos_unit(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    let p = -0.001_262_491_1;
    let p = p * x + 0.006_670_090_1;
    let p = p * x - 0.017_088_125_6;
    let p = p * x + 0.030_891_881_0;
    let p = p * x - 0.050_174_304_6;
    let p = p * x + 0.088_978_987_4;
    let p = p * x - 0.214_598_801_6;
    let p = p * x + 1.570_796_305_0;
    (1.0 - x).sqrt() * p
}

/// acos(x) for x in [-1, 1], from [`acos_unit`]: the same polynomial on the CPU and the GPU
/// (lavapipe's own acos is off by up to 6e-5).
pub fn acos_signed(x: f32) -> f32 {
    if x >= 0.0 {
        acos_unit(x)
    } else {
        std::f32::consts::PI - acos_unit(-x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn acos_polynomial_is_within_its_stated_error() {
        // 2e-8 from the polynomial, plus the f32 rounding of a result of up to pi/2 (an ulp
        // there is 1.2e-7) over eight multiply-adds.
        for i in 0..=10_000 {
            let x = i as f32 / 10_000.0;
            let err = (acos_unit(x) as f64 - (x as f64).acos()).abs();
            assert!(err < 3e-7, "acos({x}) off by {err}");
        }
    }
}
