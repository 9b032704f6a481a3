//! The layers stay apart: the CPU model (`src/anim`), the simulation (`src/sim`) and the file
//! formats (`src/asset`) name nothing of the Vulkan backend, the GPU passes or the window, so
//! they build, run and test without a GPU and the GPU side is checked against them. And they
//! build on each other in one order, `anim` < `sim` < `asset`: the model knows no simulation
//! and no file format, the simulation no file format.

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

/// Each CPU layer and the layers above it, which it must not name.
const LAYER_ORDER: &[(&str, &[&str])] = &[
    ("anim", &["sim", "asset"]),
    ("sim", &["asset"]),
    ("asset", &[]),
];

/// The `crate::` (or, in a doc link, `crowd::`) paths a line of code names.
fn named_layers(code: &str) -> impl Iterator<Item = &str> + '_ {
    ["crate::", "crowd::"].into_iter().flat_map(move |prefix| {
        code.match_indices(prefix).map(move |(at, _)| {
            let rest = &code[at + prefix.len()..];
            let end = rest
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .unwrap_or(rest.len());
            &rest[..end]
        })
    })
}

#[test]
fn cpu_layers_build_on_each_other_in_order() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut offences = Vec::new();
    for (layer, above) in LAYER_ORDER {
        let mut files = Vec::new();
        rust_files(&root.join("src").join(layer), &mut files);
        assert!(!files.is_empty(), "src/{layer} holds no Rust files");
        for file in files {
            let text = std::fs::read_to_string(&file).unwrap();
            for (n, line) in text.lines().enumerate() {
                // Doc comments count: a link to a layer above is a dependency in prose.
                let code = line
                    .trim_start()
                    .trim_start_matches("//!")
                    .trim_start_matches("///");
                if let Some(named) = named_layers(code).find(|named| above.contains(named)) {
                    offences.push(format!(
                        "{}:{}: {layer} names {named}, a layer above it: {}",
                        file.display(),
                        n + 1,
                        line.trim()
                    ));
                }
            }
        }
    }
    assert!(offences.is_empty(), "{}", offences.join("\n"));
}

#[test]
fn the_layer_check_sees_a_path_to_a_layer_above() {
    assert_eq!(
        named_layers("use crate::sim::scenario::{A, B}; crowd::asset::load").collect::<Vec<_>>(),
        ["sim", "asset"]
    );
    assert_eq!(named_layers("let crate_size = 3;").count(), 0);
}
