//! Gait XML (naming the shipped clips): a gait whose blends all weigh 1, or an error.
#![no_main]

use std::path::Path;

use crowd::asset::gait;
use crowd::asset::import::ImportOptions;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new(crowd::asset::SHIPPED_GAIT);
    if let Ok(set) = gait::parse(text, path, &ImportOptions::default()) {
        for k in 0..=10 {
            let blend = set.gait.blend_at(set.gait.max_speed() * k as f32 / 10.0);
            let total: f32 = blend.layers.iter().flatten().map(|l| l.weight).sum();
            assert!((total - 1.0).abs() < 1e-4);
        }
    }
});
