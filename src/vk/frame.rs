//! Frames in flight: while the GPU draws one frame, the CPU records the next. Each slot has its
//! command buffer, the semaphore its swapchain image is acquired with, and a fence; a slot is
//! reused only once its last frame has finished. Host writes to buffers that frames read take
//! an [`Idle`] token, which exists only while no frame is in flight.

use std::marker::PhantomData;

use ash::vk;

use super::owned::PooledCommandBuffer;
use super::{GpuContext, GpuError, Owned, VkContext};

/// How many frames may be in flight at once.
pub const FRAMES_IN_FLIGHT: usize = 2;

pub struct FrameSlot {
    pub cmd: Owned<PooledCommandBuffer>,
    /// Signalled when this frame's swapchain image has been acquired.
    pub acquired: Owned<vk::Semaphore>,
    done: Owned<vk::Fence>,
    /// Which slot this is: passes keep per-slot state (timestamps) by it.
    pub index: usize,
}

pub struct Frames {
    slots: Vec<FrameSlot>,
    next: usize,
}

/// Proof that no frame is in flight: what the host writes now no frame is reading. It borrows
/// the frames, so no frame can be submitted while it lives.
pub struct Idle<'a> {
    _frames: PhantomData<&'a mut Frames>,
}

impl Frames {
    pub fn new(ctx: &GpuContext) -> Result<Frames, GpuError> {
        let slots = (0..FRAMES_IN_FLIGHT)
            .map(|index| {
                let slot = FrameSlot {
                    cmd: ctx.command_buffer()?,
                    acquired: ctx.semaphore()?,
                    done: ctx.fence(true)?,
                    index,
                };
                ctx.label(slot.cmd.cmd, &format!("frame {index} commands"));
                ctx.label(*slot.acquired, &format!("frame {index} image acquired"));
                ctx.label(*slot.done, &format!("frame {index} done"));
                Ok(slot)
            })
            .collect::<Result<_, GpuError>>()?;
        Ok(Frames { slots, next: 0 })
    }

    /// The next slot, once the frame that used it last has finished: its command buffer and
    /// per-slot state are free again.
    pub fn next(&self, ctx: &GpuContext) -> Result<&FrameSlot, GpuError> {
        let slot = &self.slots[self.next];
        // SAFETY: the fence belongs to this device.
        unsafe { ctx.device.wait_for_fences(&[*slot.done], true, u64::MAX) }
            .context("vkWaitForFences")?;
        Ok(slot)
    }

    /// Records the next slot's frame with `record` and submits it: it waits for the slot's
    /// acquired image at `wait_stage` and signals `rendered`. Call [`Frames::next`] first.
    pub fn submit(
        &mut self,
        ctx: &GpuContext,
        wait_stage: vk::PipelineStageFlags,
        rendered: vk::Semaphore,
        record: impl FnOnce(vk::CommandBuffer, usize),
    ) -> Result<(), GpuError> {
        let slot = &self.slots[self.next];
        let cmd = slot.cmd.cmd;
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: `next` waited for the slot's last frame, so its command buffer is not in use.
        unsafe {
            ctx.device
                .reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())
                .context("vkResetCommandBuffer")?;
            ctx.device
                .begin_command_buffer(cmd, &begin)
                .context("vkBeginCommandBuffer")?;
        }
        record(cmd, slot.index);
        let waits = [*slot.acquired];
        let stages = [wait_stage];
        let signals = [rendered];
        let cmds = [cmd];
        let submit = [vk::SubmitInfo::default()
            .wait_semaphores(&waits)
            .wait_dst_stage_mask(&stages)
            .command_buffers(&cmds)
            .signal_semaphores(&signals)];
        // SAFETY: recording began above; the fence is signalled (waited in `next`) and is reset
        // only now, just before the submission that signals it again.
        unsafe {
            ctx.device
                .end_command_buffer(cmd)
                .context("vkEndCommandBuffer")?;
            ctx.device
                .reset_fences(&[*slot.done])
                .context("vkResetFences")?;
            ctx.device
                .queue_submit(ctx.queue, &submit, *slot.done)
                .context("vkQueueSubmit")?;
        }
        self.next = (self.next + 1) % self.slots.len();
        Ok(())
    }

    /// Waits until no frame is in flight.
    pub fn idle(&mut self, ctx: &GpuContext) -> Result<Idle<'_>, GpuError> {
        let fences: Vec<vk::Fence> = self.slots.iter().map(|s| *s.done).collect();
        // SAFETY: the fences belong to this device.
        unsafe { ctx.device.wait_for_fences(&fences, true, u64::MAX) }
            .context("vkWaitForFences")?;
        Ok(Idle {
            _frames: PhantomData,
        })
    }

    /// Waits for the last frame submitted in slot `index`, to read its results.
    pub fn wait(&self, ctx: &GpuContext, index: usize) -> Result<(), GpuError> {
        let slot = &self.slots[index];
        // SAFETY: the fence belongs to this device.
        unsafe { ctx.device.wait_for_fences(&[*slot.done], true, u64::MAX) }
            .context("vkWaitForFences")
    }
}
