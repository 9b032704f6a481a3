//! The crowd: agents made from a seed, and how they move (today's stateless straight-line
//! locomotion, and imported motion made to loop in place).

pub mod crowd;
pub mod locomotion;
pub mod motion;
pub mod neighbors;
pub mod orca;
pub mod scenario;
pub mod walkers;
