// The clips of a crowd on the GPU and how one is sampled, for the passes that animate
// (`// include: clip_data.wgsl`): bindings 0-4, the key interval at a clip-local time, one
// joint between two keys, and the weighted sum that blends joints. This mirrors the CPU
// reference (src/anim/sampling.rs, src/anim/blending.rs): the same binary search, formulas and
// hemisphere flip.

struct GpuClip {
    first_key: u32,
    key_count: u32,
    looping: u32,
    duration: f32,
}

struct GpuPose {
    rotation: vec4<f32>,
    translation: vec4<f32>,
    scale: vec4<f32>,
}

// Storage arrays are wrapped in structs: synchronization validation does not see writes through
// a bare runtime-sized array in naga's output.
struct Parents { data: array<i32> }
struct Clips { data: array<GpuClip> }
struct KeyTimes { data: array<f32> }
struct Poses { data: array<GpuPose> }
struct Modes { data: array<u32> }

@group(0) @binding(0) var<storage, read> parents: Parents;
@group(0) @binding(1) var<storage, read> clips: Clips;
@group(0) @binding(2) var<storage, read> key_times: KeyTimes;
// Key-major per clip: pose of joint j at key k of a clip is poses[(first_key + k) * joints + j].
@group(0) @binding(3) var<storage, read> poses: Poses;
// Interpolation mode of joint j in clip c: modes[c * joints + j] (0 slerp, 1 nlerp, 2 step).
@group(0) @binding(4) var<storage, read> modes: Modes;

// Interpolation codes, as src/anim/interp.rs numbers them (a test checks both).
const MODE_SLERP: u32 = 0u;
const MODE_NLERP: u32 = 1u;
const MODE_STEP: u32 = 2u;

struct Interval {
    first: u32,
    second: u32,
    alpha: f32,
}

// Clip-local time of a clip played from `time` (clip_local_time): looping clips wrap.
fn clip_local_time(clip_index: u32, time: f32) -> f32 {
    let clip = clips.data[clip_index];
    if clip.looping != 0u {
        return time - floor(time / clip.duration) * clip.duration;
    }
    return time;
}

// The keys around a clip-local time (key_interval).
fn key_interval(clip_index: u32, time: f32) -> Interval {
    let clip = clips.data[clip_index];
    var lo = 0u;
    var hi = clip.key_count;
    while lo < hi {
        let mid = (lo + hi) / 2u;
        if key_times.data[clip.first_key + mid] <= time {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    var out = Interval(0u, 0u, 0.0);
    if lo > 0u {
        out.first = lo - 1u;
        out.second = out.first;
        if out.first + 1u < clip.key_count {
            out.second = out.first + 1u;
            let t0 = key_times.data[clip.first_key + out.first];
            let t1 = key_times.data[clip.first_key + out.second];
            out.alpha = (time - t0) / (t1 - t0);
        }
    }
    return out;
}

struct Trs {
    t: vec3<f32>,
    q: vec4<f32>,
    s: vec3<f32>,
}

// One joint between two keys (interpolate in src/anim/sampling.rs).
fn local_trs(a: GpuPose, b: GpuPose, alpha: f32, mode: u32) -> Trs {
    if mode == MODE_STEP {
        if alpha < 1.0 {
            return Trs(a.translation.xyz, a.rotation, a.scale.xyz);
        }
        return Trs(b.translation.xyz, b.rotation, b.scale.xyz);
    }
    var q: vec4<f32>;
    if mode == MODE_NLERP {
        q = nlerp_quat(a.rotation, b.rotation, alpha);
    } else {
        q = slerp_quat(a.rotation, b.rotation, alpha);
    }
    let t = a.translation.xyz + (b.translation.xyz - a.translation.xyz) * alpha;
    let s = a.scale.xyz + (b.scale.xyz - a.scale.xyz) * alpha;
    return Trs(t, q, s);
}

// Joint j of a clip (of a skeleton of `joints` joints) at a key interval.
fn sample_joint(clip_index: u32, interval: Interval, j: u32, joints: u32) -> Trs {
    let clip = clips.data[clip_index];
    return local_trs(
        poses.data[(clip.first_key + interval.first) * joints + j],
        poses.data[(clip.first_key + interval.second) * joints + j],
        interval.alpha,
        modes.data[clip_index * joints + j],
    );
}

// A running weighted sum of joint transforms, as BlendingJob keeps it (src/anim/blending.rs):
// each rotation flipped into the hemisphere of the sum so far. The passes' weights add up to
// 1, above the job's threshold, so the rest pose never enters here.
struct BlendSum {
    t: vec3<f32>,
    q: vec4<f32>,
    s: vec3<f32>,
    w: f32,
}

fn blend_start() -> BlendSum {
    return BlendSum(vec3<f32>(0.0), vec4<f32>(0.0), vec3<f32>(0.0), 0.0);
}

fn blend_add(sum: BlendSum, x: Trs, w: f32) -> BlendSum {
    var q = x.q;
    if dot(sum.q, q) < 0.0 {
        q = -q;
    }
    return BlendSum(sum.t + x.t * w, sum.q + q * w, sum.s + x.s * w, sum.w + w);
}

fn blend_matrix(sum: BlendSum) -> mat4x4<f32> {
    return trs_matrix(sum.t / sum.w, normalize(sum.q), sum.s / sum.w);
}
