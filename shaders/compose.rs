// How a pass's WGSL is put together before naga compiles it, shared by build.rs and
// tests/layout.rs (both `include!` this file): every `shaders/shared/*.wgsl` in name order,
// then each `shaders/include/NAME` that the pass names on a line `// include: NAME`, then the
// pass's own file. Returns the source and the files it was made of.

/// The combined source of `shaders/<pass>` (e.g. `animate.wgsl`) under `shaders_dir`.
pub fn compose_shader(
    shaders_dir: &std::path::Path,
    pass: &str,
) -> Result<(String, Vec<std::path::PathBuf>), String> {
    let read = |p: &std::path::Path| {
        std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))
    };
    let mut shared: Vec<std::path::PathBuf> = std::fs::read_dir(shaders_dir.join("shared"))
        .map_err(|e| format!("{}/shared: {e}", shaders_dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .collect();
    shared.sort();
    let own_path = shaders_dir.join(pass);
    let own = read(&own_path)?;
    let included: Vec<std::path::PathBuf> = own
        .lines()
        .filter_map(|l| l.trim().strip_prefix("// include:"))
        .map(|name| shaders_dir.join("include").join(name.trim()))
        .collect();
    let mut parts = Vec::new();
    for path in shared.iter().chain(&included) {
        parts.push(read(path)?);
    }
    parts.push(own);
    let mut files = shared;
    files.extend(included);
    files.push(own_path);
    Ok((parts.join("\n"), files))
}
