//! Vulkan handles that free themselves: an [`Owned`] handle keeps its device alive and destroys
//! the handle when it is dropped, so an early return frees what was made before it, and no
//! caller writes a destroy list.
//!
//! Dropping is the owner's promise that the GPU is done with the object: every submission
//! that used it has been waited for (`GpuContext::submit_and_wait` waits; the viewer's frames
//! keep what they use until their fence signals).

use std::sync::Arc;

use ash::vk;

use super::device::Device;

/// A handle type and how to destroy it.
pub trait Destroy: Copy {
    /// # Safety
    /// `self` was made from `device`, and the GPU no longer uses it.
    unsafe fn destroy(self, device: &ash::Device);
}

macro_rules! destroy_with {
    ($($handle:ty => $method:ident),* $(,)?) => {
        $(impl Destroy for $handle {
            unsafe fn destroy(self, device: &ash::Device) {
                // SAFETY: as the trait requires.
                unsafe { device.$method(self, None) }
            }
        })*
    };
}

destroy_with! {
    vk::Buffer => destroy_buffer,
    vk::DeviceMemory => free_memory,
    vk::Image => destroy_image,
    vk::ImageView => destroy_image_view,
    vk::Pipeline => destroy_pipeline,
    vk::PipelineLayout => destroy_pipeline_layout,
    vk::ShaderModule => destroy_shader_module,
    vk::DescriptorSetLayout => destroy_descriptor_set_layout,
    vk::DescriptorPool => destroy_descriptor_pool,
    vk::QueryPool => destroy_query_pool,
    vk::Fence => destroy_fence,
    vk::Semaphore => destroy_semaphore,
    vk::CommandPool => destroy_command_pool,
    vk::Sampler => destroy_sampler,
}

/// A command buffer and the pool it goes back to.
#[derive(Debug, Clone, Copy)]
pub struct PooledCommandBuffer {
    pub pool: vk::CommandPool,
    pub cmd: vk::CommandBuffer,
}

impl Destroy for PooledCommandBuffer {
    unsafe fn destroy(self, device: &ash::Device) {
        // SAFETY: as the trait requires; the pool outlives its buffers (the context's pool is
        // dropped with the context).
        unsafe { device.free_command_buffers(self.pool, &[self.cmd]) }
    }
}

/// A handle destroyed when dropped.
pub struct Owned<H: Destroy> {
    handle: H,
    device: Arc<Device>,
}

impl<H: Destroy> Owned<H> {
    /// Takes ownership of `handle`, made from `device`.
    pub fn new(device: &Arc<Device>, handle: H) -> Owned<H> {
        Owned {
            handle,
            device: Arc::clone(device),
        }
    }
}

impl<H: Destroy> std::ops::Deref for Owned<H> {
    type Target = H;

    fn deref(&self) -> &H {
        &self.handle
    }
}

impl<H: Destroy> Drop for Owned<H> {
    fn drop(&mut self) {
        // SAFETY: the handle was made from this device (see `new`), and dropping it is the
        // owner's promise that the GPU is done with it (see the module's notes).
        unsafe { self.handle.destroy(&self.device) };
    }
}
