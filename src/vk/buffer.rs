//! Buffers with their own memory: host-visible ones are mapped for their whole life.

use ash::vk;

use super::{GpuContext, GpuError, Owned, VkContext};

pub struct Buffer {
    pub buffer: Owned<vk::Buffer>,
    pub size: u64,
    // Declared after the buffer, so that the buffer goes first.
    _memory: Owned<vk::DeviceMemory>,
    mapped: Option<*mut u8>,
}

/// Where a buffer lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// Written or read by the CPU (mapped, coherent).
    Host,
    /// Used by the GPU only (device-local where there is such memory).
    Device,
}

impl Buffer {
    pub fn new(
        ctx: &GpuContext,
        label: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: Location,
    ) -> Result<Buffer, GpuError> {
        let info = vk::BufferCreateInfo::default()
            .size(size.max(4))
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        let device = &ctx.device;
        // SAFETY: valid device and create info.
        let buffer = Owned::new(
            device,
            unsafe { device.create_buffer(&info, None) }.context("vkCreateBuffer")?,
        );
        ctx.label(*buffer, label);
        // SAFETY: the buffer was just created on this device.
        let req = unsafe { device.get_buffer_memory_requirements(*buffer) };
        let wanted = match location {
            Location::Host => {
                vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT
            }
            Location::Device => vk::MemoryPropertyFlags::DEVICE_LOCAL,
        };
        // Device memory where there is some; any memory the buffer can use otherwise.
        let fallback = (location == Location::Device).then_some(vk::MemoryPropertyFlags::empty());
        let memory = allocate(ctx, label, &req, wanted, fallback)?;
        // SAFETY: the memory is unbound and large enough for the buffer.
        unsafe { device.bind_buffer_memory(*buffer, *memory, 0) }.context("vkBindBufferMemory")?;
        let mapped = match location {
            // SAFETY: host-visible memory, mapped once for its whole life (freeing unmaps).
            Location::Host => Some(
                unsafe {
                    device.map_memory(*memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
                }
                .context("vkMapMemory")? as *mut u8,
            ),
            Location::Device => None,
        };
        Ok(Buffer {
            buffer,
            size,
            _memory: memory,
            mapped,
        })
    }

    /// A host buffer holding `data`.
    pub fn with_data<T: bytemuck::Pod>(
        ctx: &GpuContext,
        label: &str,
        usage: vk::BufferUsageFlags,
        data: &[T],
    ) -> Result<Buffer, GpuError> {
        let bytes: &[u8] = bytemuck::cast_slice(data);
        let buffer = Buffer::new(ctx, label, bytes.len() as u64, usage, Location::Host)?;
        buffer.write(0, bytes);
        Ok(buffer)
    }

    /// Copies bytes into a host buffer at `offset`. The caller makes sure the GPU is not using it.
    pub fn write(&self, offset: usize, bytes: &[u8]) {
        let ptr = self.mapped.expect("write goes to a host buffer");
        assert!(
            (offset + bytes.len()) as u64 <= self.size,
            "write past the end of a buffer"
        );
        // SAFETY: the mapping covers `size` bytes and does not overlap `bytes`.
        unsafe { std::ptr::copy_nonoverlapping(bytes.as_ptr(), ptr.add(offset), bytes.len()) };
    }

    /// Records a copy of `region` of this buffer into `to`, into `cmd`, which is recording;
    /// both buffers must outlive the submission.
    pub fn record_copy(
        &self,
        ctx: &GpuContext,
        cmd: vk::CommandBuffer,
        to: &Buffer,
        region: vk::BufferCopy,
    ) {
        // SAFETY: `cmd` is recording; the caller keeps both buffers alive until the
        // submission has finished, and `region` lies inside both.
        unsafe {
            ctx.device
                .cmd_copy_buffer(cmd, *self.buffer, *to.buffer, &[region])
        };
    }

    /// The contents of a host buffer. The caller makes sure the GPU is done writing it.
    pub fn read(&self) -> &[u8] {
        let ptr = self.mapped.expect("read comes from a host buffer");
        // SAFETY: the mapping covers `size` bytes and lives as long as `self`.
        unsafe { std::slice::from_raw_parts(ptr, self.size as usize) }
    }
}

/// Memory for a resource with requirements `req`, of a type with the `wanted` properties (or,
/// failing that, the `fallback` ones), labelled.
pub(super) fn allocate(
    ctx: &GpuContext,
    label: &str,
    req: &vk::MemoryRequirements,
    wanted: vk::MemoryPropertyFlags,
    fallback: Option<vk::MemoryPropertyFlags>,
) -> Result<Owned<vk::DeviceMemory>, GpuError> {
    let type_index = memory_type(ctx, req.memory_type_bits, wanted)
        .or_else(|| fallback.and_then(|f| memory_type(ctx, req.memory_type_bits, f)))
        .ok_or(GpuError::NoMemoryType(wanted))?;
    let alloc = vk::MemoryAllocateInfo::default()
        .allocation_size(req.size)
        .memory_type_index(type_index);
    // SAFETY: a valid allocate info of a memory type the device has.
    let memory = unsafe { ctx.device.allocate_memory(&alloc, None) }.context("vkAllocateMemory")?;
    let memory = Owned::new(&ctx.device, memory);
    ctx.label(*memory, label);
    Ok(memory)
}

fn memory_type(ctx: &GpuContext, bits: u32, wanted: vk::MemoryPropertyFlags) -> Option<u32> {
    (0..ctx.memory.memory_type_count).find(|&i| {
        bits & (1 << i) != 0
            && ctx.memory.memory_types[i as usize]
                .property_flags
                .contains(wanted)
    })
}
