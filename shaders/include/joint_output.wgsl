// The world matrices a pass that animates writes (binding 6), agent-major: joint j of agent a
// at a * joints + j, as the top three rows (the bottom row is (0, 0, 0, 1)), which the draw
// pass reads.

struct Output { data: array<JointMatrix> }

@group(0) @binding(6) var<storage, read_write> output: Output;

fn store(index: u32, m: mat4x4<f32>) {
    let t = transpose(m);
    output.data[index].rows[0] = t[0];
    output.data[index].rows[1] = t[1];
    output.data[index].rows[2] = t[2];
}

fn load(index: u32) -> mat4x4<f32> {
    let r = output.data[index].rows;
    return transpose(mat4x4<f32>(r[0], r[1], r[2], vec4<f32>(0.0, 0.0, 0.0, 1.0)));
}
