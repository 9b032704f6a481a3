// Draws the crowd: the boxes of each agent's level of detail (one indirect draw a level, one
// instance a body of the agents the cull pass listed for it, 8 vertices a box), lit and placed
// by the animation pass's world matrices, the obstacles' walls as boxes, and the ground as a two-colour checker
// on the crowd's square, set in darker surroundings. Colours come from src/render/scene.rs.
// Layouts are defined once in Rust (src/render/layout); a test checks these against them.

struct DrawParams {
    view_proj: mat4x4<f32>,
    // xyz: unit direction towards the light; w: ambient light.
    light: vec4<f32>,
    joint_count: u32,
    ground_size: f32,
    checker_size: f32,
    first_box: u32,
    visible_offset: u32,
    level: u32,
    show_levels: u32,
    far_vertices: u32,
    // xyz: the camera's position (impostors turn to face it).
    eye: vec4<f32>,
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
    mesh_color: vec4<f32>,
}

struct GpuMeshVertex {
    position: vec3<f32>,
    u: f32,
    normal: vec3<f32>,
    v: f32,
    joints: vec4<u32>,
    weights: vec4<f32>,
}

struct MeshVertices { data: array<GpuMeshVertex> }

struct Matrices { data: array<JointMatrix> }
struct Bones { data: array<GpuBone> }
struct Tints { data: array<vec4<f32>> }
struct AgentList { data: array<u32> }

var<immediate> params: DrawParams;
@group(0) @binding(0) var<storage, read> matrices: Matrices;
@group(0) @binding(1) var<storage, read> bones: Bones;
@group(0) @binding(2) var<storage, read> tints: Tints;
@group(0) @binding(3) var<storage, read> palette: Palette;
// Obstacle walls, in world space (their `joint` unused).
@group(0) @binding(4) var<storage, read> walls: Bones;
// The agents of each level, listed by the cull pass.
@group(0) @binding(5) var<storage, read> visible: AgentList;
// A skinned mesh.
@group(0) @binding(8) var<storage, read> mesh_vertices: MeshVertices;
// Each agent's skinning matrices, written by the skin pass (shaders/skin.wgsl).
@group(0) @binding(10) var<storage, read> skin_matrices: Matrices;
@group(1) @binding(0) var base_texture: texture_2d<f32>;
@group(1) @binding(1) var base_sampler: sampler;

// Colours of the levels near, middle and far, with --lod-colors.
const LEVEL_COLORS: array<vec3<f32>, 3> = array<vec3<f32>, 3>(
    vec3<f32>(0.25, 0.75, 0.30), vec3<f32>(0.95, 0.80, 0.20), vec3<f32>(0.85, 0.25, 0.25),
);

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
    let agent = visible.data[params.visible_offset + instance];
    let bone = bones.data[params.first_box + vertex / 8u];
    let c = vertex % 8u;
    let rows = matrices.data[agent * params.joint_count + bone.joint].rows;
    let world_from_joint = transpose(mat4x4<f32>(rows[0], rows[1], rows[2], vec4<f32>(0.0, 0.0, 0.0, 1.0)));
    let local = bone.center + rotate(bone.rotation, corner(c) * bone.size);
    let world = world_from_joint * vec4<f32>(local, 1.0);
    let face_normal = rotate(bone.rotation, CORNER_NORMALS[c]);
    let normal = normalize((world_from_joint * vec4<f32>(face_normal, 0.0)).xyz);
    let diffuse = max(dot(normal, params.light.xyz), 0.0);
    let light = params.light.w + (1.0 - params.light.w) * diffuse;
    var out: BoneOut;
    out.clip = params.view_proj * world;
    var color = bone.color.rgb * tints.data[agent].rgb;
    if params.show_levels != 0u {
        color = LEVEL_COLORS[params.level];
    }
    out.color = color * light;
    return out;
}

// The far level, all its bodies in one instance: each box of a body (trunk, legs) as an
// upright quad turned to the camera, the box's height and its greater width, at the box's
// centre (the box's axes are the model's at rest, y up); 4
// vertices a quad, counter-clockwise from the lower left, indexed 0 1 2, 0 2 3, and a body's
// quads numbered after the previous body's (render::draw::far_indices). Lit as a face towards
// the camera.
@vertex
fn impostor_vertex(@builtin(vertex_index) vertex: u32, @builtin(instance_index) instance: u32) -> BoneOut {
    let body_vertex = vertex % params.far_vertices;
    let agent = visible.data[params.visible_offset + vertex / params.far_vertices];
    let bone = bones.data[params.first_box + body_vertex / 4u];
    let c = body_vertex % 4u;
    let rows = matrices.data[agent * params.joint_count + bone.joint].rows;
    let world_from_joint = transpose(mat4x4<f32>(rows[0], rows[1], rows[2], vec4<f32>(0.0, 0.0, 0.0, 1.0)));
    let center = (world_from_joint * vec4<f32>(bone.center, 1.0)).xyz;
    let scale = length(world_from_joint[1].xyz);
    let toward_eye = vec3<f32>(params.eye.x - center.x, 0.0, params.eye.z - center.z);
    let facing = normalize(select(toward_eye, vec3<f32>(0.0, 0.0, 1.0), dot(toward_eye, toward_eye) < 1e-8));
    let right = vec3<f32>(facing.z, 0.0, -facing.x);
    let corner = vec2<f32>(select(-0.5, 0.5, c == 1u || c == 2u), select(-0.5, 0.5, c >= 2u));
    let width = max(bone.size.x, bone.size.z);
    let world = center + (right * corner.x * width + vec3<f32>(0.0, corner.y * bone.size.y, 0.0)) * scale;
    let diffuse = max(dot(facing, params.light.xyz), 0.0);
    let light = params.light.w + (1.0 - params.light.w) * diffuse;
    var color = bone.color.rgb * tints.data[agent].rgb;
    if params.show_levels != 0u {
        color = LEVEL_COLORS[params.level];
    }
    var out: BoneOut;
    out.clip = params.view_proj * vec4<f32>(world, 1.0);
    out.color = color * light;
    return out;
}

// A mesh's far level: one quad a body from its impostor atlas (render::impostor), turned to
// the camera about the vertical, showing the baked view nearest the eye's direction and the
// baked pose whose ankles are nearest the body's. The level's box is the quad (carried by
// joint 0 turned to the model's axes, y up); the IMPOSTOR_POSES boxes after it hold each
// pose's ankles (left in centre and joint, right in size and pad).
const TAU: f32 = 6.28318530717959;
const IMPOSTOR_VIEWS: u32 = 16u;
const IMPOSTOR_POSES: u32 = 4u;

struct CharacterOut {
    @builtin(position) clip: vec4<f32>,
    // In the atlas's colour half: the colour at uv, the normal at uv + (0, 0.5).
    @location(0) uv: vec2<f32>,
    @location(1) @interpolate(flat) tint: vec3<f32>,
    // The model's axes in the world, which turn the atlas's normals.
    @location(2) @interpolate(flat) axis_x: vec3<f32>,
    @location(3) @interpolate(flat) axis_y: vec3<f32>,
    @location(4) @interpolate(flat) axis_z: vec3<f32>,
    @location(5) @interpolate(flat) mesh_color: vec4<f32>,
}

@vertex
fn character_vertex(@builtin(vertex_index) vertex: u32) -> CharacterOut {
    let agent = visible.data[params.visible_offset + vertex / 4u];
    let quad = bones.data[params.first_box];
    let c = vertex % 4u;
    let carrier = affine(matrices.data[agent * params.joint_count + quad.joint].rows);
    let scale = length(carrier[1].xyz);
    let axis_x = normalize((carrier * vec4<f32>(rotate(quad.rotation, vec3<f32>(1.0, 0.0, 0.0)), 0.0)).xyz);
    let axis_y = normalize((carrier * vec4<f32>(rotate(quad.rotation, vec3<f32>(0.0, 1.0, 0.0)), 0.0)).xyz);
    let axis_z = normalize((carrier * vec4<f32>(rotate(quad.rotation, vec3<f32>(0.0, 0.0, 1.0)), 0.0)).xyz);
    let origin = carrier[3].xyz;
    let center = (carrier * vec4<f32>(quad.center, 1.0)).xyz;
    let toward_eye = vec3<f32>(params.eye.x - center.x, 0.0, params.eye.z - center.z);
    let facing = normalize(select(toward_eye, vec3<f32>(0.0, 0.0, 1.0), dot(toward_eye, toward_eye) < 1e-8));
    let right = vec3<f32>(facing.z, 0.0, -facing.x);
    // The view: the eye's direction about the model's vertical.
    let azimuth = atan2(dot(facing, axis_x), dot(facing, axis_z));
    let steps = i32(round(azimuth / (TAU / f32(IMPOSTOR_VIEWS))));
    let view = u32((steps + i32(IMPOSTOR_VIEWS)) % i32(IMPOSTOR_VIEWS));
    // The pose: ankles nearest the body's, in the quad's frame.
    let in_frame = mat3x3<f32>(axis_x, axis_y, axis_z);
    let left = bones.data[params.first_box + 1u].joint;
    let right_ankle = bones.data[params.first_box + 1u].pad;
    let body_left = (affine(matrices.data[agent * params.joint_count + left].rows)[3].xyz - origin) * in_frame / scale;
    let body_right = (affine(matrices.data[agent * params.joint_count + right_ankle].rows)[3].xyz - origin) * in_frame / scale;
    var pose = 0u;
    var nearest = 1e30;
    for (var p = 0u; p < IMPOSTOR_POSES; p++) {
        let key = bones.data[params.first_box + 1u + p];
        let d = dot(key.center - body_left, key.center - body_left) + dot(key.size - body_right, key.size - body_right);
        if d < nearest {
            nearest = d;
            pose = p;
        }
    }
    let corner = vec2<f32>(select(-0.5, 0.5, c == 1u || c == 2u), select(-0.5, 0.5, c >= 2u));
    let world = center + (right * corner.x * quad.size.x + vec3<f32>(0.0, corner.y * quad.size.y, 0.0)) * scale;
    var tint = tints.data[agent].rgb;
    if params.show_levels != 0u {
        tint = LEVEL_COLORS[params.level];
    }
    var out: CharacterOut;
    out.clip = params.view_proj * vec4<f32>(world, 1.0);
    out.uv = vec2<f32>(
        (f32(view) + corner.x + 0.5) / f32(IMPOSTOR_VIEWS),
        (f32(pose) + 0.5 - corner.y) / f32(2u * IMPOSTOR_POSES),
    );
    out.tint = tint;
    out.axis_x = axis_x;
    out.axis_y = axis_y;
    out.axis_z = axis_z;
    out.mesh_color = palette.mesh_color;
    return out;
}

@fragment
fn character_fragment(in: CharacterOut) -> @location(0) vec4<f32> {
    // Both halves sampled before any discard, in uniform control flow.
    let color = textureSample(base_texture, base_sampler, in.uv);
    let encoded = textureSample(base_texture, base_sampler, in.uv + vec2<f32>(0.0, 0.5));
    if color.a < 0.5 {
        discard;
    }
    let n = encoded.xyz / encoded.a * 2.0 - vec3<f32>(1.0);
    let normal = normalize(in.axis_x * n.x + in.axis_y * n.y + in.axis_z * n.z);
    let diffuse = max(dot(normal, params.light.xyz), 0.0);
    let light = params.light.w + (1.0 - params.light.w) * diffuse;
    var base = vec4<f32>(color.rgb / color.a, 1.0) * in.mesh_color;
    if params.show_levels != 0u {
        base = vec4<f32>(1.0);
    }
    return vec4<f32>(base.rgb * in.tint * light, 1.0);
}

fn affine(rows: array<vec4<f32>, 3>) -> mat4x4<f32> {
    return transpose(mat4x4<f32>(rows[0], rows[1], rows[2], vec4<f32>(0.0, 0.0, 0.0, 1.0)));
}

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    // The tint (or the level's colour) times the light, which the texture multiplies.
    @location(1) shade: vec3<f32>,
    // The palette's mesh colour, read once a vertex rather than a fragment (as the ground's).
    @location(2) @interpolate(flat) mesh_color: vec4<f32>,
}

struct Skinned {
    position: vec3<f32>,
    normal: vec3<f32>,
}

// Linear blend skinning of a mesh vertex by agent's skinning matrices, joint matrices times
// inverse bind matrices (anim::skinning on the CPU).
fn skinned(agent: u32, v: GpuMeshVertex) -> Skinned {
    var skin = mat4x4<f32>(vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0));
    for (var k = 0u; k < 4u; k++) {
        let w = v.weights[k];
        if w > 0.0 {
            skin += affine(skin_matrices.data[agent * params.joint_count + v.joints[k]].rows) * w;
        }
    }
    return Skinned((skin * vec4<f32>(v.position, 1.0)).xyz, normalize((skin * vec4<f32>(v.normal, 0.0)).xyz));
}

struct SkinnedVertices { data: array<vec4<f32>> }
// Test mode only (DrawPass::skinned_positions): one agent's skinned vertex positions.
@group(0) @binding(11) var<storage, read_write> skinned_positions: SkinnedVertices;

// Writes agent `params.visible_offset`'s skinned positions, as mesh_vertex makes them.
@compute @workgroup_size(64)
fn skin_vertices(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= arrayLength(&mesh_vertices.data) {
        return;
    }
    let s = skinned(params.visible_offset, mesh_vertices.data[id.x]);
    skinned_positions.data[id.x] = vec4<f32>(s.position, 1.0);
}

// A vertex of an agent's skinned mesh (near and middle levels).
@vertex
fn mesh_vertex(@builtin(vertex_index) vertex: u32, @builtin(instance_index) instance: u32) -> MeshOut {
    let agent = visible.data[params.visible_offset + instance];
    let v = mesh_vertices.data[vertex];
    let s = skinned(agent, v);
    let world = vec4<f32>(s.position, 1.0);
    let normal = s.normal;
    let diffuse = max(dot(normal, params.light.xyz), 0.0);
    let light = params.light.w + (1.0 - params.light.w) * diffuse;
    var tint = tints.data[agent].rgb;
    if params.show_levels != 0u {
        tint = LEVEL_COLORS[params.level];
    }
    var out: MeshOut;
    out.clip = params.view_proj * world;
    out.uv = vec2<f32>(v.u, v.v);
    out.shade = tint * light;
    out.mesh_color = palette.mesh_color;
    return out;
}

@fragment
fn mesh_fragment(in: MeshOut) -> @location(0) vec4<f32> {
    var base = textureSample(base_texture, base_sampler, in.uv) * in.mesh_color;
    if params.show_levels != 0u {
        base = vec4<f32>(1.0);
    }
    return vec4<f32>(base.rgb * in.shade, 1.0);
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
    // The palette's ground colours, read once a vertex: read from the storage buffer for
    // every fragment, they took lavapipe 22 of a 1280x720 frame's 39 ms.
    @location(1) @interpolate(flat) light: vec4<f32>,
    @location(2) @interpolate(flat) dark: vec4<f32>,
    @location(3) @interpolate(flat) surroundings: vec4<f32>,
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
    out.light = palette.ground_light;
    out.dark = palette.ground_dark;
    out.surroundings = palette.surroundings;
    return out;
}

@fragment
fn ground_fragment(in: GroundOut) -> @location(0) vec4<f32> {
    let half = params.ground_size * 0.5;
    if abs(in.ground.x) > half || abs(in.ground.y) > half {
        return in.surroundings;
    }
    let cell = vec2<i32>(floor((in.ground + vec2<f32>(half)) / params.checker_size));
    if ((cell.x + cell.y) & 1) == 0 {
        return in.light;
    }
    return in.dark;
}
