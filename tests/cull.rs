//! The cull pass on lavapipe with validation fatal: which agents are drawn (inside, outside and
//! across the view frustum), the level each is drawn at (the rule of render::lod, hysteresis
//! included; the humanoid's boxes and CesiumMan's mesh at their levels), and the indirect draw
//! arguments, all against the CPU's arithmetic on the CPU reference's matrices. Agents within a
//! hair of a plane or a threshold, where f32 rounding on the two sides may differ, are left out
//! of the comparison and counted.

mod common;

use crowd::anim::clip::Clip;
use crowd::anim::crowd::{Agent, Crowd, Player};
use crowd::asset;
use crowd::render::lod::{self, BodyBoxes, Level, LodSettings};
use crowd::render::scene::Camera;
use crowd::render::{AnimatePass, DrawPass};
use crowd::vk::GpuContext;
use glam::{Vec2, Vec3};

const SIZE: (u32, u32) = (320, 240);

/// Agents standing at `spots` (in place: walking without moving), all facing +Z.
fn crowd_at(spots: &[Vec2]) -> Crowd {
    crowd_of(&asset::clip_path("walk"), spots)
}

/// Agents of the clip file at `path` (its first clip), as [`crowd_at`].
fn crowd_of(path: &std::path::Path, spots: &[Vec2]) -> Crowd {
    let (skeleton, mut clip): (_, Clip) = asset::load_clip(path, None).unwrap();
    clip.set_ground_speed(0.0).unwrap();
    let agents = spots
        .iter()
        .enumerate()
        .map(|(i, &start)| Agent {
            player: Player {
                clip: 0,
                phase: (i % 7) as f32 / 7.0,
                rate: 1.0,
                blend: None,
            },
            start,
            heading: 0.0,
            scale: 1.0,
        })
        .collect();
    Crowd::new(skeleton, vec![clip], agents, 1000.0).unwrap()
}

/// The centre of each agent's bounding sphere (joint 0) on the CPU reference.
fn centers(crowd: &Crowd, t: f32) -> Vec<Vec3> {
    let joints = crowd.skeleton().len();
    crowd
        .animate(t)
        .chunks_exact(joints)
        .map(|m| m[0].w_axis.truncate())
        .collect()
}

struct Frame<'a> {
    ctx: &'a GpuContext,
    animate: AnimatePass,
    draw: DrawPass,
}

impl<'a> Frame<'a> {
    fn new(ctx: &'a GpuContext, crowd: &Crowd, lod: LodSettings) -> Frame<'a> {
        Frame::with_bodies(ctx, crowd, &BodyBoxes::of_crowd(crowd), lod)
    }

    fn with_bodies(
        ctx: &'a GpuContext,
        crowd: &Crowd,
        bodies: &BodyBoxes,
        lod: LodSettings,
    ) -> Frame<'a> {
        let animate = AnimatePass::new(ctx, crowd, false).unwrap();
        let mut draw = DrawPass::new(
            ctx,
            bodies,
            crowd.agents().len(),
            crowd.ground_size(),
            &[],
            &animate,
            SIZE.0,
            SIZE.1,
        )
        .unwrap();
        draw.set_lod(lod, false);
        Frame { ctx, animate, draw }
    }

    /// Draws a frame: the agents drawn at each level, and every agent's level.
    fn draw(&self, t: f32, camera: &Camera) -> ([Vec<u32>; 3], Vec<Level>) {
        self.draw
            .render(self.ctx, &self.animate, t, camera)
            .unwrap();
        let (drawn, levels) = self.draw.read_drawn(self.ctx).unwrap();
        for list in &drawn {
            assert!(
                list.windows(2).all(|w| w[0] < w[1]),
                "each level lists its agents in agent order, once"
            );
        }
        let counts = drawn.each_ref().map(|list| list.len() as u32);
        assert_eq!(
            self.draw.level_counts(),
            counts,
            "the draw arguments count the listed bodies"
        );
        let levels = levels
            .iter()
            .map(|&code| Level::from_code(code).expect("a level code"))
            .collect();
        (drawn, levels)
    }
}

fn view_proj(camera: &Camera) -> glam::Mat4 {
    camera.view_proj(SIZE.0 as f32 / SIZE.1 as f32)
}

#[test]
fn agents_inside_outside_and_across_the_frustum_are_drawn_as_the_cpu_says() {
    common::gpu_test(|ctx| {
        // A grid around and behind the camera, wider than its view.
        let spots: Vec<Vec2> = (0..60)
            .flat_map(|i| (0..50).map(move |k| Vec2::new(-30.0 + i as f32, -35.0 + k as f32)))
            .collect();
        let crowd = crowd_at(&spots);
        let camera = Camera {
            eye: Vec3::new(0.0, 1.5, 10.0),
            target: Vec3::new(2.0, 1.0, 0.0),
            fov_y: 50f32.to_radians(),
        };
        // Nothing is too small to draw: only the frustum decides.
        let lod = LodSettings {
            far_pixels: 0.0,
            ..LodSettings::default()
        };
        let frame = Frame::new(ctx, &crowd, lod);
        let t = 0.4;
        let (drawn, _) = frame.draw(t, &camera);
        let mut gpu: Vec<u32> = drawn.concat();
        gpu.sort_unstable();
        let before = gpu.len();
        gpu.dedup();
        assert_eq!(gpu.len(), before, "an agent is listed once");

        let radius = BodyBoxes::of_crowd(&crowd).radius();
        let planes = lod::frustum_planes(view_proj(&camera));
        let (mut inside, mut across, mut outside, mut borderline) = (0, 0, 0, 0);
        for (i, c) in centers(&crowd, t).into_iter().enumerate() {
            let nearest = planes
                .iter()
                .map(|p| p.truncate().dot(c) + p.w)
                .fold(f32::INFINITY, f32::min);
            if (nearest + radius).abs() < 1e-3 {
                borderline += 1;
                continue;
            }
            let want = lod::sphere_in_frustum(&planes, c, radius);
            let got = gpu.binary_search(&(i as u32)).is_ok();
            assert_eq!(
                got, want,
                "agent {i} at {c}: nearest plane {nearest} m, radius {radius}"
            );
            match (want, nearest >= 0.0) {
                (true, true) => inside += 1,
                (true, false) => across += 1,
                (false, _) => outside += 1,
            }
        }
        eprintln!("{inside} inside, {across} across, {outside} outside, {borderline} borderline");
        assert!(
            inside > 100 && across > 20 && outside > 500,
            "the grid tests every case"
        );
        assert!(borderline < 5);
    });
}

#[test]
fn levels_follow_their_pixel_thresholds_with_hysteresis() {
    common::gpu_test(|ctx| {
        // A line of agents going away from the camera, from near to hidden: the humanoid's
        // boxes at the default levels, and CesiumMan's mesh at a mesh's.
        let spots: Vec<Vec2> = (0..400)
            .map(|k| Vec2::new(0.3 * (k % 3) as f32, 4.0 - 0.8 * k as f32))
            .collect();
        let crowd = crowd_at(&spots);
        let settings = LodSettings {
            far_pixels: 4.0,
            ..LodSettings::default()
        };
        levels_follow(ctx, &crowd, &BodyBoxes::of_crowd(&crowd), settings);
        let path = common::repo_path("tests/data/gltf/CesiumMan.glb");
        let men = crowd_of(&path, &spots);
        let mesh = crowd::asset::mesh::load(&path, men.skeleton()).unwrap();
        let settings = LodSettings {
            far_pixels: 4.0,
            ..LodSettings::MESH
        };
        levels_follow(
            ctx,
            &men,
            &BodyBoxes::of_crowd(&men).with_mesh(mesh),
            settings,
        );
    });
}

/// The cull pass's levels for `crowd` drawn as `bodies` from two cameras, against the CPU's
/// rule.
fn levels_follow(ctx: &GpuContext, crowd: &Crowd, bodies: &BodyBoxes, settings: LodSettings) {
    let frame = Frame::with_bodies(ctx, crowd, bodies, settings);
    let radius = bodies.radius();
    let t = 0.2;
    let cs = centers(crowd, t);
    let camera_at = |z: f32| Camera {
        eye: Vec3::new(0.3, 1.6, z),
        target: Vec3::new(0.3, 1.0, z - 50.0),
        fov_y: 50f32.to_radians(),
    };
    let pixels = |camera: &Camera| -> Vec<f32> {
        let ppu = camera.pixels_per_unit(SIZE.1);
        cs.iter()
            .map(|&c| lod::projected_pixels(view_proj(camera), c, radius, ppu))
            .collect()
    };
    // Near a threshold or one of its hysteresis bands, f32 rounding may decide either way.
    let h = settings.hysteresis;
    let edges: Vec<f32> = [
        settings.near_pixels,
        settings.middle_pixels,
        settings.far_pixels,
    ]
    .iter()
    .flat_map(|&p| [p, p * (1.0 + h), p * (1.0 - h)])
    .collect();
    let borderline = |px: f32| edges.iter().any(|&e| (px - e).abs() < 1e-3 * e);

    let first = camera_at(10.0);
    let (drawn, levels) = frame.draw(t, &first);
    let px = pixels(&first);
    for (i, &level) in levels.iter().enumerate() {
        if !borderline(px[i]) {
            assert_eq!(
                level,
                settings.choose(None, px[i]),
                "agent {i}, {} px",
                px[i]
            );
        }
    }
    // Each agent is in its level's list, and hidden ones in none.
    for (i, &level) in levels.iter().enumerate() {
        for drawn_level in Level::DRAWN {
            let listed = drawn[drawn_level as usize]
                .binary_search(&(i as u32))
                .is_ok();
            assert_eq!(listed, level == drawn_level, "agent {i} at {level:?}");
        }
    }
    let count = |l: Level| levels.iter().filter(|&&x| x == l).count();
    eprintln!(
        "first frame: near {}, middle {}, far {}, hidden {}",
        count(Level::Near),
        count(Level::Middle),
        count(Level::Far),
        count(Level::Hidden)
    );
    assert!(Level::DRAWN.iter().all(|&l| count(l) > 0) && count(Level::Hidden) > 0);

    // The camera steps back 4 m: everyone shrinks a little. Agents that fell under a
    // threshold by less than the hysteresis keep their level; the others move on.
    let second = camera_at(14.0);
    let (_, moved) = frame.draw(t, &second);
    let px2 = pixels(&second);
    let (mut kept, mut changed) = (0, 0);
    for i in 0..levels.len() {
        if borderline(px[i]) || borderline(px2[i]) {
            continue;
        }
        let want = settings.choose(Some(levels[i]), px2[i]);
        assert_eq!(
            moved[i], want,
            "agent {i}: {} px, was {:?}",
            px2[i], levels[i]
        );
        if want != settings.level_of(px2[i]) {
            kept += 1;
        }
        if want != levels[i] {
            changed += 1;
        }
    }
    eprintln!("second frame: {kept} kept by hysteresis, {changed} changed level");
    assert!(
        kept > 0 && changed > 0,
        "the step tests both sides of the band"
    );
}

#[test]
fn the_level_rule_has_its_hysteresis_band() {
    let s = LodSettings::default();
    assert_eq!(s.level_of(s.near_pixels), Level::Near);
    assert_eq!(s.level_of(s.near_pixels * 0.99), Level::Middle);
    assert_eq!(s.level_of(s.far_pixels * 0.99), Level::Hidden);
    // Just under the near threshold, a near agent stays near; just over, a middle one stays
    // middle; past the band both move.
    let under = s.near_pixels * (1.0 - s.hysteresis / 2.0);
    let over = s.near_pixels * (1.0 + s.hysteresis / 2.0);
    assert_eq!(s.choose(Some(Level::Near), under), Level::Near);
    assert_eq!(s.choose(Some(Level::Middle), over), Level::Middle);
    assert_eq!(
        s.choose(Some(Level::Near), s.near_pixels * 0.85),
        Level::Middle
    );
    assert_eq!(
        s.choose(Some(Level::Middle), s.near_pixels * 1.15),
        Level::Near
    );
    // From far to near in one frame when the size jumps.
    assert_eq!(s.choose(Some(Level::Far), 1000.0), Level::Near);
    assert_eq!(s.choose(None, under), Level::Middle);
    assert!(LodSettings::ALL_NEAR.level_of(0.0) == Level::Near);
    assert!(LodSettings {
        near_pixels: 10.0,
        middle_pixels: 20.0,
        ..s
    }
    .check()
    .is_err());
}

#[test]
fn merged_boxes_enclose_the_bones_they_stand_for() {
    let (skeleton, clip): (_, Clip) = asset::load_clip(&asset::clip_path("walk"), None).unwrap();
    let bodies = BodyBoxes::new(&skeleton, &[clip], 1.0);
    let near = bodies.level(Level::Near).len();
    let middle = bodies.level(Level::Middle).len();
    let far = bodies.level(Level::Far).len();
    assert_eq!(near, 17);
    // Torso, head, and each limb's upper and lower part.
    assert_eq!(middle, 10, "{:?}", bodies.level(Level::Middle));
    assert_eq!(far, 2);
    // Every corner of every bone in the rest pose lies within the merged box of its joint or
    // of the joint it merged into, and within the radius of joint 0.
    let rest = skeleton.rest_pose();
    let mut model = Vec::new();
    for (j, joint) in skeleton.joints().iter().enumerate() {
        let local = rest[j].to_mat4();
        model.push(joint.parent.map_or(local, |p: usize| model[p] * local));
    }
    let root = model[0].w_axis.truncate();
    for corner in skeleton.bone_corners(&model) {
        assert!((corner - root).length() <= bodies.radius() + 1e-5);
        let in_some = bodies.level(Level::Middle).iter().any(|b| {
            let local = b.rotation.inverse()
                * (model[b.joint].inverse().transform_point3(corner) - b.center);
            (local.abs() - b.size / 2.0).max_element() <= 1e-4
        });
        assert!(in_some, "corner {corner} outside every merged box");
    }
}

#[test]
fn a_meshs_far_quad_stands_up_around_its_vertices() {
    let path = common::repo_path("tests/data/gltf/CesiumMan.glb");
    let (skeleton, clip): (_, Clip) = asset::load_clip(&path, None).unwrap();
    let mesh = crowd::asset::mesh::load(&path, &skeleton).unwrap();
    let bodies =
        BodyBoxes::new(&skeleton, std::slice::from_ref(&clip), 1.0).with_mesh(mesh.clone());
    let far = bodies.level(Level::Far);
    assert_eq!(far.len(), 1, "one impostor quad");
    let quad = far[0];
    // Every vertex of the first clip's first pose within the quad's height and, turned
    // whichever way, its half width from its vertical axis (the impostor's cells hold it).
    let pose = &crowd::anim::poses::model_poses(&skeleton, &clip, &[0.0])[0];
    let (positions, _) = crowd::anim::skinning::skin(&mesh, pose).unwrap();
    for p in positions {
        let local = quad.rotation.inverse()
            * (pose[quad.joint].inverse().transform_point3(p) - quad.center);
        let across = glam::Vec2::new(local.x, local.z).length();
        assert!(
            across <= quad.size.x / 2.0 + 1e-4,
            "vertex {p} {across} m across"
        );
        assert!(
            local.y.abs() <= quad.size.y / 2.0 + 1e-4,
            "vertex {p} {} m up",
            local.y
        );
    }
    // Upright in the model (CesiumMan's root turns Z up to Y), taller than wide.
    let up =
        (pose[quad.joint] * glam::Mat4::from_quat(quad.rotation)).transform_vector3(glam::Vec3::Y);
    assert!(up.normalize().y > 0.9, "{quad:?} leans: its y is {up}");
    assert!(quad.size.y > quad.size.x, "{quad:?}");
}
