// Each agent's skinning matrices for its mesh, once a frame before the draw: joint j's world
// matrix (from the animation pass) times its inverse bind matrix, so that the vertex shader
// blends four ready matrices instead of forming them per vertex (anim::skinning on the CPU).
// Push constants are the cull pass's, of which it reads the counts.

// include: cull_params.wgsl

struct Matrices { data: array<JointMatrix> }

var<immediate> params: CullParams;
@group(0) @binding(0) var<storage, read> matrices: Matrices;
@group(0) @binding(9) var<storage, read> inverse_binds: Matrices;
@group(0) @binding(10) var<storage, read_write> skin_matrices: Matrices;

fn affine(rows: array<vec4<f32>, 3>) -> mat4x4<f32> {
    return transpose(mat4x4<f32>(rows[0], rows[1], rows[2], vec4<f32>(0.0, 0.0, 0.0, 1.0)));
}

@compute @workgroup_size(64)
fn skin(@builtin(global_invocation_id) id: vec3<u32>) {
    let index = id.x;
    if index >= params.agent_count * params.joint_count {
        return;
    }
    let j = index % params.joint_count;
    let m = transpose(affine(matrices.data[index].rows) * affine(inverse_binds.data[j].rows));
    skin_matrices.data[index].rows[0] = m[0];
    skin_matrices.data[index].rows[1] = m[1];
    skin_matrices.data[index].rows[2] = m[2];
}
