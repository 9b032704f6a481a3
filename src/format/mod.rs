//! File formats. Each one only produces the plain model (`Skeleton`, `Clip`); nothing downstream
//! knows which format a clip came from.

mod bones;
pub mod bvh;
mod dom;
pub mod files;
pub mod gltf;
mod gltf_data;
pub mod import;
pub mod keyframes;
