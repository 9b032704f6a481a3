//! The WGSL structs in shaders/animate.wgsl and shaders/draw.wgsl have the sizes and member offsets of the Rust
//! structs in src/gpu/layout.rs (read from the shader with naga's module reflection).

use std::mem::{offset_of, size_of};

use crowd::render::layout::{
    DrawParams, GpuAgent, GpuBone, GpuClip, GpuPose, JointMatrix, Palette, Params,
};

/// Size and member (name, offset) pairs of a struct in the shader.
fn wgsl_struct(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    let ty = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name} in animate.wgsl"))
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
    let source =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders/animate.wgsl"))
            .unwrap();
    let module = naga::front::wgsl::parse_str(&source).expect("animate.wgsl parses");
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
    let source =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders/draw.wgsl")).unwrap();
    let module = naga::front::wgsl::parse_str(&source).expect("draw.wgsl parses");
    assert_layout!(
        &module,
        DrawParams,
        [
            view_proj,
            light,
            bone_count,
            joint_count,
            ground_size,
            checker_size
        ]
    );
    assert_layout!(
        &module,
        GpuBone,
        [center, joint, size, pad, rotation, color]
    );
    assert_layout!(&module, Palette, [ground_light, ground_dark, surroundings]);
    assert_layout!(&module, JointMatrix, [rows]);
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
