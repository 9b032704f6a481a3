//! What a frame is drawn into: the colour and depth targets and the host buffer the colour is
//! copied to. Only they depend on the frame's size, so a resize makes only them again (the
//! pipelines take their viewport and scissor per frame).

use ash::vk;

use super::RenderError;
use crate::vk::buffer::{Buffer, Location};
use crate::vk::frame::Idle;
use crate::vk::image::Image;
use crate::vk::{GpuContext, GpuError};

pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

pub struct Targets {
    pub color: Image,
    pub depth: Image,
    /// The last frame's pixels, RGBA8, rows top to bottom.
    pub readback: Buffer,
}

/// Whether the device can draw an image of this size.
pub fn check_image_size(ctx: &GpuContext, width: u32, height: u32) -> Result<(), RenderError> {
    let max = ctx.properties.limits.max_image_dimension2_d;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(GpuError::ImageSize { width, height, max }.into());
    }
    Ok(())
}

impl Targets {
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Result<Targets, RenderError> {
        check_image_size(ctx, width, height)?;
        let extent = vk::Extent2D { width, height };
        Ok(Targets {
            color: Image::new(
                ctx,
                "colour target",
                extent,
                COLOR_FORMAT,
                vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
                vk::ImageAspectFlags::COLOR,
            )?,
            depth: Image::new(
                ctx,
                "depth target",
                extent,
                DEPTH_FORMAT,
                vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
                vk::ImageAspectFlags::DEPTH,
            )?,
            readback: Buffer::new(
                ctx,
                "frame readback",
                u64::from(width) * u64::from(height) * 4,
                vk::BufferUsageFlags::TRANSFER_DST,
                Location::Host,
            )?,
        })
    }

    /// Targets of a new size in place of these, while no frame that draws into them is in
    /// flight.
    pub fn resize(
        &mut self,
        ctx: &GpuContext,
        _idle: &Idle,
        width: u32,
        height: u32,
    ) -> Result<(), RenderError> {
        *self = Targets::new(ctx, width, height)?;
        Ok(())
    }

    pub fn extent(&self) -> vk::Extent2D {
        self.color.extent
    }
}
