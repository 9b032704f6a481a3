//! Bone boxes for skeletons whose files carry none (glTF, BVH): a box from each joint to its
//! farthest child, as thick as a fifth of its length; joints with no child get a small cube.

use glam::{Quat, Vec3};

use crate::anim::skeleton::{BoneBox, Skeleton, SkeletonError};

/// Fills in the bone box of every joint that has none.
pub fn derive_bone_boxes(
    skeleton: &mut Skeleton,
    end_sites: &[Option<Vec3>],
) -> Result<(), SkeletonError> {
    let n = skeleton.len();
    // The farthest child offset of each joint (an End Site counts as a child).
    let mut reach: Vec<Option<Vec3>> = end_sites
        .iter()
        .copied()
        .chain(std::iter::repeat(None))
        .take(n)
        .collect();
    for j in 0..n {
        if let Some(p) = skeleton.joints()[j].parent {
            let offset = skeleton.joints()[j].rest.translation;
            if reach[p].is_none_or(|r| offset.length() > r.length()) {
                reach[p] = Some(offset);
            }
        }
    }
    let lengths: Vec<f32> = reach.iter().map(|r| r.map_or(0.0, Vec3::length)).collect();
    let typical = {
        let mut l: Vec<f32> = lengths.iter().copied().filter(|&l| l > 0.0).collect();
        l.sort_by(f32::total_cmp);
        l.get(l.len() / 2).copied().unwrap_or(0.1)
    };
    let bones: Vec<(usize, BoneBox)> = (0..n)
        .filter(|&j| skeleton.joints()[j].bone.is_none())
        .map(|j| {
            let bone = match reach[j] {
                Some(to) if lengths[j] > typical * 0.05 => {
                    let length = lengths[j];
                    BoneBox {
                        center: to / 2.0,
                        size: Vec3::new(length * 0.2, length, length * 0.2),
                        rotation: Quat::from_rotation_arc(Vec3::Y, to / length),
                    }
                }
                _ => BoneBox {
                    center: Vec3::ZERO,
                    size: Vec3::splat(typical * 0.25),
                    rotation: Quat::IDENTITY,
                },
            };
            (j, bone)
        })
        .collect();
    skeleton.set_bones(&bones)
}
