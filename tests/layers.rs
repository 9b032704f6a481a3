//! The layers stay apart: the CPU model (`src/anim`), the simulation (`src/sim`) and the file
//! formats (`src/asset`) name nothing of the Vulkan backend, the GPU passes or the window, so
//! they build, run and test without a GPU and the GPU side is checked against them.

use std::path::Path;

/// Words that would tie a CPU layer to the GPU or the window.
const GPU_WORDS: &[&str] = &[
    "crate::vk",
    "crate::render",
    "crate::viewer",
    "ash::",
    "use ash",
    "winit",
    "vk::",
];

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn cpu_layers_name_no_gpu_or_window_code() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut offences = Vec::new();
    let mut checked = 0;
    for layer in ["src/anim", "src/sim", "src/asset"] {
        let mut files = Vec::new();
        rust_files(&root.join(layer), &mut files);
        assert!(!files.is_empty(), "{layer} holds no Rust files");
        for file in files {
            checked += 1;
            let text = std::fs::read_to_string(&file).unwrap();
            for (n, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                if let Some(word) = GPU_WORDS.iter().find(|w| code.contains(*w)) {
                    offences.push(format!(
                        "{}:{}: names {word}: {}",
                        file.display(),
                        n + 1,
                        line.trim()
                    ));
                }
            }
        }
    }
    assert!(checked >= 20, "only {checked} files checked");
    assert!(offences.is_empty(), "{}", offences.join("\n"));
}
