//! Presenting to the window: the surface, its swapchain (made again when the window resizes or
//! the swapchain goes out of date), a semaphore per swapchain image for presentation to wait
//! on, and the frames in flight.

use ash::vk;

use crate::vk::barrier::{self, ImageUse, Scope};
use crate::vk::frame::{Frames, Idle};
use crate::vk::swapchain::Swapchain;
use crate::vk::{GpuContext, GpuError, Owned, Surface, VkContext};

/// What became of a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Presented {
    /// Drawn in this frame slot and presented.
    Shown(usize),
    /// Drawn in this slot, but the swapchain no longer fits the window: make it again.
    Stale(usize),
    /// No swapchain image to draw into: make the swapchain again.
    NoImage,
}

/// Field order is drop order: the swapchain and its semaphores before the surface.
pub struct Presenter {
    swapchain: Option<Swapchain>,
    /// Signalled when the frame drawn into image i is ready to present.
    rendered: Vec<Owned<vk::Semaphore>>,
    frames: Frames,
    surface: Surface,
}

impl Presenter {
    pub fn new(ctx: &GpuContext, surface: Surface) -> Result<Presenter, GpuError> {
        Ok(Presenter {
            swapchain: None,
            rendered: Vec::new(),
            frames: Frames::new(ctx)?,
            surface,
        })
    }

    /// The swapchain's size, once there is one.
    pub fn extent(&self) -> Option<vk::Extent2D> {
        self.swapchain.as_ref().map(|s| s.extent)
    }

    /// Waits until no frame is in flight, for host writes to what the frames read.
    pub fn idle(&mut self, ctx: &GpuContext) -> Result<Idle<'_>, GpuError> {
        self.frames.idle(ctx)
    }

    /// Makes the swapchain again for a window of `width` x `height`, once no frame is in
    /// flight (the old swapchain and its semaphores go then).
    pub fn rebuild(&mut self, ctx: &GpuContext, width: u32, height: u32) -> Result<(), GpuError> {
        self.settle(ctx)?;
        let swapchain = Swapchain::new(ctx, &self.surface, width, height, self.swapchain.as_ref())?;
        self.rendered = (0..swapchain.images.len())
            .map(|i| {
                let s = ctx.semaphore()?;
                ctx.label(*s, &format!("swapchain image {i} rendered"));
                Ok(s)
            })
            .collect::<Result<_, GpuError>>()?;
        self.swapchain = Some(swapchain);
        Ok(())
    }

    /// Records a frame with `record` (given the command buffer and the frame slot), blits the
    /// image it leaves in `TRANSFER_SRC_OPTIMAL` to the window and presents it, without
    /// waiting for it. Says which slot the frame used, and whether the swapchain must be made
    /// again (`Presented::Stale`; no frame was drawn when there was no image to draw into).
    pub fn present(
        &mut self,
        ctx: &GpuContext,
        color: vk::Image,
        record: impl FnOnce(vk::CommandBuffer, usize),
    ) -> Result<Presented, GpuError> {
        let Some(swapchain) = &self.swapchain else {
            return Ok(Presented::NoImage);
        };
        let acquired = *self.frames.next(ctx)?.acquired;
        let Some(index) = swapchain.acquire(acquired)? else {
            return Ok(Presented::NoImage);
        };
        let image = swapchain.images[index as usize];
        let extent = swapchain.extent;
        let rendered = *self.rendered[index as usize];
        let mut slot = 0;
        self.frames
            .submit(ctx, vk::PipelineStageFlags::TRANSFER, rendered, |cmd, s| {
                slot = s;
                record(cmd, s);
                blit_to_swapchain(ctx, cmd, color, image, extent);
            })?;
        Ok(match swapchain.present(ctx.queue, index, rendered)? {
            true => Presented::Shown(slot),
            false => Presented::Stale(slot),
        })
    }

    /// Waits until no frame is in flight and presentation has waited on every `rendered`
    /// semaphore: no fence says when a present has, so the queue must be idle before the
    /// semaphores (or the swapchain) go.
    pub fn settle(&mut self, ctx: &GpuContext) -> Result<(), GpuError> {
        self.frames.idle(ctx)?;
        // SAFETY: the queue belongs to this device; nothing else submits to it meanwhile.
        unsafe { ctx.device.queue_wait_idle(ctx.queue) }.context("vkQueueWaitIdle")
    }

    /// Waits for the last frame drawn in frame slot `slot`, to read its timestamps.
    pub fn wait(&self, ctx: &GpuContext, slot: usize) -> Result<(), GpuError> {
        self.frames.wait(ctx, slot)
    }
}

/// Copies the colour target (in `TRANSFER_SRC_OPTIMAL`) onto a swapchain image, scaled and
/// converted to its format, and makes the image ready to present.
fn blit_to_swapchain(
    ctx: &GpuContext,
    cmd: vk::CommandBuffer,
    src: vk::Image,
    dst: vk::Image,
    extent: vk::Extent2D,
) {
    let color = vk::ImageAspectFlags::COLOR;
    // The acquire semaphore's wait (at TRANSFER) orders presentation's earlier read.
    let acquired = Scope::new(vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::empty());
    let dst_use = ImageUse::new(vk::ImageLayout::TRANSFER_DST_OPTIMAL, Scope::TRANSFER_WRITE);
    barrier::image(
        ctx,
        cmd,
        dst,
        color,
        ImageUse::new(vk::ImageLayout::UNDEFINED, acquired),
        dst_use,
    );
    let corner = vk::Offset3D {
        x: extent.width as i32,
        y: extent.height as i32,
        z: 1,
    };
    let layers = vk::ImageSubresourceLayers::default()
        .aspect_mask(color)
        .layer_count(1);
    let region = [vk::ImageBlit::default()
        .src_subresource(layers)
        .src_offsets([vk::Offset3D::default(), corner])
        .dst_subresource(layers)
        .dst_offsets([vk::Offset3D::default(), corner])];
    // SAFETY: `cmd` is recording outside rendering; `src` holds the finished frame in
    // TRANSFER_SRC_OPTIMAL and `dst` was just moved to TRANSFER_DST_OPTIMAL.
    unsafe {
        ctx.device.cmd_blit_image(
            cmd,
            src,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            dst,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &region,
            vk::Filter::NEAREST,
        )
    };
    barrier::image(
        ctx,
        cmd,
        dst,
        color,
        dst_use,
        ImageUse::new(vk::ImageLayout::PRESENT_SRC_KHR, Scope::PRESENT),
    );
}
