//! The GPU passes over a crowd: the one GPU data layout, the animate compute pass (clips), the
//! walking crowd's passes (steer, step, pose), a scenario's simulation step (grid, ORCA,
//! positions, contacts, goals, bodies), the draw pass (bone boxes, obstacle walls, ground) and
//! the scene they draw.

pub mod animate;
pub mod boxes;
pub mod crowd_scene;
pub mod cull;
pub mod draw;
pub mod error;
pub mod impostor;
pub mod layout;
pub mod lod;
pub mod mesh;
pub mod motion;
pub mod poses;
pub mod scene;
pub mod shaders;
pub mod simulation;
pub mod targets;

pub use animate::{AnimatePass, Animation};
pub use draw::DrawPass;
pub use error::RenderError;
pub use motion::MotionPass;
