// WGSL to SPIR-V words with naga, shared by build.rs (the shipped shaders) and
// src/render/shaders.rs (the entry point written for each skeleton at run time), so both
// compile alike: parse, validate with every check, write SPIR-V 1.3. `shown` names the source
// in naga's messages, which give file:line:column.

pub fn wgsl_to_spirv(source: &str, shown: &str) -> Result<Vec<u32>, String> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| e.emit_to_string_with_path(source, shown))?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::IMMEDIATES,
    )
    .validate(&module)
    .map_err(|e| e.emit_to_string_with_path(source, shown))?;
    // Flags set explicitly: naga's default adds debug info in debug builds only, and debug and
    // release builds must run the same SPIR-V.
    let options = naga::back::spv::Options {
        lang_version: (1, 3),
        flags: naga::back::spv::WriterFlags::empty(),
        ..Default::default()
    };
    naga::back::spv::write_vec(&module, &info, &options, None)
        .map_err(|e| format!("{shown}: SPIR-V output failed: {e}"))
}
