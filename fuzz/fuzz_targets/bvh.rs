//! BVH motion capture: any text gives a skeleton and clip whose poses are finite, or an error.
#![no_main]

use std::path::Path;

use crowd::asset::bvh;
use crowd::asset::import::ImportOptions;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok((skeleton, clip)) = bvh::parse(text, Path::new("fuzz.bvh"), &ImportOptions::default()) {
        let poses = crowd::anim::poses::model_poses(&skeleton, &clip, &[0.0, clip.duration()]);
        assert!(poses.iter().flatten().all(|m| m.is_finite()));
    }
});
