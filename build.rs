//! Compiles every `shaders/*.wgsl` to SPIR-V with naga: the shared functions of
//! `shaders/shared/*.wgsl` first, then the pass's own file; parse, validate, write. A shader
//! error fails the build with naga's message at file:line:column of the combined source.

use std::path::Path;

fn main() {
    let out_dir = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    println!("cargo:rerun-if-changed=shaders");
    let shared = shared_source();
    let mut shaders: Vec<_> = std::fs::read_dir("shaders")
        .expect("shaders/ exists")
        .map(|e| e.expect("readable shaders/").path())
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .collect();
    shaders.sort();
    for path in shaders {
        println!("cargo:rerun-if-changed={}", path.display());
        let words = compile(&path, &shared).unwrap_or_else(|message| {
            eprintln!("{message}");
            panic!("shader {} does not compile (message above)", path.display());
        });
        let name = path.file_stem().unwrap().to_string_lossy();
        let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        std::fs::write(Path::new(&out_dir).join(format!("{name}.spv")), bytes)
            .expect("write SPIR-V to OUT_DIR");
    }
}

/// `shaders/shared/*.wgsl`, in name order, as one text.
fn shared_source() -> String {
    let mut files: Vec<_> = std::fs::read_dir("shaders/shared")
        .expect("shaders/shared/ exists")
        .map(|e| e.expect("readable shaders/shared/").path())
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|p| {
            println!("cargo:rerun-if-changed={}", p.display());
            std::fs::read_to_string(p).expect("readable shared shader")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn compile(path: &Path, shared: &str) -> Result<Vec<u32>, String> {
    let own = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let source = format!("{shared}\n{own}");
    let shown = format!("shaders/shared + {}", path.display());
    let module = naga::front::wgsl::parse_str(&source)
        .map_err(|e| e.emit_to_string_with_path(&source, &shown))?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::IMMEDIATES,
    )
    .validate(&module)
    .map_err(|e| e.emit_to_string_with_path(&source, &shown))?;
    // Flags set explicitly: naga's default adds debug info in debug builds only, and debug and
    // release builds must run the same SPIR-V.
    let options = naga::back::spv::Options {
        lang_version: (1, 3),
        flags: naga::back::spv::WriterFlags::empty(),
        ..Default::default()
    };
    naga::back::spv::write_vec(&module, &info, &options, None)
        .map_err(|e| format!("{}: SPIR-V output failed: {e}", path.display()))
}
