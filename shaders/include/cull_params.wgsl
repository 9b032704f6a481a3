// The cull pass's push constants (render::layout::CullParams) and the draw arguments it
// writes, which the skin pass shares (`// include: cull_params.wgsl`).

struct CullParams {
    view_proj: mat4x4<f32>,
    agent_count: u32,
    joint_count: u32,
    radius: f32,
    pixels_per_unit: f32,
    near_pixels: f32,
    middle_pixels: f32,
    far_pixels: f32,
    hysteresis: f32,
    // Indices a far body takes in the far level's one draw.
    far_indices: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

// VkDrawIndexedIndirectCommand.
struct GpuDrawArgs {
    index_count: u32,
    instance_count: u32,
    first_index: u32,
    vertex_offset: i32,
    first_instance: u32,
}
struct DrawArgsList { data: array<GpuDrawArgs, 3> }
