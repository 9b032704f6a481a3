//! The Vulkan backend: it owns Vulkan objects and knows nothing of crowds. One module per
//! concern: the context (instance, device, validation), buffers, images, descriptor sets,
//! shader modules, the pipeline cache, timestamps and the swapchain.

pub mod barrier;
pub mod buffer;
pub mod context;
pub mod descriptors;
pub mod device;
pub mod frame;
pub mod image;
pub mod instance;
pub mod owned;
pub mod pipeline_cache;
pub mod recorder;
pub mod shader;
pub mod swapchain;
pub mod texture;
pub mod timer;

pub use context::{GpuContext, GpuOptions, Surface};
pub use owned::Owned;

use ash::vk;

/// What can go wrong on the GPU side. Each message says what to do about it.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "the Vulkan loader (libvulkan.so.1) could not be loaded ({0}); install it and a driver: \
         `apt-get install libvulkan1 mesa-vulkan-drivers` (Mesa lavapipe runs on the CPU), or your GPU's driver"
    )]
    NoLoader(String),
    #[error(
        "no Vulkan device found; install a driver: `apt-get install mesa-vulkan-drivers` (Mesa lavapipe, on the CPU) or your GPU's driver"
    )]
    NoDevice,
    #[error("no Vulkan device matches '{wanted}'; available: {}", available.join(", "))]
    DeviceNotFound {
        wanted: String,
        available: Vec<String>,
    },
    #[error(
        "validation was asked for, but the Khronos validation layer is not installed: `apt-get install vulkan-validationlayers`"
    )]
    NoValidationLayer,
    #[error("{what} failed: {result}")]
    Vulkan {
        what: &'static str,
        result: vk::Result,
    },
    #[error("image size {width}x{height} is not between 1 and this device's maximum of {max} pixels a side")]
    ImageSize { width: u32, height: u32, max: u32 },
    #[error("no memory type on this device is {0:?}")]
    NoMemoryType(vk::MemoryPropertyFlags),
}

/// Adds what was being done to a Vulkan error code.
pub trait VkContext<T> {
    fn context(self, what: &'static str) -> Result<T, GpuError>;
}

impl<T> VkContext<T> for Result<T, vk::Result> {
    fn context(self, what: &'static str) -> Result<T, GpuError> {
        self.map_err(|result| GpuError::Vulkan { what, result })
    }
}
