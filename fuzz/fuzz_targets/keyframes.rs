//! Skeleton and clip XML: any bytes give a skeleton, a clip on the shipped humanoid, or an
//! error; never a panic.
#![no_main]

use std::path::Path;

use crowd::asset::keyframes::{self, KeyframeFile};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let file = Path::new("fuzz.xml");
    let humanoid = keyframes::parse_skeleton(crowd::asset::SHIPPED_FILES[0].1, file).unwrap();
    if let Ok(KeyframeFile::Clip(doc)) = keyframes::parse(text, file) {
        if let Ok(clip) = doc.build(&humanoid) {
            assert!(clip.poses().iter().all(|t| t.is_finite()));
        }
    }
});
