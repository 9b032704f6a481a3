//! File formats. Each one only produces the plain model (`Skeleton`, `Clip`); nothing downstream
//! knows which format a clip came from.

mod dom;
pub mod keyframes;
