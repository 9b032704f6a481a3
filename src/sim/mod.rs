//! How the crowd moves: bodies whose gait follows a desired velocity (`motion`, `walkers`),
//! and scenarios, where agents with goals avoid each other and the `obstacles` (`scenario`,
//! with `orca`, the `neighbors` grid and the obstacles' `edge_grid`; pedestrians slow for the
//! `density` ahead), measured as experiments measure crowds (`measure`).

pub mod density;
pub mod edge_grid;
pub mod measure;
pub mod motion;
pub mod neighbors;
pub mod obstacles;
pub mod orca;
pub mod scenario;
pub mod walkers;
