//! The WGSL in shaders/animate.wgsl and shaders/draw.wgsl agrees with the layout defined once
//! in src/render/layout, read from the shaders with naga's module reflection: struct sizes
//! and member offsets, storage bindings by name and number, entry point names, and the
//! interpolation mode codes.

use std::mem::{offset_of, size_of};

use crowd::render::layout::{
    animate, draw, motion, simulation, ContactDispatches, CullParams, DrawParams, GpuAgent,
    GpuBone, GpuClip, GpuContact, GpuDrawArgs, GpuGaitClip, GpuGroup, GpuMeshVertex,
    GpuMotionState, GpuObstacleVertex, GpuOrcaAgent, GpuPose, GpuProgress, GpuStatus, GpuWave,
    JointMatrix, MotionParams, Palette, Params, SimParams,
};
use crowd::vk::descriptors::{Binding, EntryUses};

include!(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders/compose.rs"));

/// A pass's shader as build.rs compiles it (shaders/compose.rs).
fn shader(name: &str) -> naga::Module {
    let dir = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders"));
    let (source, _) = compose_shader(dir, name).unwrap();
    naga::front::wgsl::parse_str(&source).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Every `var<storage>` of the shader as (binding, name), in binding order; all in group 0.
fn storage_bindings(module: &naga::Module) -> Vec<(u32, String)> {
    let mut found: Vec<(u32, String)> = module
        .global_variables
        .iter()
        .filter(|(_, v)| matches!(v.space, naga::AddressSpace::Storage { .. }))
        .map(|(_, v)| {
            let b = v.binding.as_ref().expect("storage variables are bound");
            assert_eq!(b.group, 0, "{:?} is in group {}", v.name, b.group);
            (b.binding, v.name.clone().unwrap_or_default())
        })
        .collect();
    found.sort();
    found
}

fn rust_bindings(list: &[Binding]) -> Vec<(u32, String)> {
    let mut list: Vec<(u32, String)> = list.iter().map(|b| (b.index, b.name.to_string())).collect();
    list.sort();
    list
}

fn entry_points(module: &naga::Module) -> Vec<String> {
    module.entry_points.iter().map(|e| e.name.clone()).collect()
}

/// Asserts that `module` has the compute entry point `entry` with workgroups of `size`.
fn assert_workgroup(module: &naga::Module, entry: &std::ffi::CStr, size: u32) {
    let name = entry.to_str().unwrap();
    let e = module
        .entry_points
        .iter()
        .find(|e| e.name == name)
        .unwrap_or_else(|| panic!("no entry point {name} in {:?}", entry_points(module)));
    assert_eq!(e.workgroup_size, [size, 1, 1], "{name}");
}

#[test]
fn bindings_match_the_wgsl_by_name_and_number() {
    assert_eq!(
        storage_bindings(&shader("animate.wgsl")),
        rust_bindings(&animate::BINDINGS)
    );
    assert_eq!(
        storage_bindings(&shader("draw.wgsl")),
        rust_bindings(&draw::BINDINGS)
    );
    assert_eq!(
        storage_bindings(&shader("motion.wgsl")),
        rust_bindings(&motion::BINDINGS)
    );
    assert_eq!(
        storage_bindings(&shader("cull.wgsl")),
        rust_bindings(&draw::CULL_BINDINGS)
    );
    assert_eq!(
        storage_bindings(&shader("skin.wgsl")),
        rust_bindings(&draw::SKIN_BINDINGS)
    );
    for pass in ["orca.wgsl", "step.wgsl"] {
        assert_eq!(
            storage_bindings(&shader(pass)),
            rust_bindings(&simulation::BINDINGS),
            "{pass}"
        );
    }
}

#[test]
fn entry_points_exist_with_the_workgroup_size() {
    // The agent shape's entry point is made for each skeleton, unrolled or looped: here the
    // shipped humanoid's.
    let dir = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders"));
    let (source, _) = compose_shader(dir, "animate.wgsl").unwrap();
    let (skeleton, _) = crowd::asset::load_clip(&crowd::asset::clip_path("walk"), None).unwrap();
    for unrolled in [true, false] {
        let entry =
            crowd::render::animate::agent_entry_point(&skeleton.parent_indices(), None, unrolled);
        let module = naga::front::wgsl::parse_str(&format!("{source}\n{entry}")).unwrap();
        for entry in [animate::AGENT_ENTRY, animate::JOINT_ENTRY] {
            assert_workgroup(&module, entry, animate::WORKGROUP_SIZE);
        }
    }
    let module = shader("draw.wgsl");
    for entry in draw::ENTRY_POINTS {
        let name = entry.to_str().unwrap();
        assert!(
            entry_points(&module).iter().any(|e| e == name),
            "no entry point {name} in {:?}",
            entry_points(&module)
        );
    }
}

#[test]
fn interpolation_mode_codes_match_the_wgsl_constants() {
    let module = shader("animate.wgsl");
    for (name, mode) in animate::MODE_CONSTANTS {
        let (_, constant) = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no constant {name} in animate.wgsl"));
        let value = match module.global_expressions[constant.init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => v,
            ref other => panic!("{name} is not a u32 literal: {other:?}"),
        };
        assert_eq!(value, mode.code(), "{name}");
    }
    // The same small-angle threshold as the CPU reference.
    let (_, dot) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some("SLERP_NLERP_DOT"))
        .expect("SLERP_NLERP_DOT in the shared shader");
    match module.global_expressions[dot.init] {
        naga::Expression::Literal(naga::Literal::F32(v)) => {
            assert_eq!(v, crowd::anim::interp::SLERP_NLERP_DOT)
        }
        ref other => panic!("SLERP_NLERP_DOT is not an f32 literal: {other:?}"),
    }
}

/// Size and member (name, offset) pairs of a struct in the shader.
fn wgsl_struct(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    let ty = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name} in the shader"))
        .1;
    match &ty.inner {
        naga::TypeInner::Struct { members, span } => (
            *span,
            members
                .iter()
                .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                .collect(),
        ),
        other => panic!("{name} is not a struct: {other:?}"),
    }
}

macro_rules! assert_layout {
    ($module:expr, $ty:ty, [$($field:ident),* $(,)?]) => {{
        let name = stringify!($ty);
        let (size, members) = wgsl_struct($module, name);
        assert_eq!(size as usize, size_of::<$ty>(), "size of {name}");
        let rust: Vec<(String, u32)> = vec![$((stringify!($field).to_string(), offset_of!($ty, $field) as u32)),*];
        assert_eq!(members, rust, "members and offsets of {name}");
    }};
}

#[test]
fn wgsl_structs_match_the_rust_layout() {
    let module = shader("animate.wgsl");
    assert_layout!(
        &module,
        Params,
        [time, agent_count, joint_count, ground_size]
    );
    assert_layout!(&module, GpuClip, [first_key, key_count, looping, duration]);
    assert_layout!(&module, GpuPose, [rotation, translation, scale]);
    assert_layout!(
        &module,
        GpuAgent,
        [
            start,
            direction,
            half_heading,
            clip,
            time_offset,
            rate,
            speed,
            scale,
            from_clip,
            from_time_offset,
            from_rate,
            blend_start,
            blend_duration
        ]
    );
    assert_layout!(&module, JointMatrix, [rows]);
}

#[test]
fn draw_wgsl_structs_match_the_rust_layout() {
    let module = shader("draw.wgsl");
    assert_layout!(
        &module,
        DrawParams,
        [
            view_proj,
            light,
            joint_count,
            ground_size,
            checker_size,
            first_box,
            visible_offset,
            level,
            show_levels,
            far_vertices,
            eye
        ]
    );
    assert_layout!(
        &module,
        GpuBone,
        [center, joint, size, pad, rotation, color]
    );
    assert_layout!(
        &module,
        Palette,
        [ground_light, ground_dark, surroundings, mesh_color]
    );
    assert_layout!(
        &module,
        GpuMeshVertex,
        [position, u, normal, v, joints, weights]
    );
    assert_layout!(&module, JointMatrix, [rows]);
}

#[test]
fn cull_wgsl_matches_the_rust_layout() {
    // The skin pass takes the cull pass's push constants.
    let skin = shader("skin.wgsl");
    assert!(skin
        .entry_points
        .iter()
        .any(|e| e.name == draw::SKIN_ENTRY.to_str().unwrap()));
    let module = shader("cull.wgsl");
    for pass in [&skin, &module] {
        assert_layout!(
            pass,
            CullParams,
            [
                view_proj,
                agent_count,
                joint_count,
                radius,
                pixels_per_unit,
                near_pixels,
                middle_pixels,
                far_pixels,
                hysteresis,
                far_indices,
                pad0,
                pad1,
                pad2
            ]
        );
    }
    assert_layout!(
        &module,
        GpuDrawArgs,
        [
            index_count,
            instance_count,
            first_index,
            vertex_offset,
            first_instance
        ]
    );
    assert_workgroup(&module, draw::CULL_ENTRY, draw::CULL_WORKGROUP_SIZE);
    assert_workgroup(&module, draw::COMPACT_ENTRY, draw::COMPACT_WORKGROUP_SIZE);
    assert_workgroup(&module, draw::SCATTER_ENTRY, draw::CULL_WORKGROUP_SIZE);
    assert_eq!(
        constant(&module, "cull.wgsl", "BLOCK_AGENTS") as u32,
        draw::LIST_BLOCK_AGENTS
    );
    assert_eq!(
        constant(&module, "cull.wgsl", "COMPACT_THREADS") as u32,
        draw::COMPACT_WORKGROUP_SIZE
    );
    for (name, level) in draw::LEVEL_CONSTANTS {
        let (_, constant) = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no constant {name} in cull.wgsl"));
        match module.global_expressions[constant.init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => {
                assert_eq!(v, level.code(), "{name}")
            }
            ref other => panic!("{name} is not a u32 literal: {other:?}"),
        }
    }
}

#[test]
fn joint_matrix_round_trips_an_affine_matrix() {
    let m = glam::Mat4::from_scale_rotation_translation(
        glam::Vec3::splat(1.1),
        glam::Quat::from_rotation_y(0.3),
        glam::Vec3::new(1.0, 2.0, 3.0),
    );
    assert_eq!(JointMatrix::from_mat4(&m).to_mat4(), m);
}

#[test]
fn motion_wgsl_matches_the_rust_layout() {
    let module = shader("motion.wgsl");
    assert_layout!(
        &module,
        MotionParams,
        [
            dt,
            agent_count,
            joint_count,
            gait_count,
            standing,
            min_rate,
            max_rate,
            max_speed,
            acceleration,
            turn_rate,
            release,
            wave_period,
            left_ankle,
            right_ankle,
            step_index,
            pad0
        ]
    );
    assert_layout!(
        &module,
        GpuMotionState,
        [position, heading, speed, phase, time, left_step, right_step, left_lock, right_lock]
    );
    assert_layout!(
        &module,
        GpuGaitClip,
        [clip, speed, duration, stance, left_down, right_down, synced, pad]
    );
    assert_layout!(&module, GpuWave, [peak, phase, radius, sense]);
    assert_layout!(&module, GpuClip, [first_key, key_count, looping, duration]);
    assert_layout!(&module, GpuPose, [rotation, translation, scale]);
    for entry in motion::ENTRY_POINTS {
        assert_workgroup(&module, entry, motion::WORKGROUP_SIZE);
    }
}

#[test]
fn shared_constants_match_the_rust() {
    let module = shader("motion.wgsl");
    let f32_constant = |name: &str| constant(&module, "motion.wgsl", name);
    assert_eq!(f32_constant("REACH_MARGIN"), crowd::anim::ik::REACH_MARGIN);
    assert_eq!(f32_constant("MAX_HOLD"), crowd::sim::motion::MAX_HOLD);
    assert_eq!(
        f32_constant("TURN_FULL_SPEED"),
        crowd::sim::motion::TURN_FULL_SPEED
    );
    use crowd::sim::motion as m;
    for (name, value) in [
        ("STEP_AFTER", m::STEP_AFTER),
        ("HOLD_FADE", m::HOLD_FADE),
        ("STEP_TIME", m::STEP_TIME),
        ("STEP_LIFT", m::STEP_LIFT),
        ("STEP_LOOK_EVERY", m::STEP_LOOK_EVERY as f32),
        ("STEP_LOOK_GROUP", m::STEP_LOOK_GROUP as f32),
    ] {
        assert_eq!(f32_constant(name), value, "{name}");
    }
}

/// A named constant of a shader module, as f32 (f32 and u32 literals).
fn constant(module: &naga::Module, file: &str, name: &str) -> f32 {
    let (_, c) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no constant {name} in {file}"));
    match module.global_expressions[c.init] {
        naga::Expression::Literal(naga::Literal::F32(v)) => v,
        naga::Expression::Literal(naga::Literal::U32(v)) => v as f32,
        ref other => panic!("{name} in {file} is not a literal: {other:?}"),
    }
}

#[test]
fn simulation_constants_match_the_rust() {
    use crowd::sim::{density, scenario};
    let orca = shader("orca.wgsl");
    let step = shader("step.wgsl");
    let in_orca = [
        ("AHEAD_RADIUS", density::AHEAD_RADIUS),
        ("WEIDMANN_GAMMA", density::WEIDMANN_GAMMA),
        ("JAM_DENSITY", density::JAM_DENSITY),
        ("MOVING", density::MOVING),
        ("MIN_VISIBLE", density::MIN_VISIBLE),
        ("SAMPLE_RINGS", density::SAMPLE_RINGS as f32),
        ("SAMPLE_RAYS", density::SAMPLE_RAYS as f32),
        ("PERSONAL_SPACE_GIVE", scenario::PERSONAL_SPACE_GIVE),
        ("TOGETHER", scenario::TOGETHER),
        ("ONCOMING", scenario::ONCOMING),
        ("QUEUE_TIE", scenario::QUEUE_TIE),
        ("MAX_NEIGHBORS", crowd::sim::orca::MAX_NEIGHBORS as f32),
        ("MAX_EDGES", crowd::sim::orca::MAX_EDGES as f32),
    ];
    for (name, value) in in_orca {
        assert_eq!(constant(&orca, "orca.wgsl", name), value, "{name}");
    }
    let in_step = [
        ("SIDESTEP_AFTER", scenario::SIDESTEP_AFTER),
        ("SIDESTEP_FOR", scenario::SIDESTEP_FOR),
        ("SIDESTEP_PROBE", scenario::SIDESTEP_PROBE),
        ("SLOW", scenario::SLOW),
        ("WAYPOINT_REACH", scenario::WAYPOINT_REACH),
        ("PERTURBATION", scenario::PERTURBATION),
        ("HEADING_AHEAD", scenario::HEADING_AHEAD),
        ("CLEARANCE_SLACK", crowd::sim::obstacles::CLEARANCE_SLACK),
    ];
    for (name, value) in in_step {
        assert_eq!(constant(&step, "step.wgsl", name), value, "{name}");
    }
}

#[test]
fn simulation_wgsl_matches_the_rust_layout() {
    let module = shader("orca.wgsl");
    let step = shader("step.wgsl");
    for m in [&module, &step] {
        assert_layout!(
            m,
            SimParams,
            [
                agent_count,
                vertex_count,
                table_mask,
                max_neighbors,
                cell,
                time_horizon,
                time_horizon_obst,
                dt,
                margin,
                keep_right_cos,
                keep_right_sin,
                time,
                step,
                pedestrian,
                sidestep_cos,
                sidestep_sin,
                grid_x,
                grid_z,
                grid_cell,
                grid_cols,
                grid_rows,
                grid_edges_at,
                grid_firsts_at,
                keep_right_oncoming,
                period_start,
                period_length
            ]
        );
        assert_layout!(
            m,
            GpuOrcaAgent,
            [position, velocity, preferred, radius, max_speed]
        );
        assert_layout!(
            m,
            GpuObstacleVertex,
            [point, unit_dir, convex, next, prev, pad]
        );
        assert_layout!(
            m,
            GpuProgress,
            [
                goal,
                leg_start,
                last,
                waypoint,
                flags,
                standing_until,
                sidestep_until,
                leg_time,
                leg_path,
                slow_for,
                stuck_for,
                speed,
                arrive,
                group,
                key,
                draws,
                legs,
                time_ratio_sum,
                path_ratio_sum,
                collisions,
                deepest,
                obstacle_hits,
                sidestep_side,
                steered,
                is_steered,
                pad
            ]
        );
        assert_layout!(
            m,
            GpuGroup,
            [kind, first, count, pad, min, max, stand, pause, pad2]
        );
        assert_layout!(m, GpuStatus, [done, finished_step, pushed, pad]);
        assert_layout!(m, GpuContact, [push, collisions, deepest, in_obstacle, pad]);
        assert_layout!(m, ContactDispatches, [agents, table, one]);
    }
    let entries = [
        (&module, simulation::CLEAR_ENTRY, simulation::WORKGROUP_SIZE),
        (&module, simulation::COUNT_ENTRY, simulation::WORKGROUP_SIZE),
        (&module, simulation::SCAN_ENTRY, simulation::SCAN_THREADS),
        (
            &module,
            simulation::SCATTER_ENTRY,
            simulation::WORKGROUP_SIZE,
        ),
        (
            &module,
            simulation::VELOCITIES_ENTRY,
            simulation::WORKGROUP_SIZE,
        ),
        (&step, simulation::PREFER_ENTRY, simulation::WORKGROUP_SIZE),
        (&step, simulation::ADVANCE_ENTRY, simulation::WORKGROUP_SIZE),
        (
            &step,
            simulation::CONTACTS_ENTRY,
            simulation::WORKGROUP_SIZE,
        ),
        (&step, simulation::APPLY_ENTRY, simulation::WORKGROUP_SIZE),
        (&step, simulation::GATE_ENTRY, 1),
        (&step, simulation::GOALS_ENTRY, simulation::WORKGROUP_SIZE),
        (
            &step,
            simulation::LEAD_BODIES_ENTRY,
            simulation::WORKGROUP_SIZE,
        ),
        (
            &step,
            simulation::FOLLOW_BODIES_ENTRY,
            simulation::WORKGROUP_SIZE,
        ),
        (
            &step,
            simulation::PLACE_BODIES_ENTRY,
            simulation::WORKGROUP_SIZE,
        ),
    ];
    for (m, entry, size) in entries {
        assert_workgroup(m, entry, size);
    }
    let u32_constant = |name: &str| {
        let (_, c) = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no constant {name} in orca.wgsl"));
        match module.global_expressions[c.init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => v as usize,
            ref other => panic!("{name} is not a u32 literal: {other:?}"),
        }
    };
    assert_eq!(
        u32_constant("MAX_NEIGHBORS"),
        crowd::sim::orca::MAX_NEIGHBORS
    );
    assert_eq!(u32_constant("MAX_EDGES"), crowd::sim::orca::MAX_EDGES);
    assert_eq!(
        u32_constant("MAX_LINES"),
        crowd::sim::orca::MAX_NEIGHBORS + crowd::sim::orca::MAX_EDGES
    );
    assert_eq!(
        u32_constant("SCAN_THREADS") as u32,
        simulation::SCAN_THREADS
    );
    for (name, value) in [
        ("FINAL_GOAL", simulation::FINAL_GOAL),
        ("WAYPOINTS", simulation::WAYPOINTS_GOAL),
        ("WANDER", simulation::WANDER_GOAL),
        ("DONE", simulation::DONE),
        ("REACHED_ANY", simulation::REACHED_ANY),
    ] {
        assert_eq!(u32_constant(name) as u32, value, "{name}");
    }
}

/// Each `*_SPV` constant's doc in src/render/shaders.rs as (shader file, entry points named).
fn documented_entry_points() -> Vec<(String, Vec<String>)> {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/src/render/shaders.rs"
    ))
    .unwrap();
    let mut found = Vec::new();
    let mut doc = String::new();
    for line in text.lines() {
        if let Some(d) = line.strip_prefix("///") {
            doc.push_str(d);
            continue;
        }
        if line.starts_with("pub const") && line.contains("_SPV") {
            let file = doc
                .split('`')
                .nth(1)
                .unwrap()
                .trim_start_matches("shaders/");
            let named = doc.split_once("entry point").unwrap().1;
            let names = named.split('`').skip(1).step_by(2).map(String::from);
            found.push((file.to_string(), names.collect()));
        }
        doc.clear();
    }
    found
}

#[test]
fn every_spirv_constant_names_its_shaders_entry_points() {
    let documented = documented_entry_points();
    assert_eq!(documented.len(), 7, "{documented:?}");
    for (file, mut named) in documented {
        let module = shader(&file);
        let mut entry_points: Vec<String> =
            module.entry_points.iter().map(|e| e.name.clone()).collect();
        entry_points.sort();
        named.sort();
        assert_eq!(named, entry_points, "src/render/shaders.rs on {file}");
    }
}

/// What `entry` of `module` reads (only) and writes of its storage buffers, by naga's
/// analysis, sorted by name.
fn analysed_uses(module: &naga::Module, entry: &str) -> (Vec<String>, Vec<String>) {
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(module)
    .unwrap();
    let index = module
        .entry_points
        .iter()
        .position(|e| e.name == entry)
        .unwrap_or_else(|| panic!("no entry point {entry}"));
    let function = info.get_entry_point(index);
    let (mut reads, mut writes) = (Vec::new(), Vec::new());
    for (handle, var) in module.global_variables.iter() {
        if !matches!(var.space, naga::AddressSpace::Storage { .. }) {
            continue;
        }
        let used = function[handle];
        let name = var.name.clone().unwrap_or_default();
        if used.contains(naga::valid::GlobalUse::WRITE) {
            writes.push(name);
        } else if !used.is_empty() {
            reads.push(name);
        }
    }
    reads.sort();
    writes.sort();
    (reads, writes)
}

fn declared(list: &[Binding]) -> Vec<String> {
    let mut names: Vec<String> = list.iter().map(|b| b.name.to_string()).collect();
    names.sort();
    names
}

fn assert_uses(module: &naga::Module, file: &str, uses: &EntryUses) {
    let entry = uses.entry.to_str().unwrap();
    let (reads, writes) = analysed_uses(module, entry);
    assert_eq!(
        (declared(uses.reads), declared(uses.writes)),
        (reads, writes),
        "{file} {entry}: the layout's (reads, writes) against the WGSL's"
    );
}

#[test]
fn every_compute_entry_point_declares_what_its_wgsl_reads_and_writes() {
    let passes: [(&str, &[EntryUses]); 6] = [
        ("animate.wgsl", &[animate::USES]),
        (
            "motion.wgsl",
            &[
                motion::STEER_USES,
                motion::STEP_USES,
                motion::POSE_USES,
                motion::POSE_ROOT_USES,
            ],
        ),
        (
            "orca.wgsl",
            &[
                simulation::CLEAR_USES,
                simulation::COUNT_USES,
                simulation::SCAN_USES,
                simulation::SCATTER_USES,
                simulation::VELOCITIES_USES,
            ],
        ),
        (
            "step.wgsl",
            &[
                simulation::PREFER_USES,
                simulation::ADVANCE_USES,
                simulation::CONTACTS_USES,
                simulation::APPLY_USES,
                simulation::GATE_USES,
                simulation::GOALS_USES,
                simulation::LEAD_BODIES_USES,
                simulation::FOLLOW_BODIES_USES,
                simulation::PLACE_BODIES_USES,
            ],
        ),
        (
            "cull.wgsl",
            &[draw::CULL_USES, draw::COMPACT_USES, draw::CULL_SCATTER_USES],
        ),
        ("skin.wgsl", &[draw::SKIN_USES]),
    ];
    for (file, uses) in passes {
        let module = shader(file);
        let mut entries = entry_points(&module);
        let mut covered: Vec<String> = uses
            .iter()
            .map(|u| u.entry.to_str().unwrap().to_string())
            .collect();
        entries.sort();
        covered.sort();
        assert_eq!(
            covered, entries,
            "{file}: entry points without declared uses"
        );
        for u in uses {
            assert_uses(&module, file, u);
        }
    }
    // The agent entry point, as made for a skeleton in each of its forms, uses what the
    // joint entry point does.
    let dir = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders"));
    let (source, _) = compose_shader(dir, "animate.wgsl").unwrap();
    let (skeleton, _) = crowd::asset::load_clip(&crowd::asset::clip_path("walk"), None).unwrap();
    for (staged, unrolled) in [
        (None, true),
        (None, false),
        (Some(16), true),
        (Some(16), false),
    ] {
        let entry =
            crowd::render::animate::agent_entry_point(&skeleton.parent_indices(), staged, unrolled);
        let module = naga::front::wgsl::parse_str(&format!("{source}\n{entry}")).unwrap();
        // Unrolled, the parents are written into the code: the pass declares a read of them
        // that this form does not make.
        let reads: Vec<Binding> = animate::USES
            .reads
            .iter()
            .copied()
            .filter(|b| !unrolled || *b != animate::PARENTS)
            .collect();
        let agent = EntryUses {
            entry: animate::AGENT_ENTRY,
            reads: reads.leak(),
            ..animate::USES
        };
        assert_uses(&module, "animate.wgsl (agent entry point)", &agent);
    }
    // The draw pipelines only read, the test mode's skinning writes one buffer.
    let module = shader("draw.wgsl");
    assert_uses(&module, "draw.wgsl", &draw::SKINNED_USES);
    let mut read = Vec::new();
    for entry in draw::ENTRY_POINTS {
        let (reads, writes) = analysed_uses(&module, entry.to_str().unwrap());
        assert!(writes.is_empty(), "{entry:?} writes {writes:?}");
        read.extend(reads);
    }
    read.sort();
    read.dedup();
    assert_eq!(declared(&draw::DRAW_READS), read, "draw.wgsl");
}
