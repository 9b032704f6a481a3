//! glTF (.glb or .gltf bytes, buffers in the GLB chunk or data URIs): a skeleton and clip whose
//! poses are finite, or an error.
#![no_main]

use std::path::Path;

use crowd::asset::gltf;
use crowd::asset::import::ImportOptions;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok((skeleton, clip)) = gltf::parse(data, Path::new("fuzz.glb"), &ImportOptions::default()) {
        let poses = crowd::anim::poses::model_poses(&skeleton, &clip, &[0.0, clip.duration()]);
        assert!(poses.iter().flatten().all(|m| m.is_finite()));
    }
});
