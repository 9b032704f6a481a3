//! The CPU animation model: skeletons, clips, interpolation, the sampling and local-to-model
//! jobs, a crowd of agents playing clips along straight lines (`crowd`, with imported motion
//! made to loop in place by `locomotion`), the fast SIMD path and the comparison of matrix
//! sets. No Vulkan, window or GPU types:
//! this is the reference the GPU passes are checked against.

pub mod blending;
pub mod clip;
pub mod compare;
pub mod crowd;
pub mod fast;
pub mod gait;
pub mod ik;
pub mod interp;
pub mod locomotion;
pub mod matrix;
pub mod mesh_levels;
pub mod player;
pub mod poses;
pub mod sampling;
pub mod skeleton;
pub mod skinning;
pub mod transform;
