//! A walking crowd on the GPU (`sim::walkers::Walkers`): per frame, one fixed step of every
//! member's motion (desired velocity from its steering, motion state, foot locks) and its pose
//! from its state, written as world matrices the draw pass reads. The states stay on the GPU
//! between frames; the host writes a member's desired velocity only when it changes (the
//! viewer's keys) and reads the states back only when asked.

use ash::vk;
use glam::Mat4;

use super::animate::{upload_clips, Animation};
use super::layout::motion::{self as slots, WORKGROUP_SIZE};
use super::layout::{ClipData, GpuGaitClip, GpuMotionState, GpuWave, JointMatrix, MotionParams};
use super::shaders;
use super::RenderError;
use crate::anim::gait::RELEASE;
use crate::sim::motion::{MotionState, STEP_LOOK_GROUP};
use crate::sim::walkers::{Steering, Walkers, WAVE_PERIOD};

// Standing members look for a step a workgroup at a time, on both backends.
const _: () = assert!(STEP_LOOK_GROUP as u32 == WORKGROUP_SIZE);
use crate::vk::buffer::{Buffer, Location};
use crate::vk::descriptors::StorageSet;
use crate::vk::frame::{Idle, FRAMES_IN_FLIGHT};
use crate::vk::recorder::{Recorder, Use};
use crate::vk::timer::Timer;
use crate::vk::{shader, GpuContext, Owned};

pub struct MotionPass {
    steer: Owned<vk::Pipeline>,
    step: Owned<vk::Pipeline>,
    pose: Owned<vk::Pipeline>,
    /// Joint 0 alone, for a replay's lead-in, once [`MotionPass::prepare_root_pose`] has
    /// built it; without it the lead-in poses whole.
    pose_root: Option<Owned<vk::Pipeline>>,
    /// Whether the legs' chains leave joint 0 alone, so that `pose_root` places it as `pose`.
    root_alone: bool,
    module: Owned<vk::ShaderModule>,
    pipeline_layout: Owned<vk::PipelineLayout>,
    descriptors: StorageSet,
    /// What steer, step, pose and pose_root read and write.
    uses: [Vec<Use>; 4],
    timer: Timer,
    _clip_data: [Buffer; 5],
    _gait: Buffer,
    states: Buffer,
    /// Host-side copy for [`MotionPass::upload_states`].
    upload: Buffer,
    desired: Buffer,
    waves: Buffer,
    /// World matrices, member-major: `member * joints + joint`.
    pub output: Buffer,
    states_readback: Buffer,
    output_readback: Option<Buffer>,
    params: MotionParams,
    /// Steps recorded so far (by any caller): [`Animation::record`] steps up to the frame's
    /// time, and standing members look for a foot to step by it as the CPU's do
    /// ([`crate::sim::motion::looks_for_steps`]).
    steps: std::cell::Cell<u64>,
    /// Whether frames step the states (or only pose what the host uploads).
    stepping: bool,
    /// The member whose state each frame copies to the host (the viewer's selected one), and
    /// a copy per frame slot.
    watched: std::cell::Cell<u32>,
    watch: Buffer,
}

impl GpuMotionState {
    pub fn of(s: &MotionState) -> GpuMotionState {
        let lock = |l: Option<glam::Vec3>| l.map_or([0.0; 4], |p| p.extend(1.0).to_array());
        GpuMotionState {
            position: s.position.to_array(),
            heading: s.heading,
            speed: s.speed,
            phase: s.phase,
            time: s.time,
            left_step: s.steps[0],
            right_step: s.steps[1],
            left_lock: lock(s.locks[0]),
            right_lock: lock(s.locks[1]),
        }
    }

    /// The state on the CPU.
    pub fn to_state(&self) -> MotionState {
        MotionState {
            position: glam::Vec2::from(self.position),
            heading: self.heading,
            speed: self.speed,
            phase: self.phase,
            time: self.time,
            locks: self.locks(),
            steps: [self.left_step, self.right_step],
        }
    }

    /// Where each foot is held, as `MotionState::locks`.
    pub fn locks(&self) -> [Option<glam::Vec3>; 2] {
        let lock = |l: [f32; 4]| (l[3] != 0.0).then(|| glam::Vec3::new(l[0], l[1], l[2]));
        [lock(self.left_lock), lock(self.right_lock)]
    }
}

impl GpuWave {
    fn of(steering: &Steering) -> GpuWave {
        match steering {
            Steering::Held => GpuWave {
                peak: 0.0,
                phase: 0.0,
                radius: 0.0,
                sense: 0.0,
            },
            Steering::Wave(w) => GpuWave {
                peak: w.peak,
                phase: w.phase,
                radius: w.radius,
                sense: w.sense,
            },
        }
    }
}

impl MotionPass {
    /// Uploads the members' clips, gait, starting states, desired velocities and steering.
    /// With `readback`, a host buffer is kept for copying the world matrices back.
    pub fn new(
        ctx: &GpuContext,
        walkers: &Walkers,
        readback: bool,
    ) -> Result<MotionPass, RenderError> {
        Self::build(ctx, walkers, readback, true)
    }

    fn build(
        ctx: &GpuContext,
        walkers: &Walkers,
        readback: bool,
        stepping: bool,
    ) -> Result<MotionPass, RenderError> {
        let skeleton = walkers.skeleton();
        let joints = skeleton.len();
        let (output, output_readback) =
            super::animate::world_matrix_buffers(ctx, walkers.len(), joints, readback)?;
        let gait = walkers.gait();
        let gait_clips: Vec<GpuGaitClip> = gait
            .clips()
            .iter()
            .map(|c| {
                let sync = c.sync.unwrap_or(crate::anim::gait::SyncPoints {
                    left_down: 0.0,
                    right_down: 0.0,
                });
                GpuGaitClip {
                    clip: c.clip as u32,
                    speed: c.speed,
                    duration: c.duration,
                    stance: c.stance,
                    left_down: sync.left_down,
                    right_down: sync.right_down,
                    synced: c.sync.is_some() as u32,
                    pad: 0,
                }
            })
            .collect();
        let states: Vec<GpuMotionState> = walkers.states().iter().map(GpuMotionState::of).collect();
        let desired: Vec<[f32; 2]> = walkers.desired().iter().map(|v| v.to_array()).collect();
        let waves: Vec<GpuWave> = walkers.steering().iter().map(GpuWave::of).collect();
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let state_bytes = std::mem::size_of_val(states.as_slice()) as u64;
        let upload = Buffer::with_data(
            ctx,
            "motion states upload",
            vk::BufferUsageFlags::TRANSFER_SRC,
            &states,
        )?;
        let states_buffer = Buffer::new(
            ctx,
            "motion states",
            state_bytes,
            storage | vk::BufferUsageFlags::TRANSFER_DST | vk::BufferUsageFlags::TRANSFER_SRC,
            Location::Device,
        )?;
        let states_readback = Buffer::new(
            ctx,
            "motion states readback",
            state_bytes,
            vk::BufferUsageFlags::TRANSFER_DST,
            Location::Host,
        )?;
        let clip_data = upload_clips(ctx, &ClipData::pack(skeleton, walkers.clips()))?;
        let desired = Buffer::with_data(ctx, "desired velocities", storage, &desired)?;
        let gait_buffer = Buffer::with_data(ctx, "gait clips", storage, &gait_clips)?;
        let waves = Buffer::with_data(ctx, "speed waves", storage, &waves)?;
        let [parents, clips, key_times, poses, modes] = &clip_data;
        let bound = [
            (slots::BINDINGS[0], parents),
            (slots::BINDINGS[1], clips),
            (slots::BINDINGS[2], key_times),
            (slots::BINDINGS[3], poses),
            (slots::BINDINGS[4], modes),
            (slots::STATES, &states_buffer),
            (slots::BINDINGS[6], &output),
            (slots::DESIRED, &desired),
            (slots::GAIT, &gait_buffer),
            (slots::WAVES, &waves),
        ];
        let descriptors = StorageSet::new(ctx, "motion", vk::ShaderStageFlags::COMPUTE, &bound)?;
        let pipeline_layout = descriptors.pipeline_layout(
            ctx,
            "motion",
            vk::ShaderStageFlags::COMPUTE,
            std::mem::size_of::<MotionParams>(),
        )?;
        let module = shader::create_module(ctx, "motion.wgsl", shaders::MOTION_SPV)?;
        let pipeline = |entry: &std::ffi::CStr, label: &str| {
            shader::compute_pipeline(ctx, *module, *pipeline_layout, entry, label)
        };
        let steer = pipeline(slots::STEER_ENTRY, "motion steer pipeline")?;
        let step = pipeline(slots::STEP_ENTRY, "motion step pipeline")?;
        let pose = pipeline(slots::POSE_ENTRY, "motion pose pipeline")?;
        // Holding a foot moves its ankle, knee and hip: joint 0 only if one of those is it.
        let leg_leaves_root = |ankle: usize| {
            let parent = |j: usize| skeleton.joints()[j].parent;
            let knee = parent(ankle);
            knee != Some(0) && knee.and_then(parent) != Some(0)
        };
        let root_alone = skeleton
            .feet()
            .is_none_or(|(l, r)| leg_leaves_root(l) && leg_leaves_root(r));
        // The states start on the GPU and stay there.
        ctx.submit_and_wait(|cmd| {
            let region = vk::BufferCopy::default().size(state_bytes);
            upload.record_copy(ctx, cmd, &states_buffer, region);
        })?;
        let watch = Buffer::new(
            ctx,
            "watched state",
            (FRAMES_IN_FLIGHT * std::mem::size_of::<GpuMotionState>()) as u64,
            vk::BufferUsageFlags::TRANSFER_DST,
            Location::Host,
        )?;
        let (left_ankle, right_ankle) = skeleton.feet().map_or((joints, joints), |f| f);
        let limits = walkers.limits();
        Ok(MotionPass {
            steer,
            step,
            pose,
            pose_root: None,
            root_alone,
            module,
            pipeline_layout,
            uses: [
                slots::STEER_USES,
                slots::STEP_USES,
                slots::POSE_USES,
                slots::POSE_ROOT_USES,
            ]
            .map(|u| descriptors.uses(&u, vk::PipelineStageFlags::COMPUTE_SHADER)),
            descriptors,
            timer: Timer::new(ctx, "motion timestamps", FRAMES_IN_FLIGHT)?,
            _clip_data: clip_data,
            _gait: gait_buffer,
            states: states_buffer,
            upload,
            desired,
            waves,
            output,
            states_readback,
            output_readback,
            params: MotionParams {
                dt: walkers.dt(),
                agent_count: walkers.len() as u32,
                joint_count: joints as u32,
                gait_count: gait.clips().len() as u32,
                standing: (gait.clips()[0].speed == 0.0) as u32,
                min_rate: gait.min_rate(),
                max_rate: gait.max_rate(),
                max_speed: gait.max_speed(),
                acceleration: limits.acceleration,
                turn_rate: limits.turn_rate,
                release: RELEASE,
                wave_period: WAVE_PERIOD,
                left_ankle: left_ankle as u32,
                right_ankle: right_ankle as u32,
                step_index: 0,
                pad0: 0,
            },
            steps: std::cell::Cell::new(0),
            stepping,
            watched: std::cell::Cell::new(0),
            watch,
        })
    }

    /// A pass whose frames only pose the states the host uploads
    /// ([`MotionPass::upload_states`]): a simulation stepped elsewhere, drawn.
    pub fn posing(ctx: &GpuContext, walkers: &Walkers) -> Result<MotionPass, RenderError> {
        Self::build(ctx, walkers, false, false)
    }

    /// Builds the pipeline that places joint 0 alone, for a replay's lead-in (only a lead-in
    /// pays its compile), where the legs' chains leave joint 0 alone.
    pub fn prepare_root_pose(&mut self, ctx: &GpuContext) -> Result<(), RenderError> {
        if self.root_alone && self.pose_root.is_none() {
            self.pose_root = Some(shader::compute_pipeline(
                ctx,
                *self.module,
                *self.pipeline_layout,
                slots::POSE_ROOT_ENTRY,
                "motion root pose pipeline",
            )?);
        }
        Ok(())
    }

    /// Replaces every member's state, and waits. No frame that reads the states may be in
    /// flight (a caller that waits for each frame, as `crowd render` does).
    pub fn upload_states(
        &self,
        ctx: &GpuContext,
        states: &[MotionState],
    ) -> Result<(), RenderError> {
        let gpu: Vec<GpuMotionState> = states.iter().map(GpuMotionState::of).collect();
        let bytes: &[u8] = bytemuck::cast_slice(&gpu);
        self.upload.write(0, bytes);
        Ok(ctx.submit_and_wait(|cmd| {
            let region = vk::BufferCopy::default().size(bytes.len() as u64);
            Recorder::new(ctx, cmd).copy(&self.upload, &self.states, region);
        })?)
    }

    pub fn agent_count(&self) -> u32 {
        self.params.agent_count
    }

    pub fn joint_count(&self) -> u32 {
        self.params.joint_count
    }

    fn dispatch(&self, rec: &mut Recorder, pipeline: vk::Pipeline, uses: &[Use]) {
        self.dispatch_with(rec, pipeline, uses, &self.params);
    }

    fn dispatch_with(
        &self,
        rec: &mut Recorder,
        pipeline: vk::Pipeline,
        uses: &[Use],
        params: &MotionParams,
    ) {
        let dispatch = shader::Dispatch {
            pipeline,
            layout: *self.pipeline_layout,
            set: self.descriptors.set,
            push: bytemuck::bytes_of(params),
        };
        let groups = self.params.agent_count.div_ceil(WORKGROUP_SIZE);
        rec.dispatch(uses, &dispatch, groups);
    }

    /// Records one step, after what came before: the desired velocities from the steering,
    /// then the motion states and their feet's locks.
    pub fn record_step(&self, rec: &mut Recorder) {
        let [steer, step, _, _] = &self.uses;
        let params = MotionParams {
            // Wraps as the CPU's count does modulo STEP_LOOK_EVERY, which divides 2^32.
            step_index: self.steps.get() as u32,
            ..self.params
        };
        self.dispatch(rec, *self.steer, steer);
        self.dispatch_with(rec, *self.step, step, &params);
        self.steps.set(self.steps.get() + 1);
    }

    /// Records the poses of the states: the world matrices, once the steps before and earlier
    /// reads of the matrices (a previous frame's copy or draw) are done.
    pub fn record_pose(&self, rec: &mut Recorder) {
        self.dispatch(rec, *self.pose, &self.uses[2]);
    }

    /// Records a frame: `steps` (what moves the members), then the poses, timed in frame slot
    /// `slot`, and a copy of the watched member's state for the host.
    pub fn record_frame(&self, rec: &mut Recorder, slot: usize, steps: impl FnOnce(&mut Recorder)) {
        self.timer.start(rec.ctx(), rec.cmd(), slot);
        steps(rec);
        self.record_pose(rec);
        self.timer.stop(rec.ctx(), rec.cmd(), slot);
        let size = std::mem::size_of::<GpuMotionState>() as u64;
        let region = vk::BufferCopy::default()
            .src_offset(u64::from(self.watched.get()) * size)
            .dst_offset(slot as u64 * size)
            .size(size);
        rec.copy(&self.states, &self.watch, region);
        rec.to_host(&self.watch);
    }

    /// The members' states and desired velocities, for a pass that steers them (the
    /// simulation's, `render::simulation`).
    pub fn states_and_desired(&self) -> (&Buffer, &Buffer) {
        (&self.states, &self.desired)
    }

    /// Runs `steps` steps in one submission and waits for them.
    pub fn step(&self, ctx: &GpuContext, steps: usize) -> Result<(), RenderError> {
        Ok(ctx.submit_and_wait(|cmd| {
            let mut rec = Recorder::new(ctx, cmd);
            for _ in 0..steps {
                self.record_step(&mut rec);
            }
        })?)
    }

    /// Poses the states, copies the world matrices back (see [`MotionPass::world_matrices`])
    /// and waits.
    pub fn pose_and_read(&self, ctx: &GpuContext) -> Result<(), RenderError> {
        let readback = self
            .output_readback
            .as_ref()
            .expect("the pass was made with readback");
        Ok(ctx.submit_and_wait(|cmd| {
            let mut rec = Recorder::new(ctx, cmd);
            self.record_pose(&mut rec);
            rec.read_back(&self.output, readback);
        })?)
    }

    /// The world matrices of the last [`MotionPass::pose_and_read`], member-major.
    pub fn world_matrices(&self) -> Vec<Mat4> {
        let readback = self
            .output_readback
            .as_ref()
            .expect("the pass was made with readback");
        bytemuck::cast_slice::<u8, JointMatrix>(readback.read())
            .iter()
            .map(JointMatrix::to_mat4)
            .collect()
    }

    /// Copies the states back and returns them.
    pub fn read_states(&self, ctx: &GpuContext) -> Result<Vec<GpuMotionState>, RenderError> {
        ctx.submit_and_wait(|cmd| {
            Recorder::new(ctx, cmd).read_back(&self.states, &self.states_readback)
        })?;
        Ok(bytemuck::cast_slice(self.states_readback.read()).to_vec())
    }

    /// From the next frame on, [`Animation::record`] copies member `i`'s state to the host.
    pub fn watch(&self, i: usize) {
        self.watched
            .set(i.min(self.params.agent_count as usize - 1) as u32);
    }

    /// The watched member's state as the frame last recorded in `slot` left it, once that
    /// frame's submission has finished.
    pub fn watched_state(&self, slot: usize) -> GpuMotionState {
        let size = std::mem::size_of::<GpuMotionState>();
        bytemuck::pod_read_unaligned(&self.watch.read()[slot * size..(slot + 1) * size])
    }

    /// Holds member `i` to `velocity` from the next step on (`Walkers::set_desired`), while no
    /// frame that steps is in flight.
    pub fn set_desired(&self, _idle: &Idle, i: usize, velocity: glam::Vec2) {
        let held = GpuWave::of(&Steering::Held);
        self.waves.write(
            i * std::mem::size_of::<GpuWave>(),
            bytemuck::bytes_of(&held),
        );
        let v = velocity.to_array();
        self.desired
            .write(i * std::mem::size_of_val(&v), bytemuck::bytes_of(&v));
    }
}

impl Animation for MotionPass {
    fn output(&self) -> &Buffer {
        &self.output
    }

    /// The steps of fixed dt that bring the walking crowd up to time `t` (none when `t` has
    /// not moved on a step: paused), then its poses.
    fn record(&self, rec: &mut Recorder, t: f32, slot: usize) {
        let target = (f64::from(t.max(0.0)) / f64::from(self.params.dt)).round() as u64;
        let due = if self.stepping {
            target.saturating_sub(self.steps.get())
        } else {
            0
        };
        self.record_frame(rec, slot, |rec| {
            for _ in 0..due {
                self.record_step(rec);
            }
        });
    }

    fn record_roots(&self, rec: &mut Recorder, t: f32) {
        match &self.pose_root {
            Some(pose_root) => self.dispatch(rec, **pose_root, &self.uses[3]),
            None => self.record(rec, t, 0),
        }
    }

    fn compute_ns(&self, ctx: &GpuContext, slot: usize) -> Result<Option<f64>, RenderError> {
        Ok(self.timer.read_ns(ctx, slot)?)
    }
}
