// The skinning matrices of the agents the cull pass listed near and middle (the levels drawn
// as the mesh), once a frame before the draw: joint j's world matrix (from the animation pass)
// times its inverse bind matrix, so that the vertex shader blends four ready matrices instead
// of forming them per vertex (anim::skinning on the CPU). Dispatched indirectly, with the
// workgroups the cull pass counted; agents not drawn as the mesh are not skinned. Push
// constants are the cull pass's.

// include: cull_params.wgsl

struct Matrices { data: array<JointMatrix> }
struct AgentList { data: array<u32> }

var<immediate> params: CullParams;
@group(0) @binding(0) var<storage, read> matrices: Matrices;
@group(0) @binding(5) var<storage, read> visible: AgentList;
@group(0) @binding(6) var<storage, read> draw_args: DrawArgsList;
@group(0) @binding(9) var<storage, read> inverse_binds: Matrices;
@group(0) @binding(10) var<storage, read_write> skin_matrices: Matrices;

fn affine(rows: array<vec4<f32>, 3>) -> mat4x4<f32> {
    return transpose(mat4x4<f32>(rows[0], rows[1], rows[2], vec4<f32>(0.0, 0.0, 0.0, 1.0)));
}

@compute @workgroup_size(64)
fn skin(@builtin(global_invocation_id) id: vec3<u32>) {
    let near = draw_args.data[0].instance_count;
    let listed = near + draw_args.data[1].instance_count;
    let k = id.x / params.joint_count;
    if k >= listed {
        return;
    }
    // The near list, then the middle one (level 1's list starts agent_count slots on).
    var agent = visible.data[k];
    if k >= near {
        agent = visible.data[params.agent_count + k - near];
    }
    let j = id.x % params.joint_count;
    let index = agent * params.joint_count + j;
    let m = transpose(affine(matrices.data[index].rows) * affine(inverse_binds.data[j].rows));
    skin_matrices.data[index].rows[0] = m[0];
    skin_matrices.data[index].rows[1] = m[1];
    skin_matrices.data[index].rows[2] = m[2];
}
