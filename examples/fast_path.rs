//! Runs the fast CPU path alone in a loop, for profilers:
//! `cargo build --release --example fast_path && perf record ./target/release/examples/fast_path`.
//! Arguments: clip (default CesiumMan), humans (default 1000), `threads` to use every core.

use crowd::anim::crowd::{Crowd, CrowdConfig};
use crowd::anim::fast::FastCrowd;
use crowd::anim::matrix::JointMatrix;
use crowd::asset;

fn main() -> Result<(), crowd::Error> {
    let mut args = std::env::args().skip(1);
    let clip = args
        .next()
        .unwrap_or_else(|| "tests/data/gltf/CesiumMan.glb".into());
    let humans: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1000);
    let threads = args.next().is_some_and(|s| s == "threads");
    let (skeleton, clips) = asset::load_clips(&[clip])?;
    let crowd = Crowd::generate(skeleton, clips, &CrowdConfig::new(humans, 1))?;
    let fast = FastCrowd::new(&crowd)?;
    let mut out = vec![
        JointMatrix {
            rows: [[0.0; 4]; 3]
        };
        humans * fast.joint_count()
    ];
    let frames = (3_000_000 / humans).max(10);
    let start = std::time::Instant::now();
    for f in 0..frames {
        let t = f as f32 / 60.0;
        if threads {
            fast.animate_parallel(t, &mut out);
        } else {
            fast.animate(t, &mut out);
        }
    }
    let ns = start.elapsed().as_nanos() as f64 / frames as f64 / humans as f64;
    println!("{humans} agents x {frames} frames: {ns:.1} ns per agent per frame");
    Ok(())
}
