//! The motion step on the GPU: every agent's state (position, heading, speed, gait phase)
//! moves towards its desired velocity, one fixed step per dispatch, in a state buffer that
//! stays on the GPU between frames; the host only writes desired velocities and, when asked,
//! reads the states back.

use ash::vk;

use super::layout::motion::{self as slots, WORKGROUP_SIZE};
use super::layout::{GpuGaitClip, GpuMotionState, StepParams};
use super::shaders;
use crate::anim::gait::Gait;
use crate::sim::motion::{MotionLimits, MotionState};
use crate::vk::barrier::{self, Scope};
use crate::vk::buffer::{Buffer, Location};
use crate::vk::descriptors::StorageSet;
use crate::vk::{shader, GpuContext, GpuError, Owned};

pub struct MotionPass {
    pipeline: Owned<vk::Pipeline>,
    pipeline_layout: Owned<vk::PipelineLayout>,
    descriptors: StorageSet,
    states: Buffer,
    _desired: Buffer,
    _gait: Buffer,
    readback: Buffer,
    params: StepParams,
}

impl GpuMotionState {
    pub fn of(s: &MotionState) -> GpuMotionState {
        GpuMotionState {
            position: s.position.to_array(),
            heading: s.heading,
            speed: s.speed,
            phase: s.phase,
            time: s.time,
            pad0: 0.0,
            pad1: 0.0,
        }
    }
}

impl MotionPass {
    /// Uploads the starting states, the desired velocities and the gait's moving clips.
    pub fn new(
        ctx: &GpuContext,
        gait: &Gait,
        limits: &MotionLimits,
        states: &[MotionState],
        desired: &[glam::Vec2],
        dt: f32,
    ) -> Result<MotionPass, GpuError> {
        let moving: Vec<GpuGaitClip> = gait
            .clips()
            .iter()
            .filter(|c| c.speed > 0.0)
            .map(|c| GpuGaitClip {
                speed: c.speed,
                duration: c.duration,
                pad0: 0.0,
                pad1: 0.0,
            })
            .collect();
        let gpu_states: Vec<GpuMotionState> = states.iter().map(GpuMotionState::of).collect();
        let velocities: Vec<[f32; 2]> = desired.iter().map(|v| v.to_array()).collect();
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let bytes = std::mem::size_of_val(gpu_states.as_slice()) as u64;
        let upload = Buffer::with_data(
            ctx,
            "motion states upload",
            vk::BufferUsageFlags::TRANSFER_SRC,
            &gpu_states,
        )?;
        let states_buffer = Buffer::new(
            ctx,
            "motion states",
            bytes,
            storage | vk::BufferUsageFlags::TRANSFER_DST | vk::BufferUsageFlags::TRANSFER_SRC,
            Location::Device,
        )?;
        let readback = Buffer::new(
            ctx,
            "motion states readback",
            bytes,
            vk::BufferUsageFlags::TRANSFER_DST,
            Location::Host,
        )?;
        let desired = Buffer::with_data(ctx, "desired velocities", storage, &velocities)?;
        let gait_buffer = Buffer::with_data(ctx, "gait clips", storage, &moving)?;
        let bound = [
            (slots::STATES, &states_buffer),
            (slots::DESIRED, &desired),
            (slots::GAIT, &gait_buffer),
        ];
        let descriptors = StorageSet::new(ctx, "motion", vk::ShaderStageFlags::COMPUTE, &bound)?;
        let pipeline_layout = descriptors.pipeline_layout(
            ctx,
            "motion",
            vk::ShaderStageFlags::COMPUTE,
            std::mem::size_of::<StepParams>(),
        )?;
        let module = shader::create_module(ctx, "motion.wgsl", shaders::MOTION_SPV)?;
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(*module)
            .name(slots::STEP_ENTRY);
        let info = [vk::ComputePipelineCreateInfo::default()
            .stage(stage)
            .layout(*pipeline_layout)];
        // SAFETY: the create info and what it points to live until the call returns.
        let pipeline = unsafe {
            ctx.device
                .create_compute_pipelines(vk::PipelineCache::null(), &info, None)
        }
        .map_err(|(_, result)| GpuError::Vulkan {
            what: "vkCreateComputePipelines",
            result,
        })?[0];
        let pipeline = Owned::new(&ctx.device, pipeline);
        ctx.label(*pipeline, "motion step pipeline");
        // The states start on the GPU and stay there.
        ctx.submit_and_wait(|cmd| {
            let region = [vk::BufferCopy::default().size(bytes)];
            // SAFETY: `cmd` is recording; both buffers are alive and `bytes` long.
            unsafe {
                ctx.device
                    .cmd_copy_buffer(cmd, *upload.buffer, *states_buffer.buffer, &region)
            };
        })?;
        Ok(MotionPass {
            pipeline,
            pipeline_layout,
            descriptors,
            states: states_buffer,
            _desired: desired,
            _gait: gait_buffer,
            readback,
            params: StepParams {
                dt,
                agent_count: states.len() as u32,
                moving_count: moving.len() as u32,
                min_rate: gait.min_rate(),
                max_rate: gait.max_rate(),
                acceleration: limits.acceleration,
                turn_rate: limits.turn_rate,
                max_speed: gait.max_speed(),
            },
        })
    }

    /// Records one step into `cmd`, after the steps before it.
    pub fn record(&self, ctx: &GpuContext, cmd: vk::CommandBuffer) {
        barrier::memory(
            ctx,
            cmd,
            Scope::COMPUTE_READ_WRITE.and(Scope::TRANSFER_WRITE),
            Scope::COMPUTE_READ_WRITE,
        );
        let groups = self.params.agent_count.div_ceil(WORKGROUP_SIZE);
        // SAFETY: `cmd` is recording; every bound object belongs to this pass and outlives the
        // submission (the caller waits for it).
        unsafe {
            let d = &ctx.device;
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, *self.pipeline);
            d.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::COMPUTE,
                *self.pipeline_layout,
                0,
                &[self.descriptors.set],
                &[],
            );
            d.cmd_push_constants(
                cmd,
                *self.pipeline_layout,
                vk::ShaderStageFlags::COMPUTE,
                0,
                bytemuck::bytes_of(&self.params),
            );
            d.cmd_dispatch(cmd, groups, 1, 1);
        }
    }

    /// Runs `steps` steps in one submission and waits for them.
    pub fn step(&self, ctx: &GpuContext, steps: usize) -> Result<(), GpuError> {
        ctx.submit_and_wait(|cmd| {
            for _ in 0..steps {
                self.record(ctx, cmd);
            }
        })
    }

    /// Copies the states back and returns them.
    pub fn read_states(&self, ctx: &GpuContext) -> Result<Vec<GpuMotionState>, GpuError> {
        ctx.submit_and_wait(|cmd| {
            barrier::memory(ctx, cmd, Scope::COMPUTE_WRITE, Scope::TRANSFER_READ);
            let region = [vk::BufferCopy::default().size(self.states.size)];
            // SAFETY: `cmd` is recording; both buffers are alive and large enough.
            unsafe {
                ctx.device
                    .cmd_copy_buffer(cmd, *self.states.buffer, *self.readback.buffer, &region)
            };
            barrier::memory(ctx, cmd, Scope::TRANSFER_WRITE, Scope::HOST_READ);
        })?;
        Ok(bytemuck::cast_slice(self.readback.read()).to_vec())
    }
}
