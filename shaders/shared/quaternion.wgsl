// Shared by every pass: build.rs puts this file in front of each shaders/*.wgsl before it
// compiles it. Quaternions are vec4 (x, y, z, w), unit length.

// The top three rows of a joint's world matrix (src/anim/matrix.rs), as the animate pass writes
// them and the draw pass reads them.
struct JointMatrix {
    rows: array<vec4<f32>, 3>,
}

// Keys closer than this (the dot of their quaternions) are interpolated by nlerp: slerp's
// 1 / sin(theta) loses precision there (src/anim/interp.rs, SLERP_NLERP_DOT).
const SLERP_NLERP_DOT: f32 = 1.0 - 1e-6;

// acos(x) for x in [0, 1], Abramowitz and Stegun 4.4.46 (see acos_unit in src/anim/interp.rs).
fn acos_unit(x_in: f32) -> f32 {
    let x = clamp(x_in, 0.0, 1.0);
    var p = -0.0012624911;
    p = p * x + 0.0066700901;
    p = p * x - 0.0170881256;
    p = p * x + 0.0308918810;
    p = p * x - 0.0501743046;
    p = p * x + 0.0889789874;
    p = p * x - 0.2145988016;
    p = p * x + 1.5707963050;
    return sqrt(1.0 - x) * p;
}

// acos(x) for x in [-1, 1] (acos_signed in src/anim/interp.rs).
fn acos_signed(x: f32) -> f32 {
    if x >= 0.0 {
        return acos_unit(x);
    }
    return 3.14159265358979 - acos_unit(-x);
}

fn nlerp_quat(a: vec4<f32>, b_in: vec4<f32>, t: f32) -> vec4<f32> {
    var b = b_in;
    if dot(a, b) < 0.0 {
        b = -b;
    }
    return normalize(a * (1.0 - t) + b * t);
}

fn slerp_quat(a: vec4<f32>, b_in: vec4<f32>, t: f32) -> vec4<f32> {
    var b = b_in;
    var d = dot(a, b);
    if d < 0.0 {
        b = -b;
        d = -d;
    }
    if d > SLERP_NLERP_DOT {
        return normalize(a * (1.0 - t) + b * t);
    }
    let theta = acos_unit(d);
    let sin_theta = sin(theta);
    let wa = sin((1.0 - t) * theta) / sin_theta;
    let wb = sin(t * theta) / sin_theta;
    return normalize(a * wa + b * wb);
}

// T * R * S, as Transform::to_mat4.
fn trs_matrix(t: vec3<f32>, q: vec4<f32>, s: vec3<f32>) -> mat4x4<f32> {
    let x2 = q.x + q.x;
    let y2 = q.y + q.y;
    let z2 = q.z + q.z;
    let xx = q.x * x2;
    let xy = q.x * y2;
    let xz = q.x * z2;
    let yy = q.y * y2;
    let yz = q.y * z2;
    let zz = q.z * z2;
    let wx = q.w * x2;
    let wy = q.w * y2;
    let wz = q.w * z2;
    return mat4x4<f32>(
        vec4<f32>(1.0 - (yy + zz), xy + wz, xz - wy, 0.0) * s.x,
        vec4<f32>(xy - wz, 1.0 - (xx + zz), yz + wx, 0.0) * s.y,
        vec4<f32>(xz + wy, yz - wx, 1.0 - (xx + yy), 0.0) * s.z,
        vec4<f32>(t, 1.0),
    );
}

// Rotates v by the unit quaternion q.
fn rotate(q: vec4<f32>, v: vec3<f32>) -> vec3<f32> {
    let t = 2.0 * cross(q.xyz, v);
    return v + q.w * t + cross(q.xyz, t);
}
