// Draws the crowd: every bone of every agent as a lit box, read straight from the animation
// pass's world matrices, the obstacles' walls as boxes, and the ground as a two-colour checker
// on the crowd's square, set in darker surroundings. Colours come from src/render/scene.rs.
// Layouts are defined once in Rust (src/render/layout.rs); a test checks these against them.

struct DrawParams {
    view_proj: mat4x4<f32>,
    // xyz: unit direction towards the light; w: ambient light.
    light: vec4<f32>,
    bone_count: u32,
    joint_count: u32,
    ground_size: f32,
    checker_size: f32,
}

struct GpuBone {
    center: vec3<f32>,
    joint: u32,
    size: vec3<f32>,
    pad: u32,
    rotation: vec4<f32>,
    color: vec4<f32>,
}

struct Palette {
    ground_light: vec4<f32>,
    ground_dark: vec4<f32>,
    surroundings: vec4<f32>,
}

struct Matrices { data: array<JointMatrix> }
struct Bones { data: array<GpuBone> }
struct Tints { data: array<vec4<f32>> }

var<immediate> params: DrawParams;
@group(0) @binding(0) var<storage, read> matrices: Matrices;
@group(0) @binding(1) var<storage, read> bones: Bones;
@group(0) @binding(2) var<storage, read> tints: Tints;
@group(0) @binding(3) var<storage, read> palette: Palette;
// Obstacle walls, in world space (their `joint` unused).
@group(0) @binding(4) var<storage, read> walls: Bones;

struct BoneOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) color: vec3<f32>,
}

// Corner `c` (0..7) of the unit cube centred on the origin: bit 0 is x, bit 1 y, bit 2 z.
fn corner(c: u32) -> vec3<f32> {
    return vec3<f32>(f32(c & 1u), f32((c >> 1u) & 1u), f32((c >> 2u) & 1u)) - vec3<f32>(0.5);
}

// A box is drawn from its 8 corners with flat shading: each face's two triangles start at a
// corner of that face that starts no other face's (render::draw::BOX_INDICES), so that corner,
// the provoking vertex, carries the face's colour. CORNER_NORMALS[c] is the normal of the face
// corner c starts; corners 4 and 7 start none.
const CORNER_NORMALS: array<vec3<f32>, 8> = array<vec3<f32>, 8>(
    vec3<f32>(-1.0, 0.0, 0.0), vec3<f32>(1.0, 0.0, 0.0),
    vec3<f32>(0.0, 0.0, -1.0), vec3<f32>(0.0, 1.0, 0.0),
    vec3<f32>(0.0, 0.0, 1.0), vec3<f32>(0.0, -1.0, 0.0),
    vec3<f32>(0.0, 0.0, 1.0), vec3<f32>(0.0, 1.0, 0.0),
);

@vertex
fn bone_vertex(@builtin(vertex_index) vertex: u32, @builtin(instance_index) instance: u32) -> BoneOut {
    let agent = instance / params.bone_count;
    let bone = bones.data[instance % params.bone_count];
    let rows = matrices.data[agent * params.joint_count + bone.joint].rows;
    let world_from_joint = transpose(mat4x4<f32>(rows[0], rows[1], rows[2], vec4<f32>(0.0, 0.0, 0.0, 1.0)));
    let local = bone.center + rotate(bone.rotation, corner(vertex) * bone.size);
    let world = world_from_joint * vec4<f32>(local, 1.0);
    let face_normal = rotate(bone.rotation, CORNER_NORMALS[vertex]);
    let normal = normalize((world_from_joint * vec4<f32>(face_normal, 0.0)).xyz);
    let diffuse = max(dot(normal, params.light.xyz), 0.0);
    let light = params.light.w + (1.0 - params.light.w) * diffuse;
    var out: BoneOut;
    out.clip = params.view_proj * world;
    out.color = bone.color.rgb * tints.data[agent].rgb * light;
    return out;
}

// A wall box of the obstacles, lit as the bones are.
@vertex
fn wall_vertex(@builtin(vertex_index) vertex: u32, @builtin(instance_index) instance: u32) -> BoneOut {
    let wall = walls.data[instance];
    let world = wall.center + rotate(wall.rotation, corner(vertex) * wall.size);
    let normal = rotate(wall.rotation, CORNER_NORMALS[vertex]);
    let diffuse = max(dot(normal, params.light.xyz), 0.0);
    let light = params.light.w + (1.0 - params.light.w) * diffuse;
    var out: BoneOut;
    out.clip = params.view_proj * vec4<f32>(world, 1.0);
    out.color = wall.color.rgb * light;
    return out;
}

@fragment
fn bone_fragment(in: BoneOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.color, 1.0);
}

struct GroundOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ground: vec2<f32>,
}

// A quad three times the crowd's square, from six vertex indices.
@vertex
fn ground_vertex(@builtin(vertex_index) vertex: u32) -> GroundOut {
    let quad = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(-1.0, 1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(1.0, -1.0),
    );
    let p = quad[vertex] * params.ground_size * 1.5;
    var out: GroundOut;
    out.clip = params.view_proj * vec4<f32>(p.x, 0.0, p.y, 1.0);
    out.ground = p;
    return out;
}

@fragment
fn ground_fragment(in: GroundOut) -> @location(0) vec4<f32> {
    let half = params.ground_size * 0.5;
    if abs(in.ground.x) > half || abs(in.ground.y) > half {
        return palette.surroundings;
    }
    let cell = vec2<i32>(floor((in.ground + vec2<f32>(half)) / params.checker_size));
    if ((cell.x + cell.y) & 1) == 0 {
        return palette.ground_light;
    }
    return palette.ground_dark;
}
