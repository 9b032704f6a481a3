//! The draw pass on lavapipe with validation fatal: pixels where bones, ground and sky must be,
//! predicted on the CPU by casting a ray per pixel through the same boxes; reproducibility;
//! a large crowd; the files `crowd render` writes.

mod common;

use crowd::anim::clip::Clip;
use crowd::anim::crowd::{Agent, Crowd, CrowdConfig, Player};
use crowd::asset;
use crowd::render::draw::checker_size;
use crowd::render::lod::{BodyBoxes, LodSettings};
use crowd::render::scene::{self, Camera};
use crowd::render::{AnimatePass, DrawPass};
use crowd::vk::GpuContext;
use glam::{Mat4, Vec2, Vec3, Vec4};

/// Renders one frame and returns its RGBA8 pixels.
fn render(
    ctx: &GpuContext,
    crowd: &Crowd,
    t: f32,
    camera: &Camera,
    width: u32,
    height: u32,
) -> Vec<u8> {
    render_with(
        ctx,
        crowd,
        t,
        camera,
        (width, height),
        LodSettings::default(),
    )
    .0
}

/// Renders one frame at these levels of detail: its pixels, and the bodies drawn near, middle
/// and far.
fn render_with(
    ctx: &GpuContext,
    crowd: &Crowd,
    t: f32,
    camera: &Camera,
    (width, height): (u32, u32),
    lod: LodSettings,
) -> (Vec<u8>, [u32; 3]) {
    let animate = AnimatePass::new(ctx, crowd, false).unwrap();
    let mut draw = DrawPass::new(
        ctx,
        &BodyBoxes::of_crowd(crowd),
        crowd.agents().len(),
        crowd.ground_size(),
        &[],
        &animate,
        width,
        height,
    )
    .unwrap();
    draw.set_lod(lod, false);
    draw.render(ctx, &animate, t, camera).unwrap();
    (draw.pixels().to_vec(), draw.level_counts())
}

fn one_human(clip: &str) -> Crowd {
    let (skeleton, clip): (_, Clip) = asset::load_clip(&asset::clip_path(clip), None).unwrap();
    let agent = Agent {
        player: Player {
            clip: 0,
            phase: 0.0,
            rate: 1.0,
            blend: None,
        },
        start: Vec2::ZERO,
        heading: 0.4,
        scale: 1.0,
    };
    Crowd::new(skeleton, vec![clip], vec![agent], 20.0).unwrap()
}

/// What a ray meets first: a bone face (agent, joint, world normal) or the ground at a point.
enum Hit {
    Bone { joint: usize, normal: Vec3 },
    Ground(Vec2),
    Sky,
}

/// Casts a ray from the camera through a pixel centre against every bone box and the ground.
fn cast(
    crowd: &Crowd,
    world: &[Mat4],
    view_proj: Mat4,
    eye: Vec3,
    px: f32,
    py: f32,
    size: (u32, u32),
) -> (Hit, f32) {
    let ndc = Vec2::new(
        px / size.0 as f32 * 2.0 - 1.0,
        py / size.1 as f32 * 2.0 - 1.0,
    );
    let far = view_proj.inverse() * Vec4::new(ndc.x, ndc.y, 1.0, 1.0);
    let dir = (far.truncate() / far.w - eye).normalize();
    let mut best = (Hit::Sky, f32::INFINITY);
    let mut margin = f32::INFINITY; // how far the ray passes from a box edge, in box units
    for (j, joint) in crowd.skeleton().joints().iter().enumerate() {
        let Some(b) = joint.bone else { continue };
        // Into the box's own frame: the joint's, then the box's rotation about its centre.
        let box_frame = world[j] * Mat4::from_rotation_translation(b.rotation, b.center);
        let inv = box_frame.inverse();
        let o = inv.transform_point3(eye);
        let d = inv.transform_vector3(dir);
        let (lo, hi) = (-b.size / 2.0, b.size / 2.0);
        let (mut t_in, mut t_out, mut axis) = (f32::NEG_INFINITY, f32::INFINITY, 0);
        for a in 0..3 {
            let (t0, t1) = ((lo[a] - o[a]) / d[a], (hi[a] - o[a]) / d[a]);
            let (near, far) = (t0.min(t1), t0.max(t1));
            if near > t_in {
                t_in = near;
                axis = a;
            }
            t_out = t_out.min(far);
        }
        if t_in <= t_out && t_in > 0.0 {
            let p = o + d * t_in;
            let inside = (0..3)
                .filter(|&a| a != axis)
                .map(|a| ((p[a] - lo[a]).min(hi[a] - p[a])) / b.size[a])
                .fold(f32::INFINITY, f32::min);
            if t_in < best.1 {
                let mut n = Vec3::ZERO;
                n[axis] = if d[axis] > 0.0 { -1.0 } else { 1.0 };
                best = (
                    Hit::Bone {
                        joint: j,
                        normal: world[j].transform_vector3(n).normalize(),
                    },
                    t_in,
                );
                margin = inside;
            }
        }
    }
    if matches!(best.0, Hit::Sky) && dir.y < 0.0 {
        let t = -eye.y / dir.y;
        let p = eye + dir * t;
        best = (Hit::Ground(Vec2::new(p.x, p.z)), t);
    }
    (best.0, margin)
}

fn pixel(pixels: &[u8], width: u32, x: u32, y: u32) -> [f32; 3] {
    let i = ((y * width + x) * 4) as usize;
    [
        pixels[i] as f32 / 255.0,
        pixels[i + 1] as f32 / 255.0,
        pixels[i + 2] as f32 / 255.0,
    ]
}

fn assert_color(got: [f32; 3], want: [f32; 3], what: &str) {
    let err = got
        .iter()
        .zip(want)
        .map(|(g, w)| (g - w).abs())
        .fold(0.0f32, f32::max);
    assert!(
        err <= 1.5 / 255.0,
        "{what}: pixel {got:?}, expected {want:?}"
    );
}

#[test]
fn bones_ground_and_sky_are_where_the_cpu_says() {
    common::gpu_test(|ctx| {
        let crowd = one_human("greet");
        let (width, height) = (320u32, 240u32);
        let camera = Camera {
            eye: Vec3::new(1.2, 1.3, 3.6),
            target: Vec3::new(0.0, 0.9, 0.0),
            fov_y: 45f32.to_radians(),
        };
        let t = 0.0;
        let (pixels, levels) = render_with(
            ctx,
            &crowd,
            t,
            &camera,
            (width, height),
            LodSettings::default(),
        );
        assert_eq!(levels, [1, 0, 0], "a close-up is drawn at the near level");
        // The near level is every bone box: the same picture as without levels of detail.
        let (all_near, _) = render_with(
            ctx,
            &crowd,
            t,
            &camera,
            (width, height),
            LodSettings::ALL_NEAR,
        );
        assert!(
            pixels == all_near,
            "the near level differs from every bone drawn"
        );
        let view_proj = camera.view_proj(width as f32 / height as f32);
        let world = crowd.animate(t);
        let light = camera.light_direction();
        let tint = scene::agent_tint(0);
        let colors: std::collections::HashMap<usize, [f32; 4]> =
            scene::bone_colors(crowd.skeleton()).into_iter().collect();
        let cell = checker_size(crowd.ground_size());

        // Every bone's centre: the pixel it projects to shows that bone's lit colour, unless
        // another bone is in front of it or the pixel is at a box edge.
        let mut bones_checked = 0;
        for (j, joint) in crowd.skeleton().joints().iter().enumerate() {
            let b = joint.bone.unwrap();
            let clip = view_proj * world[j].transform_point3(b.center).extend(1.0);
            let (px, py) = (
                (clip.x / clip.w + 1.0) / 2.0 * width as f32,
                (clip.y / clip.w + 1.0) / 2.0 * height as f32,
            );
            let (x, y) = (px.floor() as u32, py.floor() as u32);
            let (hit, margin) = cast(
                &crowd,
                &world,
                view_proj,
                camera.eye,
                x as f32 + 0.5,
                y as f32 + 0.5,
                (width, height),
            );
            let Hit::Bone {
                joint: first,
                normal,
            } = hit
            else {
                continue;
            };
            if first != j || margin < 0.1 {
                continue;
            }
            let shade = scene::AMBIENT + (1.0 - scene::AMBIENT) * normal.dot(light).max(0.0);
            let c = colors[&j];
            let want = [
                c[0] * tint[0] * shade,
                c[1] * tint[1] * shade,
                c[2] * tint[2] * shade,
            ];
            assert_color(
                pixel(&pixels, width, x, y),
                want,
                &format!("bone {}", joint.name),
            );
            bones_checked += 1;
        }
        eprintln!("{bones_checked} bone centres checked");
        assert!(
            bones_checked >= 12,
            "only {bones_checked} bone centres were visible to check"
        );

        // A grid of pixels: ground where no bone is in the way, sky above the horizon.
        let (mut ground, mut sky) = (0, 0);
        for y in (4..height).step_by(9) {
            for x in (4..width).step_by(11) {
                let (hit, _) = cast(
                    &crowd,
                    &world,
                    view_proj,
                    camera.eye,
                    x as f32 + 0.5,
                    y as f32 + 0.5,
                    (width, height),
                );
                let got = pixel(&pixels, width, x, y);
                match hit {
                    Hit::Ground(p) => {
                        let half = crowd.ground_size() / 2.0;
                        let q = (p + Vec2::splat(half)) / cell;
                        // The ground quad reaches 1.5 ground sizes from the centre; sky beyond it.
                        let extent = 1.5 * crowd.ground_size();
                        let r = p.abs().max_element();
                        let near_edge = (q - q.round()).abs().min_element() < 0.02
                            || (r - half).abs() < 0.05
                            || (r - extent).abs() < 0.5;
                        if near_edge {
                            continue;
                        }
                        let want = if r > extent {
                            scene::SKY
                        } else if r > half {
                            scene::SURROUNDINGS
                        } else if (q.x.floor() as i32 + q.y.floor() as i32) & 1 == 0 {
                            scene::GROUND_LIGHT
                        } else {
                            scene::GROUND_DARK
                        };
                        assert_color(
                            got,
                            [want[0], want[1], want[2]],
                            &format!("ground at {p} (pixel {x},{y})"),
                        );
                        ground += 1;
                    }
                    Hit::Sky => {
                        assert_color(
                            got,
                            [scene::SKY[0], scene::SKY[1], scene::SKY[2]],
                            &format!("sky (pixel {x},{y})"),
                        );
                        sky += 1;
                    }
                    Hit::Bone { .. } => {}
                }
            }
        }
        eprintln!("{ground} ground and {sky} sky pixels checked");
        assert!(
            ground > 200 && sky > 100,
            "{ground} ground and {sky} sky pixels checked"
        );
    });
}

#[test]
fn the_same_seed_renders_the_same_bytes() {
    common::gpu_test(|ctx| {
        let (skeleton, clips) = asset::load_clips(&["walk", "run"]).unwrap();
        let make = |seed| {
            Crowd::generate(
                skeleton.clone(),
                clips.clone(),
                &CrowdConfig::new(300, seed),
            )
            .unwrap()
        };
        let camera = scene::CameraRig::default().camera(&make(9), 1.0);
        let a = render(ctx, &make(9), 1.0, &camera, 256, 144);
        let b = render(ctx, &make(9), 1.0, &camera, 256, 144);
        let c = render(ctx, &make(10), 1.0, &camera, 256, 144);
        assert!(a == b, "two renders of seed 9 differ");
        assert!(a != c, "seeds 9 and 10 render the same picture");
        let dir = common::temp_dir("same-seed");
        crowd::asset::output::write_png(&dir.join("a.png"), 256, 144, &a).unwrap();
        crowd::asset::output::write_png(&dir.join("b.png"), 256, 144, &b).unwrap();
        assert_eq!(
            std::fs::read(dir.join("a.png")).unwrap(),
            std::fs::read(dir.join("b.png")).unwrap()
        );
    });
}

#[test]
fn ten_thousand_humans_render_without_validation_errors() {
    common::gpu_test(|ctx| {
        let (skeleton, clips) = asset::load_clips(&["walk", "run"]).unwrap();
        let crowd = Crowd::generate(skeleton, clips, &CrowdConfig::new(10_000, 3)).unwrap();
        let camera = scene::CameraRig::default().camera(&crowd, 0.5);
        let pixels = render(ctx, &crowd, 0.5, &camera, 320, 180);
        let sky = [
            (scene::SKY[0] * 255.0).round() as u8,
            (scene::SKY[1] * 255.0).round() as u8,
        ];
        let not_sky = pixels
            .chunks_exact(4)
            .filter(|p| p[0] != sky[0] || p[1] != sky[1])
            .count();
        assert!(
            not_sky > 320 * 180 / 3,
            "the crowd and ground cover only {not_sky} pixels"
        );
    });
}

#[test]
fn crowd_render_writes_png_frames_and_a_gif_of_the_asked_size() {
    let dir = common::temp_dir("cli-render");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_crowd"))
        .args([
            "render",
            "--humans",
            "20",
            "--frames",
            "3",
            "--fps",
            "10",
            "--size",
            "160x90",
            "--validation",
        ])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("crowd.gif") && stdout.contains("frame_0000.png"),
        "{stdout}"
    );
    for f in 0..3 {
        let file = std::fs::File::open(dir.join(format!("frame_{f:04}.png"))).unwrap();
        let reader = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .unwrap();
        let info = reader.info();
        assert_eq!((info.width, info.height), (160, 90));
        assert_eq!(
            (info.color_type, info.bit_depth),
            (png::ColorType::Rgb, png::BitDepth::Eight)
        );
    }
    assert!(!dir.join("frame_0003.png").exists());
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(dir.join("crowd.gif")).unwrap())
        .unwrap();
    assert_eq!((decoder.width(), decoder.height()), (160, 90));
    let mut frames = 0;
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!(
            frame.delay, 10,
            "10 fps is 10 hundredths of a second a frame"
        );
        frames += 1;
    }
    assert_eq!(frames, 3);
}

#[test]
fn crowd_render_draws_a_walking_crowd_on_the_speed_wave() {
    let dir = common::temp_dir("cli-render-wave");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_crowd"))
        .args([
            "render",
            "--speeds",
            "wave",
            "--humans",
            "60",
            "--frames",
            "3",
            "--fps",
            "10",
            "--size",
            "160x90",
            "--no-gif",
            "--validation",
            "--distance",
            "12",
            "--height",
            "3",
        ])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{stderr}{stdout}");
    assert!(
        stderr.contains("on the speed wave, gait idle, walk, run"),
        "{stderr}"
    );
    let frames: Vec<Vec<u8>> = (0..3)
        .map(|f| std::fs::read(dir.join(format!("frame_{f:04}.png"))).unwrap())
        .collect();
    // A tenth of a second apart (six steps), the walkers have moved.
    assert!(frames[0] != frames[1] && frames[1] != frames[2]);
}

#[test]
fn crowd_render_draws_a_scenario_with_its_obstacles() {
    let dir = common::temp_dir("cli-render-scenario");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_crowd"))
        .args([
            "render",
            "--scenario",
            "bottleneck",
            "--frames",
            "2",
            "--fps",
            "2",
            "--size",
            "160x90",
            "--no-gif",
            "--validation",
            "--distance",
            "14",
            "--height",
            "10",
        ])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("rendering 50 humans (scenario bottleneck"),
        "{stderr}"
    );
    let decode = |f: u32| {
        let file = std::fs::File::open(dir.join(format!("frame_{f:04}.png"))).unwrap();
        let mut reader = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        reader.next_frame(&mut buf).unwrap();
        buf
    };
    let (a, b) = (decode(0), decode(1));
    assert!(a != b, "half a second later the room looks the same");
    // The walls are drawn in their own grey: some pixel has it (lit to some degree, so the
    // three channels in the wall's proportions).
    let [r, g, bl, _] = scene::WALL;
    let walls = a
        .chunks(3)
        .filter(|p| {
            let (pr, pg, pb) = (p[0] as f32, p[1] as f32, p[2] as f32);
            pr > 20.0 && (pg / pr - g / r).abs() < 0.02 && (pb / pr - bl / r).abs() < 0.02
        })
        .count();
    assert!(walls > 20, "{walls} wall pixels");
}

/// The speed wave's bodies pass through each other, so their boxes meet at one depth: the
/// frames are the same bytes only if every run draws the agents in the same order.
#[test]
fn a_render_is_the_same_bytes_every_run() {
    let render = |name: &str| {
        let dir = common::temp_dir(name);
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_crowd"))
            .args([
                "render",
                "--speeds",
                "wave",
                "--humans",
                "400",
                "--frames",
                "3",
                "--size",
                "320x180",
                "--no-gif",
                "--validation",
            ])
            .arg("--out")
            .arg(&dir)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        (0..3)
            .map(|f| std::fs::read(dir.join(format!("frame_{f:04}.png"))).unwrap())
            .collect::<Vec<_>>()
    };
    let first = render("same-bytes-a");
    for run in ["same-bytes-b", "same-bytes-c"] {
        assert!(render(run) == first, "{run} differs from the first run");
    }
}

/// ffmpeg's or ffprobe's standard output, failing the test on an error.
fn run_tool(tool: &str, args: &[&str]) -> String {
    let out = std::process::Command::new(tool)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{tool} (installed by `make deps`): {e}"));
    assert!(
        out.status.success(),
        "{tool} {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr)
}

#[test]
fn crowd_render_writes_an_mp4_of_its_frames() {
    let dir = common::temp_dir("cli-render-video");
    let video = dir.join("crowd.mp4");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_crowd"))
        .args(["render", "--humans", "30", "--frames", "12", "--fps", "24"])
        .args(["--size", "320x180", "--no-gif", "--validation", "--video"])
        .arg(&video)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("crowd.mp4") && stdout.contains("MP4"),
        "{stdout}"
    );
    let v = video.to_str().unwrap();
    let probe = run_tool(
        "ffprobe",
        &[
            "-v",
            "error",
            "-select_streams",
            "v:0",
            "-count_frames",
            "-show_entries",
            "stream=codec_name,width,height,r_frame_rate,nb_read_frames,pix_fmt",
            "-of",
            "compact",
            v,
        ],
    );
    for field in [
        "codec_name=h264",
        "width=320",
        "height=180",
        "pix_fmt=yuv420p",
        "r_frame_rate=24/1",
        "nb_read_frames=12",
    ] {
        assert!(probe.contains(field), "{field} in {probe}");
    }
    // Each frame against its PNG, both in the video's format (4:2:0 YUV), as video PSNR is
    // measured.
    let pngs = dir.join("frame_%04d.png");
    let psnr = run_tool(
        "ffmpeg",
        &[
            "-hide_banner",
            "-i",
            v,
            "-framerate",
            "24",
            "-i",
            pngs.to_str().unwrap(),
            "-lavfi",
            "[1:v]format=yuv420p[png];[0:v][png]psnr",
            "-f",
            "null",
            "-",
        ],
    );
    let min: f64 = psnr
        .split("min:")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("a PSNR line in {psnr}"));
    assert!(min >= 35.0, "the worst frame's PSNR is {min} dB: {psnr}");
    assert_eq!(
        std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| e
                .as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with('.'))
            .count(),
        0,
        "no temporary file is left"
    );
}

#[test]
fn a_video_of_an_odd_size_is_refused_before_the_render() {
    let dir = common::temp_dir("cli-render-video-odd");
    let out = common::run_crowd(
        &dir,
        &[
            "render", "--humans", "2", "--frames", "2", "--size", "161x90", "--video", "v.mp4",
            "--no-gif",
        ],
    );
    assert_ne!(out.code, 0, "{}", out.stdout);
    assert!(
        out.stderr.contains("even width and height"),
        "{}",
        out.stderr
    );
    assert!(!dir.join("v.mp4").exists());
}

#[test]
fn a_replay_draws_the_same_bytes_as_the_run_it_recorded() {
    let dir = common::temp_dir("cli-replay");
    let repo = common::repo_path("");
    let crowd = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_crowd"))
            .args(args)
            .current_dir(&repo)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let run = dir.join("run.crowdrun");
    let (full, replay) = (dir.join("full"), dir.join("replay"));
    let rendered_run = dir.join("rendered.crowdrun");
    let said = crowd(&[
        "simulate",
        "crossing",
        "--agents",
        "24",
        "--bodies",
        "--seconds",
        "1",
        "--record",
        run.to_str().unwrap(),
    ]);
    assert!(said.contains("recording"), "{said}");
    // Levels chosen so that bodies cross between the middle and far ones, whose hysteresis
    // the replay's lead-in must carry over from the frames before its first.
    let size = [
        "--size",
        "160x90",
        "--lod-pixels",
        "6,3,1",
        "--no-gif",
        "--validation",
    ];
    let mut args = vec![
        "render",
        "--scenario",
        "crossing",
        "--agents",
        "24",
        "--backend",
        "cpu",
        "--frames",
        "24",
        "--out",
        full.to_str().unwrap(),
        "--record",
        rendered_run.to_str().unwrap(),
    ];
    args.extend(size);
    crowd(&args);
    // The render recorded the states it drew: those crowd simulate recorded, frame for frame.
    let (simulated, rendered) = (
        std::fs::read(&run).unwrap(),
        std::fs::read(&rendered_run).unwrap(),
    );
    let (header, frame) = (8 + 4 + 4 + 4096 + 4, 24 * asset::recording::STATE_BYTES + 4);
    assert_eq!(rendered.len(), header + 24 * frame);
    assert!(rendered[header..] == simulated[header..header + 24 * frame]);
    let mut args = vec![
        "render",
        "--replay",
        run.to_str().unwrap(),
        "--frames",
        "20..24",
        "--out",
        replay.to_str().unwrap(),
    ];
    args.extend(size);
    crowd(&args);
    for i in 0..4 {
        let a = std::fs::read(full.join(format!("frame_{:04}.png", 20 + i))).unwrap();
        let b = std::fs::read(replay.join(format!("frame_{i:04}.png"))).unwrap();
        assert!(a == b, "replayed frame {} differs from the run's", 20 + i);
    }
    // The GIFs of two ranges join into the GIF of the whole range, byte for byte.
    let gif_of = |range: &str, name: &str| {
        let gif = dir.join(name);
        crowd(&[
            "render",
            "--replay",
            run.to_str().unwrap(),
            "--frames",
            range,
            "--size",
            "160x90",
            "--no-frames",
            "--gif",
            gif.to_str().unwrap(),
        ]);
        gif
    };
    let (whole, a, b) = (
        gif_of("4..24", "whole.gif"),
        gif_of("4..13", "a.gif"),
        gif_of("13..24", "b.gif"),
    );
    let joined = dir.join("joined.gif");
    let said = crowd(&[
        "join",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        joined.to_str().unwrap(),
    ]);
    assert!(said.contains("2 parts, 20 frames"), "{said}");
    assert!(std::fs::read(&joined).unwrap() == std::fs::read(&whole).unwrap());
    let big = dir.join("big.gif");
    let mut args = vec![
        "render",
        "--replay",
        run.to_str().unwrap(),
        "--frames",
        "2",
        "--size",
        "320x180",
    ];
    args.extend(["--no-frames", "--gif", big.to_str().unwrap()]);
    crowd(&args);
    let out = common::run_crowd(
        &repo,
        &[
            "join",
            a.to_str().unwrap(),
            big.to_str().unwrap(),
            "--out",
            dir.join("bad.gif").to_str().unwrap(),
        ],
    );
    assert_eq!(out.code, 1);
    assert!(out.stderr.contains("another size"), "{}", out.stderr);
    let out = common::run_crowd(
        &repo,
        &[
            "join",
            a.to_str().unwrap(),
            "--out",
            dir.join("bad.mp4").to_str().unwrap(),
        ],
    );
    assert_eq!(out.code, 1);
    assert!(out.stderr.contains("of one kind"), "{}", out.stderr);
    // Past the recording's end: refused before drawing.
    let out = common::run_crowd(
        &repo,
        &[
            "render",
            "--replay",
            run.to_str().unwrap(),
            "--from",
            "31",
            "--frames",
            "1",
            "--no-gif",
            "--out",
            replay.to_str().unwrap(),
        ],
    );
    assert_ne!(out.code, 0);
    assert!(out.stderr.contains("frames 0 to 30"), "{}", out.stderr);
    // A range is a recording's: a scenario is drawn from its start.
    let out = common::run_crowd(
        &repo,
        &[
            "render",
            "--scenario",
            "crossing",
            "--frames",
            "5..9",
            "--no-gif",
            "--out",
            replay.to_str().unwrap(),
        ],
    );
    assert_ne!(out.code, 0);
    assert!(out.stderr.contains("--replay"), "{}", out.stderr);
}

#[test]
fn encode_makes_the_gif_the_render_made_from_its_frames() {
    let dir = common::temp_dir("cli-encode");
    let repo = common::repo_path("");
    let frames = dir.join("frames");
    let out = common::run_crowd(
        &repo,
        &[
            "render",
            "--humans",
            "20",
            "--frames",
            "6",
            "--size",
            "160x90",
            "--validation",
            "--out",
            frames.to_str().unwrap(),
        ],
    );
    assert_eq!(out.code, 0, "{}", out.stderr);
    let again = dir.join("again.gif");
    let out = common::run_crowd(
        &repo,
        &[
            "encode",
            frames.to_str().unwrap(),
            "--gif",
            again.to_str().unwrap(),
        ],
    );
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(
        out.stdout.contains("frame_0005.png (6 at 30 fps)"),
        "{}",
        out.stdout
    );
    let rendered = std::fs::read(frames.join("crowd.gif")).unwrap();
    assert!(
        std::fs::read(&again).unwrap() == rendered,
        "the GIFs differ"
    );

    // A frame of another size, and a folder without frames, are refused.
    std::fs::copy(repo.join("docs/plaza.png"), frames.join("frame_0006.png")).unwrap();
    let out = common::run_crowd(
        &repo,
        &[
            "encode",
            frames.to_str().unwrap(),
            "--gif",
            dir.join("bad.gif").to_str().unwrap(),
        ],
    );
    assert_eq!(out.code, 1);
    assert!(
        out.stderr
            .contains("frame_0006.png: 1280x720, but frame_0000.png is 160x90"),
        "{}",
        out.stderr
    );
    assert!(!dir.join("bad.gif").exists());
    let out = common::run_crowd(
        &repo,
        &[
            "encode",
            dir.to_str().unwrap(),
            "--gif",
            dir.join("none.gif").to_str().unwrap(),
        ],
    );
    assert_eq!(out.code, 1);
    assert!(out.stderr.contains("no frame_0000.png"), "{}", out.stderr);
}
