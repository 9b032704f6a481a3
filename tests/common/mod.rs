//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use glam::{Mat4, Quat};

/// A fresh folder under the system's temporary folder, unique to this test process and name.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("crowd-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create a temporary folder");
    dir
}

/// Angle in radians between two rotations (0 for `q` and `-q`), in f64 from the relative
/// rotation's vector and scalar parts: accurate for small angles, where `acos(dot)` is not.
pub fn angle_between(a: Quat, b: Quat) -> f64 {
    let r = a.as_dquat().conjugate() * b.as_dquat();
    2.0 * r.xyz().length().atan2(r.w.abs())
}

/// Largest deviation of a matrix's upper 3x3 from orthonormal (with scale 1).
pub fn orthonormal_error(m: &Mat4) -> f32 {
    let r = glam::Mat3::from_mat4(*m);
    let should_be_identity = r.transpose() * r;
    (should_be_identity - glam::Mat3::IDENTITY)
        .to_cols_array()
        .iter()
        .fold(0.0f32, |a, v| a.max(v.abs()))
}

pub fn repo_path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// What a run of the `crowd` binary gave.
pub struct Outcome {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

/// Runs `crowd` in `dir` and checks what every run must do, whatever its input: finish within
/// `limit`, end by exiting rather than by a signal, and never panic.
pub fn run_crowd_within(
    dir: &std::path::Path,
    args: &[&str],
    limit: std::time::Duration,
) -> Outcome {
    use std::io::Read;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_crowd"))
        .args(args)
        .current_dir(dir)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start crowd");
    // Read both pipes while waiting, so that a child with much to say never blocks on them.
    let drain = |mut pipe: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut text = String::new();
            let _ = pipe.read_to_string(&mut text);
            text
        })
    };
    let stdout = drain(Box::new(child.stdout.take().unwrap()));
    let stderr = drain(Box::new(child.stderr.take().unwrap()));
    let started = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for crowd") {
            break status;
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            panic!("crowd {args:?} ran longer than {limit:?}");
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    };
    let stdout = stdout.join().unwrap();
    let stderr = stderr.join().unwrap();
    let code = status
        .code()
        .unwrap_or_else(|| panic!("crowd {args:?} was killed by a signal: {status}\n{stderr}"));
    assert!(
        code != 101 && !stderr.contains("panicked"),
        "crowd {args:?} panicked:\n{stderr}"
    );
    Outcome {
        code,
        stdout,
        stderr,
    }
}

/// [`run_crowd_within`] with a limit of 30 s.
pub fn run_crowd(dir: &std::path::Path, args: &[&str]) -> Outcome {
    run_crowd_within(dir, args, std::time::Duration::from_secs(30))
}

/// Runs a GPU test: `body` gets a context on the test device (`CROWD_DEVICE`, else the first
/// real GPU, else lavapipe) with validation and synchronization validation on. When the body
/// returns, and also when it panics, the context closes and its validation errors are counted;
/// any error fails the test. No device is a failure too, never a silent skip.
pub fn gpu_test(body: impl FnOnce(&crowd::vk::GpuContext)) {
    use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
    let options = crowd::vk::GpuOptions {
        validation: true,
        device: std::env::var("CROWD_DEVICE").ok(),
        pipeline_cache: crowd::vk::pipeline_cache::default_folder(),
    };
    let ctx = crowd::vk::GpuContext::new(&options)
        .unwrap_or_else(|e| panic!("GPU tests need a Vulkan device: {e}"));
    eprintln!("GPU test on {} (validation on)", ctx.device_name());
    // The body's objects are dropped inside it, before the context closes.
    let outcome = catch_unwind(AssertUnwindSafe(|| body(&ctx)));
    let errors = ctx.close();
    match outcome {
        Err(panic) => {
            if errors > 0 {
                eprintln!("{errors} Vulkan validation errors too (printed above)");
            }
            resume_unwind(panic)
        }
        Ok(()) => assert_eq!(
            errors, 0,
            "{errors} Vulkan validation errors (printed above)"
        ),
    }
}

/// A GLB with `json` as its JSON chunk and `bin` as its binary chunk.
pub fn glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let pad = |v: &[u8], with: u8| {
        let mut v = v.to_vec();
        while v.len() % 4 != 0 {
            v.push(with);
        }
        v
    };
    let (json, bin) = (pad(json, b' '), pad(bin, 0));
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend(((12 + 8 + json.len() + 8 + bin.len()) as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(&json);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(&bin);
    out
}

/// The JSON and binary chunks of a GLB.
pub fn glb_chunks(bytes: &[u8]) -> (Vec<u8>, Vec<u8>) {
    let chunk = |at: usize| {
        let len = u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        (bytes[at + 8..at + 8 + len].to_vec(), at + 8 + len)
    };
    let (json, next) = chunk(12);
    (json, chunk(next).0)
}

/// A GLB's JSON chunk, parsed, and its binary chunk.
pub fn glb_parts(bytes: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let (json, bin) = glb_chunks(bytes);
    (serde_json::from_slice(&json).unwrap(), bin)
}

/// A GLB of this JSON and binary chunk.
pub fn glb_of(json: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
    glb(&serde_json::to_vec(json).unwrap(), bin)
}

/// A glTF node's world matrix from every node's local (translation, rotation, scale), up the
/// scene graph.
pub fn world_matrix(
    doc: &gltf::Document,
    local: &[(glam::Vec3, Quat, glam::Vec3)],
    node: usize,
) -> Mat4 {
    let parent = doc
        .nodes()
        .find(|n| n.children().any(|c| c.index() == node))
        .map(|n| n.index());
    let (t, r, s) = local[node];
    let m = Mat4::from_scale_rotation_translation(s, r.normalize(), t);
    match parent {
        Some(p) => world_matrix(doc, local, p) * m,
        None => m,
    }
}

/// Sets a node's local (translation, rotation, scale) to an animation channel's value at key
/// `k`.
pub fn set_to_key(
    local: &mut (glam::Vec3, Quat, glam::Vec3),
    outputs: &gltf::animation::util::ReadOutputs,
    k: usize,
) {
    use gltf::animation::util::ReadOutputs;
    match outputs {
        ReadOutputs::Translations(it) => local.0 = glam::Vec3::from(it.clone().nth(k).unwrap()),
        ReadOutputs::Rotations(r) => {
            local.1 = Quat::from_array(r.clone().into_f32().nth(k).unwrap())
        }
        ReadOutputs::Scales(it) => local.2 = glam::Vec3::from(it.clone().nth(k).unwrap()),
        _ => {}
    }
}
