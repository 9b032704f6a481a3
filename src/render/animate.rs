//! The animation compute pass: it samples each agent's clip, interpolates every joint and runs
//! forward kinematics, writing world matrices to a storage buffer that the render pass can draw
//! from directly.

use ash::vk;
use glam::Mat4;

use super::layout::animate::{self as slots, WORKGROUP_SIZE};
use super::layout::{ClipData, CrowdData, GpuInterval, JointMatrix, Params};
use super::shaders;
use super::RenderError;
use crate::anim::crowd::Crowd;
use crate::vk::buffer::{Buffer, Location};
use crate::vk::descriptors::StorageSet;
use crate::vk::frame::{Idle, FRAMES_IN_FLIGHT};
use crate::vk::recorder::{Recorder, Use};
use crate::vk::timer::Timer;
use crate::vk::{shader, GpuContext, Owned};

/// How the work is spread over GPU threads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DispatchShape {
    /// One thread per agent walks the whole skeleton (entry point `animate`). The default: it
    /// measured faster (see the README).
    #[default]
    AgentPerThread,
    /// One thread per (agent, joint), forward kinematics level by level in workgroup memory
    /// (entry point `animate_joints`); skeletons of up to 64 joints.
    JointPerThread,
    /// One thread per agent as `AgentPerThread`, its matrices staged in workgroup memory and
    /// written out by the workgroup together, neighbouring threads to neighbouring addresses,
    /// as a real GPU's memory wants; skeletons of up to [`MAX_STAGED_JOINTS`] joints.
    AgentPerThreadCoalesced,
}

/// The workgroup memory the coalesced shape stages a workgroup's matrices in: Vulkan's
/// guaranteed minimum of `maxComputeSharedMemorySize`.
const STAGING_BYTES: usize = 16384;

/// The largest skeleton the coalesced shape stages (one agent a workgroup).
const MAX_STAGED_JOINTS: usize = STAGING_BYTES / std::mem::size_of::<JointMatrix>();

/// Agents a workgroup of the coalesced shape: the largest power of two up to the workgroup
/// size whose matrices fit the staging memory (16 for the humanoid's 17 joints).
fn staged_agents(joints: usize) -> u32 {
    let fit = STAGING_BYTES / (joints.max(1) * std::mem::size_of::<JointMatrix>());
    let mut agents = WORKGROUP_SIZE;
    while agents as usize > fit && agents > 1 {
        agents /= 2;
    }
    agents
}

impl DispatchShape {
    fn entry_point(self) -> &'static std::ffi::CStr {
        match self {
            DispatchShape::AgentPerThread | DispatchShape::AgentPerThreadCoalesced => {
                slots::AGENT_ENTRY
            }
            DispatchShape::JointPerThread => slots::JOINT_ENTRY,
        }
    }

    fn agents_per_group(self, joints: u32) -> u32 {
        match self {
            DispatchShape::AgentPerThread => WORKGROUP_SIZE,
            DispatchShape::JointPerThread => WORKGROUP_SIZE / joints,
            DispatchShape::AgentPerThreadCoalesced => staged_agents(joints as usize),
        }
    }
}

pub struct AnimatePass {
    pipeline: Owned<vk::Pipeline>,
    pipeline_layout: Owned<vk::PipelineLayout>,
    descriptors: StorageSet,
    /// What the dispatch reads and writes.
    uses: Vec<Use>,
    timer: Timer,
    /// The crowd's clips and agents, bound as `slots::BINDINGS` name them; the agents change
    /// when the viewer steers one.
    _clip_data: [Buffer; 5],
    _intervals: Buffer,
    agents: Buffer,
    /// World matrices, agent-major: `agent * joints + joint`.
    pub output: Buffer,
    readback: Option<Buffer>,
    pub agent_count: u32,
    pub joint_count: u32,
    ground_size: f32,
    shape: DispatchShape,
}

/// The buffers of a skeleton's clips, in the order of `slots::BINDINGS` (0-4).
pub fn upload_clips(ctx: &GpuContext, data: &ClipData) -> Result<[Buffer; 5], RenderError> {
    let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
    Ok([
        Buffer::with_data(ctx, "parents", storage, &data.parents)?,
        Buffer::with_data(ctx, "clips", storage, &data.clips)?,
        Buffer::with_data(ctx, "key times", storage, &data.key_times)?,
        Buffer::with_data(ctx, "key poses", storage, &data.poses)?,
        Buffer::with_data(ctx, "interpolation modes", storage, &data.modes)?,
    ])
}

/// How the agent shapes walk a skeleton's hierarchy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Hierarchy {
    /// Unrolled up to [`UNROLL_JOINTS`] joints, looped above: the default.
    #[default]
    Auto,
    /// Each joint's code written out, its parent's matrix a register: the fastest dispatch,
    /// but lavapipe's LLVM compiles it in time that grows faster than the joint count.
    Unrolled,
    /// One loop over the joints, a joint's parent the joint before it (a register) or read
    /// back from where it was written: compiled in the same time for any skeleton.
    Looped,
}

/// The most joints [`Hierarchy::Auto`] unrolls (see the README's figures).
const UNROLL_JOINTS: usize = 8;

impl Hierarchy {
    /// Whether a skeleton of `joints` joints is unrolled.
    pub fn unrolls(self, joints: usize) -> bool {
        match self {
            Hierarchy::Auto => joints <= UNROLL_JOINTS,
            Hierarchy::Unrolled => true,
            Hierarchy::Looped => false,
        }
    }
}

/// The agent shape's entry point `animate` for a skeleton of these parents (parents first,
/// -1 for a root). Unrolled, each joint's parent is a register rather than a read of the
/// output buffer or of an array indexed at run time (1.4x faster on lavapipe); looped, the
/// code is the same size for any skeleton. With `staged` agents a workgroup, the matrices go
/// to workgroup memory first and the workgroup writes its agents' block out together, thread
/// `i` the `i`-th row of each pass.
pub fn agent_entry_point(parents: &[i32], staged: Option<u32>, unrolled: bool) -> String {
    let joints = parents.len();
    let mut s = String::new();
    let indent = match staged {
        None => {
            s += &format!(
                "@compute @workgroup_size({WORKGROUP_SIZE})\n\
                 fn animate(@builtin(global_invocation_id) id: vec3<u32>) {{\n    \
                 if id.x >= params.agent_count {{\n        return;\n    }}\n    \
                 let f = agent_frame(id.x);\n"
            );
            "    "
        }
        Some(agents) => {
            let rows = agents as usize * joints * 3;
            s += &format!(
                "var<workgroup> staged: array<vec4<f32>, {rows}>;\n\n\
                 fn stage(index: u32, m: mat4x4<f32>) {{\n    \
                 let t = transpose(m);\n    \
                 staged[3u * index] = t[0];\n    \
                 staged[3u * index + 1u] = t[1];\n    \
                 staged[3u * index + 2u] = t[2];\n}}\n\n\
                 fn unstage(index: u32) -> mat4x4<f32> {{\n    \
                 return transpose(mat4x4<f32>(staged[3u * index], staged[3u * index + 1u], \
                 staged[3u * index + 2u], vec4<f32>(0.0, 0.0, 0.0, 1.0)));\n}}\n\n\
                 @compute @workgroup_size({agents})\n\
                 fn animate(\n    \
                 @builtin(global_invocation_id) id: vec3<u32>,\n    \
                 @builtin(local_invocation_index) lane: u32,\n    \
                 @builtin(workgroup_id) group: vec3<u32>,\n) {{\n    \
                 if id.x < params.agent_count {{\n        \
                 let f = agent_frame(id.x);\n        \
                 let s = lane * {joints}u;\n"
            );
            "        "
        }
    };
    let (put, get) = match staged {
        None => ("store(f.base + ", "load(f.base + "),
        Some(_) => ("stage(s + ", "unstage(s + "),
    };
    if unrolled {
        for (j, &parent) in parents.iter().enumerate() {
            let from = match parent {
                -1 => "f.placement".to_string(),
                p => format!("w{p}"),
            };
            s += &format!(
                "{indent}let w{j} = {from} * agent_local(f.interval, f.previous, f.weight, {j}u);\n\
                 {indent}{put}{j}u, w{j});\n"
            );
        }
    } else {
        // A joint's parent is most often the joint before it, kept; the others were written.
        s += &format!(
            "{indent}var last = f.placement;\n\
             {indent}for (var j = 0u; j < {joints}u; j++) {{\n\
             {indent}    let parent = parents.data[j];\n\
             {indent}    var above = f.placement;\n\
             {indent}    if parent >= 0 && u32(parent) + 1u == j {{\n\
             {indent}        above = last;\n\
             {indent}    }} else if parent >= 0 {{\n\
             {indent}        above = {get}u32(parent));\n\
             {indent}    }}\n\
             {indent}    last = above * agent_local(f.interval, f.previous, f.weight, j);\n\
             {indent}    {put}j, last);\n\
             {indent}}}\n"
        );
    }
    if let Some(agents) = staged {
        s += &format!(
            "    }}\n    \
             workgroupBarrier();\n    \
             let first = group.x * {agents}u;\n    \
             let rows = min(params.agent_count - first, {agents}u) * {rows_per_agent}u;\n    \
             for (var i = lane; i < rows; i += {agents}u) {{\n        \
             output.data[first * {joints}u + i / 3u].rows[i % 3u] = staged[i];\n    \
             }}\n",
            rows_per_agent = joints * 3
        );
    }
    s + "}\n"
}

/// The compute work a frame is drawn from: it writes every agent's world matrices to its
/// output, which the draw pass reads.
pub trait Animation {
    fn output(&self) -> &Buffer;
    /// Records the frame's compute work for time `t`, timed in frame slot `slot`.
    fn record(&self, rec: &mut Recorder, t: f32, slot: usize);
    /// Records what places every agent's joint 0 at time `t` as [`Animation::record`] does,
    /// untimed; the other joints may be left as they are. The cull pass reads only joint 0.
    fn record_roots(&self, rec: &mut Recorder, t: f32) {
        self.record(rec, t, 0);
    }
    /// GPU time of the work last recorded in `slot`, once its submission has finished.
    fn compute_ns(&self, ctx: &GpuContext, slot: usize) -> Result<Option<f64>, RenderError>;
}

impl Animation for AnimatePass {
    fn output(&self) -> &Buffer {
        &self.output
    }

    fn record(&self, rec: &mut Recorder, t: f32, slot: usize) {
        AnimatePass::record(self, rec, t, slot)
    }

    fn compute_ns(&self, ctx: &GpuContext, slot: usize) -> Result<Option<f64>, RenderError> {
        self.read_timestamps(ctx, slot)
    }
}

/// GPU time of one dispatch, when the device has timestamps.
#[derive(Debug, Clone, Copy)]
pub struct DispatchTiming {
    pub compute_ns: Option<f64>,
}

/// Bytes of world matrices for a crowd, and the largest crowd whose output fits the device's
/// storage-buffer range.
pub fn check_crowd_fits(
    ctx: &GpuContext,
    humans: usize,
    joints: usize,
) -> Result<u64, RenderError> {
    let per_agent = (joints * std::mem::size_of::<JointMatrix>()) as u64;
    let bytes = humans as u64 * per_agent;
    let limits = &ctx.properties.limits;
    let range = u64::from(limits.max_storage_buffer_range);
    if bytes > range {
        return Err(RenderError::CrowdTooLarge {
            humans,
            joints,
            bytes,
            limit_name: "maxStorageBufferRange",
            limit: range,
            max_humans: range / per_agent,
        });
    }
    let groups = u64::from(limits.max_compute_work_group_count[0]);
    let max_by_groups = groups * u64::from(WORKGROUP_SIZE);
    if humans as u64 > max_by_groups {
        return Err(RenderError::CrowdTooLarge {
            humans,
            joints,
            bytes,
            limit_name: "maxComputeWorkGroupCount[0] x 64 threads (in agents)",
            limit: max_by_groups,
            max_humans: max_by_groups,
        });
    }
    Ok(bytes)
}

/// The world-matrix output of a crowd of `agents` (of `joints` each) that fits the device,
/// which the draw pass reads, and with `readback` a host buffer to copy it to.
pub fn world_matrix_buffers(
    ctx: &GpuContext,
    agents: usize,
    joints: usize,
    readback: bool,
) -> Result<(Buffer, Option<Buffer>), RenderError> {
    let bytes = check_crowd_fits(ctx, agents, joints)?;
    let output = Buffer::new(
        ctx,
        "world matrices",
        bytes,
        vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_SRC,
        Location::Device,
    )?;
    let readback = readback
        .then(|| {
            Buffer::new(
                ctx,
                "world matrices readback",
                bytes,
                vk::BufferUsageFlags::TRANSFER_DST,
                Location::Host,
            )
        })
        .transpose()?;
    Ok((output, readback))
}

impl AnimatePass {
    /// Uploads the crowd's clips and agents once and builds the pipeline. With `readback`, a
    /// host buffer is kept for copying the output back after a dispatch.
    pub fn new(
        ctx: &GpuContext,
        crowd: &Crowd,
        readback: bool,
    ) -> Result<AnimatePass, RenderError> {
        AnimatePass::with_shape(ctx, crowd, readback, DispatchShape::default())
    }

    pub fn with_shape(
        ctx: &GpuContext,
        crowd: &Crowd,
        readback: bool,
        shape: DispatchShape,
    ) -> Result<AnimatePass, RenderError> {
        AnimatePass::build(ctx, crowd, readback, shape, Hierarchy::default())
    }

    /// The pass in this dispatch shape, the agent shapes walking the hierarchy as `hierarchy`
    /// says.
    pub fn build(
        ctx: &GpuContext,
        crowd: &Crowd,
        readback: bool,
        shape: DispatchShape,
        hierarchy: Hierarchy,
    ) -> Result<AnimatePass, RenderError> {
        let joints = crowd.skeleton().len();
        let (limit, name) = match shape {
            DispatchShape::AgentPerThread => (usize::MAX, "agent"),
            DispatchShape::JointPerThread => (WORKGROUP_SIZE as usize, "joint"),
            DispatchShape::AgentPerThreadCoalesced => (MAX_STAGED_JOINTS, "agent-coalesced"),
        };
        if joints > limit {
            return Err(RenderError::TooManyJoints {
                shape: name,
                joints,
                limit,
            });
        }
        let (output, readback) = world_matrix_buffers(ctx, crowd.agents().len(), joints, readback)?;
        let data = CrowdData::pack(crowd);
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let clip_data = upload_clips(ctx, &data.clips)?;
        let agents = Buffer::with_data(ctx, "agents", storage, &data.agents)?;
        let intervals = Buffer::with_data(
            ctx,
            "key intervals",
            storage,
            &GpuInterval::pack(crowd.clips()),
        )?;

        let [parents, clips, key_times, poses, modes] = &clip_data;
        let bound = [
            (slots::PARENTS, parents),
            (slots::CLIPS, clips),
            (slots::KEY_TIMES, key_times),
            (slots::POSES, poses),
            (slots::MODES, modes),
            (slots::AGENTS, &agents),
            (slots::OUTPUT, &output),
            (slots::INTERVALS, &intervals),
        ];
        let descriptors = StorageSet::new(ctx, "animate", vk::ShaderStageFlags::COMPUTE, &bound)?;
        let pipeline_layout = descriptors.pipeline_layout(
            ctx,
            "animate",
            vk::ShaderStageFlags::COMPUTE,
            std::mem::size_of::<Params>(),
        )?;
        let module = match shape {
            DispatchShape::AgentPerThread | DispatchShape::AgentPerThreadCoalesced => {
                let parents = crowd.skeleton().parent_indices();
                let staged = (shape == DispatchShape::AgentPerThreadCoalesced)
                    .then(|| staged_agents(joints));
                let unrolled = hierarchy.unrolls(joints);
                let entry = agent_entry_point(&parents, staged, unrolled);
                let source = format!("{}\n{entry}", shaders::ANIMATE_WGSL);
                let form = if unrolled { "unrolled" } else { "looped" };
                let spv = shaders::compile(&format!("animate.wgsl ({form})"), &source)?;
                shader::create_module(ctx, &format!("animate.wgsl, {form} for the skeleton"), &spv)?
            }
            DispatchShape::JointPerThread => {
                shader::create_module(ctx, "animate.wgsl", shaders::ANIMATE_SPV)?
            }
        };
        let pipeline = shader::compute_pipeline(
            ctx,
            *module,
            *pipeline_layout,
            shape.entry_point(),
            "animate pipeline",
        )?;
        Ok(AnimatePass {
            pipeline,
            pipeline_layout,
            uses: descriptors.uses(&slots::USES, vk::PipelineStageFlags::COMPUTE_SHADER),
            descriptors,
            timer: Timer::new(ctx, "animate timestamps", FRAMES_IN_FLIGHT)?,
            _clip_data: clip_data,
            _intervals: intervals,
            agents,
            output,
            readback,
            agent_count: crowd.agents().len() as u32,
            joint_count: joints as u32,
            ground_size: crowd.ground_size(),
            shape,
        })
    }

    /// Records the dispatch for time `t`, timed in frame slot `slot`, after the work before
    /// that uses its buffers (a previous frame's copy or draw of the output).
    pub fn record(&self, rec: &mut Recorder, t: f32, slot: usize) {
        let params = Params {
            time: t,
            agent_count: self.agent_count,
            joint_count: self.joint_count,
            ground_size: self.ground_size,
        };
        rec.wait_for(&self.uses);
        self.timer.start(rec.ctx(), rec.cmd(), slot);
        let groups = self
            .agent_count
            .div_ceil(self.shape.agents_per_group(self.joint_count));
        // Every bound object belongs to this pass and outlives the submission (the caller
        // waits for it).
        let dispatch = shader::Dispatch {
            pipeline: *self.pipeline,
            layout: *self.pipeline_layout,
            set: self.descriptors.set,
            push: bytemuck::bytes_of(&params),
        };
        dispatch.record(rec.ctx(), rec.cmd(), groups);
        self.timer.stop(rec.ctx(), rec.cmd(), slot);
    }

    /// Animates the crowd at time `t` and waits for the GPU. With `read_back`, the output is
    /// copied into the host buffer (see [`AnimatePass::world_matrices`]).
    pub fn dispatch(
        &self,
        ctx: &GpuContext,
        t: f32,
        read_back: bool,
    ) -> Result<DispatchTiming, RenderError> {
        let readback = if read_back {
            Some(
                self.readback
                    .as_ref()
                    .expect("the pass was made with readback"),
            )
        } else {
            None
        };
        ctx.submit_and_wait(|cmd| {
            let mut rec = Recorder::new(ctx, cmd);
            self.record(&mut rec, t, 0);
            if let Some(readback) = readback {
                rec.read_back(&self.output, readback);
            }
        })?;
        Ok(DispatchTiming {
            compute_ns: self.read_timestamps(ctx, 0)?,
        })
    }

    /// GPU time of the last dispatch in frame slot `slot`, once its submission has finished.
    pub(crate) fn read_timestamps(
        &self,
        ctx: &GpuContext,
        slot: usize,
    ) -> Result<Option<f64>, RenderError> {
        Ok(self.timer.read_ns(ctx, slot)?)
    }

    /// Uploads agent `i` of `crowd` again, after its parameters changed (steering), while no
    /// frame that reads the agents is in flight.
    pub fn update_agent(&self, _idle: &Idle, crowd: &Crowd, i: usize) {
        let agent = super::layout::GpuAgent::of(crowd, i);
        let size = std::mem::size_of::<super::layout::GpuAgent>();
        self.agents.write(i * size, bytemuck::bytes_of(&agent));
    }

    /// The raw output of the last dispatch with read-back.
    pub fn joint_matrices(&self) -> &[JointMatrix] {
        let readback = self
            .readback
            .as_ref()
            .expect("the pass was made with readback");
        bytemuck::cast_slice(readback.read())
    }

    /// The world matrices of the last dispatch with read-back, agent-major.
    pub fn world_matrices(&self) -> Vec<Mat4> {
        self.joint_matrices()
            .iter()
            .map(JointMatrix::to_mat4)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::{agent_entry_point, staged_agents, MAX_STAGED_JOINTS};

    #[test]
    fn the_coalesced_shape_stages_as_many_agents_as_fit_16_kib() {
        assert_eq!(staged_agents(1), 64);
        assert_eq!(staged_agents(17), 16);
        assert_eq!(staged_agents(100), 2);
        assert_eq!(staged_agents(MAX_STAGED_JOINTS), 1);
        let source = agent_entry_point(&[-1, 0], Some(16), true);
        assert!(source.contains("var<workgroup> staged: array<vec4<f32>, 96>;"));
        assert!(source.contains("stage(s + 1u, w1);"));
        assert!(source.contains("for (var i = lane; i < rows; i += 16u)"));
    }

    #[test]
    fn the_looped_entry_point_keeps_the_joint_before_and_reads_back_other_parents() {
        for (staged, get, put) in [
            (
                None,
                "above = load(f.base + u32(parent));",
                "store(f.base + j, last);",
            ),
            (
                Some(16),
                "above = unstage(s + u32(parent));",
                "stage(s + j, last);",
            ),
        ] {
            let source = agent_entry_point(&[-1, 0, 1, 0], staged, false);
            for line in [
                "for (var j = 0u; j < 4u; j++) {",
                "if parent >= 0 && u32(parent) + 1u == j {",
                get,
                put,
            ] {
                assert!(source.contains(line), "{line} not in\n{source}");
            }
            assert!(!source.contains("w3"), "{source}");
        }
    }

    #[test]
    fn the_unrolled_entry_point_takes_each_joint_from_its_parent() {
        let source = agent_entry_point(&[-1, 0, 1, 0], None, true);
        for line in [
            "let w0 = f.placement * agent_local(f.interval, f.previous, f.weight, 0u);",
            "let w1 = w0 * agent_local(f.interval, f.previous, f.weight, 1u);",
            "let w2 = w1 * agent_local(f.interval, f.previous, f.weight, 2u);",
            "let w3 = w0 * agent_local(f.interval, f.previous, f.weight, 3u);",
            "store(f.base + 3u, w3);",
        ] {
            assert!(source.contains(line), "{line} not in\n{source}");
        }
    }
}
