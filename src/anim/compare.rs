//! Comparing GPU world matrices with the CPU reference, under the project's numerical policy:
//! per matrix element, rotation part <= 2e-6 and translation <= 2e-6 x (1 + |position|).

use glam::Mat4;

pub const ROTATION_TOLERANCE: f32 = 2e-6;
pub const TRANSLATION_TOLERANCE: f32 = 2e-6;

/// The largest differences found between two sets of matrices.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Comparison {
    pub matrices: usize,
    /// Largest absolute difference of an element of the upper 3x3.
    pub max_rotation_error: f32,
    /// Largest absolute difference of a translation element.
    pub max_translation_error: f32,
    /// Largest translation difference divided by `1 + |position|`: the figure the tolerance
    /// applies to.
    pub max_translation_ratio: f32,
    /// Index of the matrix with the worst error relative to its tolerance.
    pub worst: usize,
}

impl Comparison {
    pub fn within_tolerance(&self) -> bool {
        self.max_rotation_error <= ROTATION_TOLERANCE
            && self.max_translation_ratio <= TRANSLATION_TOLERANCE
    }

    /// Folds another comparison (for example of the next frame) into this one.
    pub fn merge(&mut self, other: &Comparison) {
        let badness = |c: &Comparison| {
            (c.max_rotation_error / ROTATION_TOLERANCE)
                .max(c.max_translation_ratio / TRANSLATION_TOLERANCE)
        };
        if badness(other) > badness(self) {
            self.worst = self.matrices + other.worst;
        }
        self.matrices += other.matrices;
        self.max_rotation_error = self.max_rotation_error.max(other.max_rotation_error);
        self.max_translation_error = self.max_translation_error.max(other.max_translation_error);
        self.max_translation_ratio = self.max_translation_ratio.max(other.max_translation_ratio);
    }
}

/// Compares `gpu` against the `reference`, matrix by matrix.
pub fn compare(reference: &[Mat4], gpu: &[Mat4]) -> Comparison {
    assert_eq!(reference.len(), gpu.len(), "compare sets of the same size");
    let mut c = Comparison {
        matrices: reference.len(),
        ..Comparison::default()
    };
    let mut worst = 0.0f32;
    for (i, (r, g)) in reference.iter().zip(gpu).enumerate() {
        let (r, g) = (r.to_cols_array(), g.to_cols_array());
        let rotation = (0..3)
            .flat_map(|col| (0..3).map(move |row| col * 4 + row))
            .map(|k| (r[k] - g[k]).abs())
            .fold(0.0f32, f32::max);
        let translation = (12..15).map(|k| (r[k] - g[k]).abs()).fold(0.0f32, f32::max);
        let position = glam::Vec3::new(r[12], r[13], r[14]).length();
        let ratio = translation / (1.0 + position);
        let both_finite = r.iter().chain(&g).all(|v| v.is_finite());
        let (rotation, ratio) = if both_finite {
            (rotation, ratio)
        } else {
            (f32::INFINITY, f32::INFINITY)
        };
        c.max_rotation_error = c.max_rotation_error.max(rotation);
        c.max_translation_error = c.max_translation_error.max(if both_finite {
            translation
        } else {
            f32::INFINITY
        });
        c.max_translation_ratio = c.max_translation_ratio.max(ratio);
        let badness = (rotation / ROTATION_TOLERANCE).max(ratio / TRANSLATION_TOLERANCE);
        if badness > worst {
            worst = badness;
            c.worst = i;
        }
    }
    c
}
