//! glTF skinned meshes and their textures: a mesh with finite positions, finite inverse bind
//! matrices and weights that sum to 1, or an error.
#![no_main]

use std::path::Path;

use crowd::asset::import::ImportOptions;
use crowd::asset::{gltf, mesh};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = Path::new("fuzz.glb");
    if let Ok(texture) = mesh::decode_image(data) {
        assert_eq!(texture.rgba.len(), 4 * (texture.width * texture.height) as usize);
    }
    let Ok((skeleton, _)) = gltf::parse(data, path, &ImportOptions::default()) else {
        return;
    };
    if let Ok(mesh) = mesh::parse(data, path, &skeleton) {
        assert!(mesh.positions.iter().all(|p| p.is_finite()));
        assert!(mesh.inverse_bind.iter().all(|m| m.is_finite()));
        for w in &mesh.weights {
            assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-4);
        }
    }
});
