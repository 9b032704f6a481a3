//! Blending N weighted poses, in the manner of ozz-animation's BlendingJob: per joint, the
//! weighted mean of the layers' translations and scales, and the normalised weighted sum of
//! their rotations, each flipped into the hemisphere of the sum so far (the shortest way
//! between rotations). Where the layers' weights add up to less than [`BLEND_THRESHOLD`],
//! the rest pose makes up the difference, so that a blend of nothing is the rest pose.
//!
//! The compute shader does the same arithmetic in the same order (`blend_layers` in
//! shaders/animate.wgsl).

use crate::anim::sampling::JobError;
use crate::anim::transform::Transform;

/// Total layer weight below which the rest pose is blended in (ozz-animation's default).
pub const BLEND_THRESHOLD: f32 = 0.1;

/// One layer: a local pose of every joint, and its weight (finite, not negative).
#[derive(Debug, Clone, Copy)]
pub struct BlendLayer<'a> {
    pub pose: &'a [Transform],
    pub weight: f32,
}

/// Blends `layers` into `output`, one transform per joint.
pub struct BlendingJob<'a> {
    pub layers: &'a [BlendLayer<'a>],
    /// The rest pose, for blends whose weights add up to less than the threshold.
    pub rest: &'a [Transform],
    pub output: &'a mut [Transform],
}

/// Why a blend's inputs do not fit together.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BlendError {
    #[error(transparent)]
    Size(#[from] JobError),
    #[error("layer {layer} has weight {weight}; weights are finite and not negative")]
    Weight { layer: usize, weight: f32 },
}

impl BlendingJob<'_> {
    pub fn validate(&self) -> Result<(), BlendError> {
        let needed = self.output.len();
        for pose in self.layers.iter().map(|l| l.pose).chain([self.rest]) {
            if pose.len() < needed {
                return Err(JobError::InputSize {
                    needed,
                    got: pose.len(),
                }
                .into());
            }
        }
        match self
            .layers
            .iter()
            .position(|l| !(l.weight.is_finite() && l.weight >= 0.0))
        {
            Some(layer) => Err(BlendError::Weight {
                layer,
                weight: self.layers[layer].weight,
            }),
            None => Ok(()),
        }
    }

    pub fn run(self) -> Result<(), BlendError> {
        self.validate()?;
        for (j, out) in self.output.iter_mut().enumerate() {
            let layers = self.layers.iter().map(|l| (&l.pose[j], l.weight));
            *out = blend_joint(layers, &self.rest[j]);
        }
        Ok(())
    }
}

/// A weighted sum of transforms, rotations flipped into the hemisphere of the sum so far.
struct Sum {
    translation: glam::Vec3,
    rotation: glam::Quat,
    scale: glam::Vec3,
    weight: f32,
}

impl Sum {
    fn add(&mut self, t: &Transform, w: f32) {
        self.translation += t.translation * w;
        self.scale += t.scale * w;
        let q = if self.rotation.dot(t.rotation) < 0.0 {
            -t.rotation
        } else {
            t.rotation
        };
        self.rotation += q * w;
        self.weight += w;
    }
}

/// One joint of the blend: what [`BlendingJob`] writes for it, for one joint alone.
pub fn blend_joint<'a>(
    layers: impl Iterator<Item = (&'a Transform, f32)>,
    rest: &Transform,
) -> Transform {
    let mut sum = Sum {
        translation: glam::Vec3::ZERO,
        rotation: glam::Quat::from_xyzw(0.0, 0.0, 0.0, 0.0),
        scale: glam::Vec3::ZERO,
        weight: 0.0,
    };
    for (t, w) in layers {
        sum.add(t, w);
    }
    if sum.weight < BLEND_THRESHOLD {
        sum.add(rest, BLEND_THRESHOLD - sum.weight);
    }
    Transform {
        translation: sum.translation / sum.weight,
        rotation: sum.rotation.normalize(),
        scale: sum.scale / sum.weight,
    }
}
