//! Compiles every `shaders/*.wgsl` to SPIR-V with naga, as shaders/compose.rs puts it
//! together (the shared functions, the files it includes, the pass's own file); parse,
//! validate, write (shaders/spirv.rs, which the run time's compiler shares). A shader error fails the build with naga's message at file:line:column of
//! the combined source.

use std::path::Path;

include!("shaders/compose.rs");
include!("shaders/spirv.rs");

fn main() {
    let out_dir = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    println!("cargo:rerun-if-changed=shaders");
    let mut shaders: Vec<_> = std::fs::read_dir("shaders")
        .expect("shaders/ exists")
        .map(|e| e.expect("readable shaders/").path())
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .collect();
    shaders.sort();
    for path in shaders {
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        let (source, files) = compose_shader(Path::new("shaders"), &file).unwrap_or_else(|e| {
            panic!("{e}");
        });
        for f in &files {
            println!("cargo:rerun-if-changed={}", f.display());
        }
        let shown = format!("shaders/shared + includes + {}", path.display());
        let words = wgsl_to_spirv(&source, &shown).unwrap_or_else(|message| {
            eprintln!("{message}");
            panic!("shader {} does not compile (message above)", path.display());
        });
        let name = path.file_stem().unwrap().to_string_lossy();
        // The animate pass is finished at run time, for each skeleton (src/render/shaders.rs).
        if name == "animate" {
            std::fs::write(Path::new(&out_dir).join("animate.composed.wgsl"), &source)
                .expect("write the composed WGSL to OUT_DIR");
        }
        let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        std::fs::write(Path::new(&out_dir).join(format!("{name}.spv")), bytes)
            .expect("write SPIR-V to OUT_DIR");
    }
}
