//! Pipeline barriers, said as what must finish and what waits for it.

use ash::vk;

use super::image::subresource_range;
use super::GpuContext;

/// Work and its memory accesses on one side of a barrier.
#[derive(Debug, Clone, Copy)]
pub struct Scope {
    pub stages: vk::PipelineStageFlags,
    pub access: vk::AccessFlags,
}

impl Scope {
    pub const fn new(stages: vk::PipelineStageFlags, access: vk::AccessFlags) -> Scope {
        Scope { stages, access }
    }

    /// Indirect dispatches and draws reading their arguments.
    pub const INDIRECT_READ: Scope = Scope::new(
        vk::PipelineStageFlags::DRAW_INDIRECT,
        vk::AccessFlags::INDIRECT_COMMAND_READ,
    );
    pub const TRANSFER_READ: Scope = Scope::new(
        vk::PipelineStageFlags::TRANSFER,
        vk::AccessFlags::TRANSFER_READ,
    );
    pub const TRANSFER_WRITE: Scope = Scope::new(
        vk::PipelineStageFlags::TRANSFER,
        vk::AccessFlags::TRANSFER_WRITE,
    );
    pub const HOST_READ: Scope =
        Scope::new(vk::PipelineStageFlags::HOST, vk::AccessFlags::HOST_READ);
    pub const COLOR_WRITE: Scope = Scope::new(
        vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT,
        vk::AccessFlags::COLOR_ATTACHMENT_WRITE,
    );
    /// Depth tests reading and writing the depth target.
    pub const DEPTH_READ_WRITE: Scope = Scope::new(
        vk::PipelineStageFlags::from_raw(
            vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS.as_raw()
                | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS.as_raw(),
        ),
        vk::AccessFlags::from_raw(
            vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_READ.as_raw()
                | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw(),
        ),
    );
    /// Presentation's read of a swapchain image, which a semaphore already orders: only the
    /// stage that waits on that semaphore is named.
    pub const PRESENT: Scope = Scope::new(
        vk::PipelineStageFlags::BOTTOM_OF_PIPE,
        vk::AccessFlags::empty(),
    );

    /// Both scopes at once.
    pub const fn and(self, other: Scope) -> Scope {
        Scope::new(
            vk::PipelineStageFlags::from_raw(self.stages.as_raw() | other.stages.as_raw()),
            vk::AccessFlags::from_raw(self.access.as_raw() | other.access.as_raw()),
        )
    }
}

/// An image in a layout, used by a scope.
#[derive(Debug, Clone, Copy)]
pub struct ImageUse {
    pub layout: vk::ImageLayout,
    pub scope: Scope,
}

impl ImageUse {
    pub const fn new(layout: vk::ImageLayout, scope: Scope) -> ImageUse {
        ImageUse { layout, scope }
    }
}

/// Moves a whole single-level image from one use (and layout) to the next.
pub fn image(
    ctx: &GpuContext,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    aspect: vk::ImageAspectFlags,
    before: ImageUse,
    after: ImageUse,
) {
    let barrier = [vk::ImageMemoryBarrier::default()
        .src_access_mask(before.scope.access)
        .dst_access_mask(after.scope.access)
        .old_layout(before.layout)
        .new_layout(after.layout)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(subresource_range(aspect))];
    // SAFETY: as in `memory`; the image belongs to this device.
    unsafe {
        ctx.device.cmd_pipeline_barrier(
            cmd,
            before.scope.stages,
            after.scope.stages,
            vk::DependencyFlags::empty(),
            &[],
            &[],
            &barrier,
        )
    };
}
