//! Skinned meshes drawn on lavapipe with validation fatal: close-ups of CesiumMan, the Fox and
//! RiggedFigure, each silhouette against a CPU rasterisation of the CPU-skinned triangles, and
//! the texture's colours (or the base colour) where the mesh's texture coordinates put them;
//! the skinned vertex positions themselves, read back in the draw pass's test mode; and the
//! far level's impostors against the mesh they were drawn from.

mod common;

use crowd::anim::clip::Clip;
use crowd::anim::crowd::{Agent, Crowd, Player};
use crowd::anim::skinning::{skin, SkinnedMesh, Texture};
use crowd::asset;
use crowd::asset::mesh;
use crowd::render::lod::BodyBoxes;
use crowd::render::scene::{self, Camera};
use crowd::render::{AnimatePass, DrawPass};
use crowd::vk::GpuContext;
use glam::{Mat4, Vec2, Vec3, Vec4};

const SIZE: (u32, u32) = (320, 240);

/// One character of a glTF file standing at `at`, and its mesh.
fn character(file: &str, at: Vec2) -> (Crowd, SkinnedMesh) {
    let path = common::repo_path(file);
    let (skeleton, clip): (_, Clip) = asset::load_clip(&path, None).unwrap();
    let mesh = mesh::load(&path, &skeleton).unwrap();
    let agent = Agent {
        player: Player {
            clip: 0,
            phase: 0.0,
            rate: 1.0,
            blend: None,
        },
        start: at,
        heading: 0.6,
        scale: 1.0,
    };
    (
        Crowd::new(skeleton, vec![clip], vec![agent], 4000.0).unwrap(),
        mesh,
    )
}

/// The frame's pixels and the bodies drawn near, middle and far.
fn render(
    ctx: &GpuContext,
    crowd: &Crowd,
    mesh: &SkinnedMesh,
    t: f32,
    camera: &Camera,
) -> (Vec<u8>, [u32; 3]) {
    let animate = AnimatePass::new(ctx, crowd, false).unwrap();
    let draw = DrawPass::new(
        ctx,
        &BodyBoxes::of_crowd(crowd).with_mesh(mesh.clone()),
        1,
        crowd.ground_size(),
        &[],
        &animate,
        SIZE.0,
        SIZE.1,
    )
    .unwrap();
    draw.render(ctx, &animate, t, camera).unwrap();
    (draw.pixels().to_vec(), draw.level_counts())
}

/// A pixel's framebuffer coordinates of a world point, and its clip w.
fn project(view_proj: Mat4, p: Vec3) -> (Vec2, f32) {
    let c = view_proj * p.extend(1.0);
    let ndc = Vec2::new(c.x / c.w, c.y / c.w);
    (
        Vec2::new(
            (ndc.x + 1.0) / 2.0 * SIZE.0 as f32,
            (ndc.y + 1.0) / 2.0 * SIZE.1 as f32,
        ),
        c.w,
    )
}

/// For each pixel, the nearest triangle covering its centre: (triangle, barycentrics) from
/// edge functions, depth by interpolated clip w.
fn rasterise(corners: &[(Vec2, f32)], indices: &[u32]) -> Vec<Option<(usize, Vec3)>> {
    let (w, h) = SIZE;
    let mut nearest: Vec<Option<(usize, Vec3, f32)>> = vec![None; (w * h) as usize];
    for (t, tri) in indices.chunks_exact(3).enumerate() {
        let [(a, wa), (b, wb), (c, wc)] = [0, 1, 2].map(|k| corners[tri[k] as usize]);
        if wa <= 0.0 || wb <= 0.0 || wc <= 0.0 {
            continue;
        }
        let area = (b - a).perp_dot(c - a);
        if area.abs() < 1e-12 {
            continue;
        }
        let lo = a.min(b).min(c).floor().max(Vec2::ZERO);
        let hi = a.max(b).max(c).ceil().min(Vec2::new(w as f32, h as f32));
        for y in lo.y as u32..hi.y as u32 {
            for x in lo.x as u32..hi.x as u32 {
                let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let l = Vec3::new(
                    (c - b).perp_dot(p - b) / area,
                    (a - c).perp_dot(p - c) / area,
                    (b - a).perp_dot(p - a) / area,
                );
                if l.min_element() < 0.0 {
                    continue;
                }
                let depth = l.x * wa + l.y * wb + l.z * wc;
                let at = (y * w + x) as usize;
                if nearest[at].is_none_or(|(_, _, d)| depth < d) {
                    nearest[at] = Some((t, l, depth));
                }
            }
        }
    }
    nearest
        .into_iter()
        .map(|n| n.map(|(t, l, _)| (t, l)))
        .collect()
}

fn rgb(pixels: &[u8], at: usize) -> Vec3 {
    Vec3::new(
        f32::from(pixels[4 * at]),
        f32::from(pixels[4 * at + 1]),
        f32::from(pixels[4 * at + 2]),
    ) / 255.0
}

#[test]
fn close_ups_are_where_and_as_the_cpu_skins_them() {
    common::gpu_test(|ctx| {
        for (file, t) in [
            ("tests/data/gltf/CesiumMan.glb", 0.35),
            ("tests/data/gltf/CesiumMan.glb", 1.2),
            ("tests/data/gltf/Fox.glb", 0.5),
            ("tests/data/gltf/RiggedFigure.glb", 0.4),
        ] {
            close_up(ctx, file, t);
        }
    });
}

/// Renders one character close up at time `t` and holds the frame to the CPU's skinning.
fn close_up(ctx: &GpuContext, file: &str, t: f32) {
    let (crowd, mesh) = character(file, Vec2::ZERO);
    let radius = BodyBoxes::of_crowd(&crowd).with_mesh(mesh.clone()).radius();
    let joints = crowd.skeleton().len();
    let world = crowd.animate(t);
    let root = world[0].w_axis.truncate();
    let camera = Camera {
        eye: root + Vec3::new(0.25, 0.35, 1.0).normalize() * 2.2 * radius,
        target: root,
        fov_y: 45f32.to_radians(),
    };
    let (pixels, levels) = render(ctx, &crowd, &mesh, t, &camera);
    assert_eq!(levels, [1, 0, 0], "a close-up is drawn near");
    // The same frame with the man far out of view: what is behind him.
    let (away, _) = character(file, Vec2::splat(40.0 * radius));
    let (background, levels) = render(ctx, &away, &mesh, t, &camera);
    assert_eq!(levels, [0, 0, 0], "out of view, nothing is drawn");

    let view_proj = camera.view_proj(SIZE.0 as f32 / SIZE.1 as f32);
    let (positions, normals) = skin(&mesh, &world[..joints]).unwrap();
    let corners: Vec<(Vec2, f32)> = positions.iter().map(|&p| project(view_proj, p)).collect();
    let cover = rasterise(&corners, &mesh.indices);
    let gpu: Vec<bool> = (0..cover.len())
        .map(|at| pixels[4 * at..4 * at + 3] != background[4 * at..4 * at + 3])
        .collect();
    let both = (0..cover.len())
        .filter(|&i| gpu[i] && cover[i].is_some())
        .count();
    let either = (0..cover.len())
        .filter(|&i| gpu[i] || cover[i].is_some())
        .count();
    let overlap = both as f64 / either as f64;
    eprintln!(
        "{file} at {t} s, silhouette: {both} of {either} pixels in both, overlap {overlap:.4}"
    );
    assert!(
        either > 1000,
        "{file}: the character fills a good part of the frame"
    );
    assert!(overlap >= 0.98, "{file} at {t} s: overlap {overlap}");

    // Well inside triangles: the texture's colour at the interpolated coordinates,
    // sampled bilinearly, times the tint and the light interpolated from the vertices.
    let white = Texture {
        width: 1,
        height: 1,
        rgba: vec![255; 4],
    };
    let texture = mesh.texture.as_ref().unwrap_or(&white);
    let base = Vec4::from(mesh.base_color).truncate();
    let texel = |uv: Vec2| {
        let (tw, th) = (texture.width as f32, texture.height as f32);
        let p = Vec2::new(uv.x * tw - 0.5, uv.y * th - 0.5);
        let (f, base) = (p - p.floor(), p.floor());
        let at = |dx: f32, dy: f32| {
            let x = (base.x + dx).rem_euclid(tw) as u32;
            let y = (base.y + dy).rem_euclid(th) as u32;
            let c = texture.texel(Vec2::new((x as f32 + 0.5) / tw, (y as f32 + 0.5) / th));
            Vec4::new(f32::from(c[0]), f32::from(c[1]), f32::from(c[2]), 255.0) / 255.0
        };
        let top = at(0.0, 0.0).lerp(at(1.0, 0.0), f.x);
        let bottom = at(0.0, 1.0).lerp(at(1.0, 1.0), f.x);
        top.lerp(bottom, f.y).truncate()
    };
    let light = camera.light_direction();
    let tint = Vec4::from(scene::agent_tint(0)).truncate();
    let shade = |v: usize| scene::AMBIENT + (1.0 - scene::AMBIENT) * normals[v].dot(light).max(0.0);
    let (mut checked, mut matched) = (0, 0);
    for (at, c) in cover.iter().enumerate() {
        let Some((tri, l)) = c else { continue };
        if l.min_element() < 0.2 || !gpu[at] {
            continue;
        }
        // Perspective-correct barycentrics, as the rasteriser interpolates.
        let v = [0, 1, 2].map(|k| mesh.indices[3 * tri + k] as usize);
        let inv_w = Vec3::new(
            1.0 / corners[v[0]].1,
            1.0 / corners[v[1]].1,
            1.0 / corners[v[2]].1,
        );
        let p = *l * inv_w;
        let p = p / (p.x + p.y + p.z);
        let uv = mesh.uvs[v[0]] * p.x + mesh.uvs[v[1]] * p.y + mesh.uvs[v[2]] * p.z;
        let light = shade(v[0]) * p.x + shade(v[1]) * p.y + shade(v[2]) * p.z;
        let want = texel(uv) * base * tint * light;
        checked += 1;
        if (rgb(&pixels, at) - want).abs().max_element() <= 0.04 {
            matched += 1;
        }
    }
    let share = matched as f64 / checked as f64;
    eprintln!("{file} at {t} s, colour: {matched} of {checked} interior pixels within 0.04");
    assert!(
        checked > 200 && share >= 0.95,
        "{file} at {t} s: {matched} of {checked}"
    );
}

#[test]
fn gpu_skinned_positions_match_the_cpu_reference() {
    common::gpu_test(|ctx| {
        for (file, times) in [
            ("tests/data/gltf/CesiumMan.glb", [0.0f32, 0.55, 1.7]),
            ("tests/data/gltf/Fox.glb", [0.1, 0.9, 2.3]),
            ("tests/data/gltf/RiggedFigure.glb", [0.0, 0.3, 0.8]),
        ] {
            // A few agents apart, so that the matrices of agent 2 are not agent 0's, all in
            // view and drawn as the mesh: the skin pass skins only those.
            let (one, mesh) = character(file, Vec2::ZERO);
            let mut agents = one.agents().to_vec();
            for k in 1..3 {
                let mut a = agents[0];
                a.start = Vec2::new(1.2 * k as f32, -(k as f32));
                a.heading = 0.4 * k as f32;
                a.player.phase = 0.3 * k as f32;
                agents.push(a);
            }
            let crowd = Crowd::new(
                one.skeleton().clone(),
                one.clips().to_vec(),
                agents,
                one.ground_size(),
            )
            .unwrap();
            let animate = AnimatePass::new(ctx, &crowd, false).unwrap();
            let draw = DrawPass::new(
                ctx,
                &BodyBoxes::of_crowd(&crowd).with_mesh(mesh.clone()),
                3,
                crowd.ground_size(),
                &[],
                &animate,
                256,
                256,
            )
            .unwrap();
            let camera = Camera {
                eye: Vec3::new(0.0, 2.0, 8.0),
                target: Vec3::ZERO,
                fov_y: 45f32.to_radians(),
            };
            let joints = crowd.skeleton().len();
            let mut worst = 0.0f32;
            for t in times {
                draw.render(ctx, &animate, t, &camera).unwrap();
                let ([near, middle, _], _) = draw.read_drawn(ctx).unwrap();
                let (_, skinned) = draw.frame_load();
                let as_mesh = (near.len() + middle.len()) as u64;
                assert_eq!(skinned, as_mesh * mesh.positions.len() as u64);
                for agent in [0u32, 2] {
                    assert!(
                        near.contains(&agent) || middle.contains(&agent),
                        "{file} at {t} s: agent {agent} is not drawn as the mesh"
                    );
                }
                let world = crowd.animate(t);
                for agent in [0usize, 2] {
                    let gpu = draw.skinned_positions(ctx, agent as u32).unwrap().unwrap();
                    let (cpu, _) =
                        skin(&mesh, &world[agent * joints..(agent + 1) * joints]).unwrap();
                    assert_eq!(gpu.len(), cpu.len());
                    for (v, (g, c)) in gpu.iter().zip(&cpu).enumerate() {
                        let error = (*g - *c).length() / (1.0 + c.length());
                        worst = worst.max(error);
                        assert!(
                            error <= 1e-5,
                            "{file} at {t} s, agent {agent}, vertex {v}: {g} against {c}"
                        );
                    }
                }
            }
            eprintln!("{file}: largest error {worst:.2e} x (1 + |p|)");
        }
    });
}

/// One character drawn as the mesh and as its impostor (every level forced) from a camera
/// that sees it `pixels` tall, at time `t`: the frames' pixels and the background's.
fn mesh_and_impostor(
    ctx: &GpuContext,
    file: &str,
    t: f32,
    pixels: f32,
) -> (Vec<u8>, Vec<u8>, Vec<u8>) {
    use crowd::render::lod::LodSettings;
    let (crowd, mesh) = character(file, Vec2::ZERO);
    let bodies = BodyBoxes::of_crowd(&crowd).with_mesh(mesh.clone());
    let root = crowd.animate(t)[0].w_axis.truncate();
    let fov_y = 45f32.to_radians();
    // The bounding sphere's diameter `pixels` tall: the size the cull pass measures.
    let distance = 2.0 * bodies.radius() * SIZE.1 as f32 / (2.0 * (fov_y / 2.0).tan()) / pixels;
    let camera = Camera {
        eye: root + Vec3::new(0.3, 0.25, 1.0).normalize() * distance,
        target: root,
        fov_y,
    };
    let frame = |crowd: &Crowd, lod: LodSettings, level: usize| {
        let animate = AnimatePass::new(ctx, crowd, false).unwrap();
        let mut draw = DrawPass::new(
            ctx,
            &bodies,
            1,
            crowd.ground_size(),
            &[],
            &animate,
            SIZE.0,
            SIZE.1,
        )
        .unwrap();
        draw.set_lod(lod, false);
        draw.render(ctx, &animate, t, &camera).unwrap();
        if level < 3 {
            assert_eq!(
                draw.level_counts()[level],
                1,
                "{file}: drawn at level {level}"
            );
        }
        draw.pixels().to_vec()
    };
    let far = LodSettings {
        near_pixels: 1e6,
        middle_pixels: 1e6,
        far_pixels: 0.0,
        hysteresis: 0.0,
    };
    let (away, _) = character(file, Vec2::splat(40.0 * bodies.radius()));
    (
        frame(&crowd, LodSettings::ALL_NEAR, 0),
        frame(&crowd, far, 2),
        frame(&away, LodSettings::ALL_NEAR, 3),
    )
}

#[test]
fn far_impostors_show_the_characters_silhouette_and_colours() {
    common::gpu_test(|ctx| {
        // Halfway between two of the atlas's poses, seen between two of its views: the worst
        // of both.
        for (file, t) in [
            ("tests/data/gltf/CesiumMan.glb", 0.125),
            ("tests/data/gltf/Fox.glb", 0.3),
            ("tests/data/gltf/RiggedFigure.glb", 0.2),
        ] {
            let (mesh, impostor, background) = mesh_and_impostor(ctx, file, t, 120.0);
            let drawn = |pixels: &[u8], at: usize| {
                pixels[4 * at..4 * at + 3] != background[4 * at..4 * at + 3]
            };
            let count = mesh.len() / 4;
            let both: Vec<usize> = (0..count)
                .filter(|&i| drawn(&mesh, i) && drawn(&impostor, i))
                .collect();
            let either = (0..count)
                .filter(|&i| drawn(&mesh, i) || drawn(&impostor, i))
                .count();
            let overlap = both.len() as f64 / either as f64;
            let colour = both
                .iter()
                .map(|&i| (rgb(&mesh, i) - rgb(&impostor, i)).abs().dot(Vec3::ONE) / 3.0)
                .sum::<f32>()
                / both.len() as f32;
            eprintln!(
                "{file} at {t} s, 120 px: mesh and impostor overlap {overlap:.3} ({} of {either} pixels), mean colour difference {colour:.3} where both",
                both.len()
            );
            // Measured: overlap 0.72 / 0.64 / 0.79, colour 0.117 / 0.076 / 0.031 (CesiumMan, Fox,
            // RiggedFigure): the pose and view are the nearest baked, and the quad flat at the
            // body's centre.
            assert!(either > 300, "{file}: the character is drawn");
            assert!(overlap >= 0.6, "{file}: overlap {overlap}");
            assert!(colour <= 0.15, "{file}: mean colour difference {colour}");
        }
    });
}
