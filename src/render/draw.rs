//! The draw pass: every bone of every agent as an instanced box, read in the vertex shader
//! straight from the animation pass's output buffer (no copy through the CPU), over a
//! two-colour ground, into an offscreen RGBA8 target with a depth buffer, copied back to the
//! host for writing images.

use ash::vk;

use super::animate::Animation;
use super::layout::draw as slots;
use super::layout::{DrawParams, GpuBone, Palette};
use super::shaders;
use crate::anim::skeleton::Skeleton;
use crate::render::scene::{self, Camera};
use crate::vk::barrier::{self, ImageUse, Scope};
use crate::vk::buffer::{Buffer, Location};
use crate::vk::descriptors::StorageSet;
use crate::vk::frame::{Idle, FRAMES_IN_FLIGHT};
use crate::vk::image::Image;
use crate::vk::timer::Timer;
use crate::vk::{shader, GpuContext, GpuError, Owned};
use bytemuck::Zeroable;

pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// A box's 12 triangles as indices of its 8 corners (bit 0 of a corner is x, bit 1 y, bit 2
/// z), counter-clockwise seen from outside. Both triangles of a face start at that face's
/// provoking corner, which starts no other face's, so with flat shading the vertex shader
/// runs 8 times a box and each face keeps its own normal (`CORNER_NORMALS` in draw.wgsl).
pub const BOX_INDICES: [u16; 36] = box_indices();

/// Each face's corners counter-clockwise from outside, its provoking corner first:
/// +x, -x, +y, -y, +z, -z.
const BOX_FACES: [[u16; 4]; 6] = [
    [1, 3, 7, 5],
    [0, 4, 6, 2],
    [3, 2, 6, 7],
    [5, 4, 0, 1],
    [6, 4, 5, 7],
    [2, 3, 1, 0],
];

const fn box_indices() -> [u16; 36] {
    let mut out = [0u16; 36];
    let mut face = 0;
    while face < 6 {
        let [a, b, c, d] = BOX_FACES[face];
        let triangles = [a, b, c, a, c, d];
        let mut k = 0;
        while k < 6 {
            out[6 * face + k] = triangles[k];
            k += 1;
        }
        face += 1;
    }
    out
}

pub struct DrawPass {
    bone_pipeline: Owned<vk::Pipeline>,
    ground_pipeline: Owned<vk::Pipeline>,
    wall_pipeline: Owned<vk::Pipeline>,
    pipeline_layout: Owned<vk::PipelineLayout>,
    descriptors: StorageSet,
    timer: Timer,
    _bones: Buffer,
    _walls: Buffer,
    box_indices: Buffer,
    wall_count: u32,
    /// Per-agent colour multipliers; the viewer highlights the selected agent.
    tints: Buffer,
    _palette: Buffer,
    color: Image,
    depth: Image,
    readback: Buffer,
    bone_count: u32,
    agent_count: u32,
    joint_count: u32,
    ground_size: f32,
}

/// GPU times of one rendered frame, when the device has timestamps.
#[derive(Debug, Clone, Copy, Default)]
pub struct FrameTiming {
    pub compute_ns: Option<f64>,
    pub draw_ns: Option<f64>,
}

/// Whether the device can draw an image of this size.
pub fn check_image_size(ctx: &GpuContext, width: u32, height: u32) -> Result<(), GpuError> {
    let max = ctx.properties.limits.max_image_dimension2_d;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(GpuError::ImageSize { width, height, max });
    }
    Ok(())
}

impl DrawPass {
    /// Draws `agents` bodies of `skeleton` from the matrices `animation` writes, on a ground
    /// of side `ground_size`, with the obstacles' `walls`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        ctx: &GpuContext,
        skeleton: &Skeleton,
        agents: usize,
        ground_size: f32,
        walls: &[scene::WallBox],
        animation: &dyn Animation,
        width: u32,
        height: u32,
    ) -> Result<DrawPass, GpuError> {
        if !ctx.dynamic_rendering {
            return Err(GpuError::NeedsVulkan13(ctx.device_name()));
        }
        check_image_size(ctx, width, height)?;
        let bones: Vec<GpuBone> = scene::bone_colors(skeleton)
            .into_iter()
            .map(|(j, color)| {
                let b = skeleton.joints()[j]
                    .bone
                    .expect("bone_colors lists joints with boxes");
                GpuBone {
                    center: b.center.to_array(),
                    joint: j as u32,
                    size: b.size.to_array(),
                    pad: 0,
                    rotation: b.rotation.to_array(),
                    color,
                }
            })
            .collect();
        let tints: Vec<[f32; 4]> = (0..agents).map(scene::agent_tint).collect();
        let palette = Palette {
            ground_light: scene::GROUND_LIGHT,
            ground_dark: scene::GROUND_DARK,
            surroundings: scene::SURROUNDINGS,
        };
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let bone_buffer = Buffer::with_data(ctx, "bones", storage, &bones)?;
        let tints = Buffer::with_data(ctx, "agent tints", storage, &tints)?;
        let palette = Buffer::with_data(ctx, "palette", storage, &[palette])?;
        let wall_boxes: Vec<GpuBone> = walls
            .iter()
            .map(|w| GpuBone {
                center: w.center.to_array(),
                joint: 0,
                size: w.size.to_array(),
                pad: 0,
                rotation: glam::Quat::from_rotation_y(w.yaw).to_array(),
                color: scene::WALL,
            })
            .collect();
        // A storage buffer holds something: one unused box when there are no walls.
        let placeholder = [GpuBone::zeroed()];
        let wall_data = if wall_boxes.is_empty() {
            &placeholder[..]
        } else {
            &wall_boxes
        };
        let wall_buffer = Buffer::with_data(ctx, "obstacle walls", storage, wall_data)?;
        let box_indices = Buffer::with_data(
            ctx,
            "box indices",
            vk::BufferUsageFlags::INDEX_BUFFER,
            &BOX_INDICES,
        )?;
        let extent = vk::Extent2D { width, height };
        let color = Image::new(
            ctx,
            "colour target",
            extent,
            COLOR_FORMAT,
            vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
            vk::ImageAspectFlags::COLOR,
        )?;
        let depth = Image::new(
            ctx,
            "depth target",
            extent,
            DEPTH_FORMAT,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            vk::ImageAspectFlags::DEPTH,
        )?;
        let readback = Buffer::new(
            ctx,
            "frame readback",
            u64::from(width) * u64::from(height) * 4,
            vk::BufferUsageFlags::TRANSFER_DST,
            Location::Host,
        )?;

        let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        let bound = [
            (slots::MATRICES, animation.output()),
            (slots::BONES, &bone_buffer),
            (slots::TINTS, &tints),
            (slots::PALETTE, &palette),
            (slots::WALLS, &wall_buffer),
        ];
        let descriptors = StorageSet::new(ctx, "draw", stages, &bound)?;
        let pipeline_layout =
            descriptors.pipeline_layout(ctx, "draw", stages, std::mem::size_of::<DrawParams>())?;
        let module = shader::create_module(ctx, "draw.wgsl", shaders::DRAW_SPV)?;
        let pipeline = |vertex, fragment, cull, label| {
            let pipeline = create_pipeline(ctx, *module, *pipeline_layout, vertex, fragment, cull)?;
            ctx.label(*pipeline, label);
            Ok::<_, GpuError>(pipeline)
        };
        let bone_pipeline = pipeline(
            slots::BONE_VERTEX,
            slots::BONE_FRAGMENT,
            vk::CullModeFlags::BACK,
            "bone pipeline",
        )?;
        let ground_pipeline = pipeline(
            slots::GROUND_VERTEX,
            slots::GROUND_FRAGMENT,
            vk::CullModeFlags::NONE,
            "ground pipeline",
        )?;
        let wall_pipeline = pipeline(
            slots::WALL_VERTEX,
            slots::BONE_FRAGMENT,
            vk::CullModeFlags::BACK,
            "wall pipeline",
        )?;
        Ok(DrawPass {
            bone_pipeline,
            ground_pipeline,
            wall_pipeline,
            _walls: wall_buffer,
            box_indices,
            wall_count: wall_boxes.len() as u32,
            pipeline_layout,
            descriptors,
            timer: Timer::new(ctx, "draw timestamps", FRAMES_IN_FLIGHT)?,
            _bones: bone_buffer,
            tints,
            _palette: palette,
            color,
            depth,
            readback,
            bone_count: bones.len() as u32,
            agent_count: agents as u32,
            joint_count: skeleton.len() as u32,
            ground_size,
        })
    }

    pub fn width(&self) -> u32 {
        self.color.extent.width
    }

    pub fn height(&self) -> u32 {
        self.color.extent.height
    }

    /// Animates the crowd at time `t` and draws it from `camera`, in one submission: compute,
    /// a barrier, the draw, the copy to the host. Waits for the GPU; the pixels are then in
    /// [`DrawPass::pixels`].
    pub fn render(
        &self,
        ctx: &GpuContext,
        animation: &dyn Animation,
        t: f32,
        camera: &Camera,
    ) -> Result<FrameTiming, GpuError> {
        ctx.submit_and_wait(|cmd| self.record_frame(ctx, cmd, 0, animation, t, camera, true))?;
        self.timing(ctx, 0, animation)
    }

    /// Records a frame into `cmd`, timed in frame slot `slot`: compute, draw, and with
    /// `to_host` the copy to the host. The colour target is left in `TRANSFER_SRC_OPTIMAL`,
    /// ready to be copied or blitted.
    #[allow(clippy::too_many_arguments)]
    pub fn record_frame(
        &self,
        ctx: &GpuContext,
        cmd: vk::CommandBuffer,
        slot: usize,
        animation: &dyn Animation,
        t: f32,
        camera: &Camera,
        to_host: bool,
    ) {
        let extent = self.color.extent;
        let params = DrawParams {
            view_proj: camera
                .view_proj(extent.width as f32 / extent.height as f32)
                .to_cols_array_2d(),
            light: camera.light_direction().extend(scene::AMBIENT).to_array(),
            bone_count: self.bone_count,
            joint_count: self.joint_count,
            ground_size: self.ground_size,
            checker_size: checker_size(self.ground_size),
        };
        animation.record(ctx, cmd, t, slot);
        self.record_draw(ctx, cmd, slot, &params, to_host);
    }

    /// GPU times of the last frame in slot `slot`, once its submission has finished.
    pub fn timing(
        &self,
        ctx: &GpuContext,
        slot: usize,
        animation: &dyn Animation,
    ) -> Result<FrameTiming, GpuError> {
        Ok(FrameTiming {
            compute_ns: animation.compute_ns(ctx, slot)?,
            draw_ns: self.timer.read_ns(ctx, slot)?,
        })
    }

    /// Changes an agent's colour multiplier (the viewer highlights the selected agent), while
    /// no frame that draws is in flight.
    pub fn set_tint(&self, _idle: &Idle, agent: usize, tint: [f32; 4]) {
        self.tints.write(
            agent * std::mem::size_of_val(&tint),
            bytemuck::bytes_of(&tint),
        );
    }

    /// The colour target, in `TRANSFER_SRC_OPTIMAL` after a recorded frame.
    pub fn color_image(&self) -> vk::Image {
        *self.color.image
    }

    /// Records the draw into `cmd`, which is recording outside rendering; the objects it uses
    /// belong to this pass, which outlives the submission.
    fn record_draw(
        &self,
        ctx: &GpuContext,
        cmd: vk::CommandBuffer,
        slot: usize,
        params: &DrawParams,
        to_host: bool,
    ) {
        let d = &ctx.device;
        let extent = self.color.extent;
        // The compute shader's matrices are read by the vertex shader; the previous frame's
        // copy and depth writes finish before this frame overwrites the targets.
        barrier::memory(ctx, cmd, Scope::COMPUTE_WRITE, Scope::VERTEX_READ);
        barrier::image(
            ctx,
            cmd,
            *self.color.image,
            vk::ImageAspectFlags::COLOR,
            ImageUse::new(
                vk::ImageLayout::UNDEFINED,
                Scope::new(vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::empty()),
            ),
            ImageUse::new(
                vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
                Scope::COLOR_WRITE,
            ),
        );
        barrier::image(
            ctx,
            cmd,
            *self.depth.image,
            vk::ImageAspectFlags::DEPTH,
            ImageUse::new(vk::ImageLayout::UNDEFINED, Scope::DEPTH_READ_WRITE),
            ImageUse::new(
                vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
                Scope::DEPTH_READ_WRITE,
            ),
        );
        self.timer.start(ctx, cmd, slot);
        // SAFETY: `cmd` is recording (see above); the targets are in the layouts the barriers
        // just set, and every bound object belongs to this pass.
        unsafe {
            let color_attachment = [vk::RenderingAttachmentInfo::default()
                .image_view(*self.color.view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::STORE)
                .clear_value(vk::ClearValue {
                    color: vk::ClearColorValue {
                        float32: scene::SKY,
                    },
                })];
            let depth_attachment = vk::RenderingAttachmentInfo::default()
                .image_view(*self.depth.view)
                .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::DONT_CARE)
                .clear_value(vk::ClearValue {
                    depth_stencil: vk::ClearDepthStencilValue {
                        depth: 1.0,
                        stencil: 0,
                    },
                });
            let area = vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            };
            let rendering = vk::RenderingInfo::default()
                .render_area(area)
                .layer_count(1)
                .color_attachments(&color_attachment)
                .depth_attachment(&depth_attachment);
            d.cmd_begin_rendering(cmd, &rendering);
            d.cmd_set_viewport(
                cmd,
                0,
                &[vk::Viewport {
                    x: 0.0,
                    y: 0.0,
                    width: extent.width as f32,
                    height: extent.height as f32,
                    min_depth: 0.0,
                    max_depth: 1.0,
                }],
            );
            d.cmd_set_scissor(cmd, 0, &[area]);
            d.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                *self.pipeline_layout,
                0,
                &[self.descriptors.set],
                &[],
            );
            d.cmd_push_constants(
                cmd,
                *self.pipeline_layout,
                vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                0,
                bytemuck::bytes_of(params),
            );
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, *self.ground_pipeline);
            d.cmd_draw(cmd, 6, 1, 0, 0);
            let indices = BOX_INDICES.len() as u32;
            d.cmd_bind_index_buffer(cmd, *self.box_indices.buffer, 0, vk::IndexType::UINT16);
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, *self.bone_pipeline);
            d.cmd_draw_indexed(cmd, indices, self.agent_count * self.bone_count, 0, 0, 0);
            if self.wall_count > 0 {
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, *self.wall_pipeline);
                d.cmd_draw_indexed(cmd, indices, self.wall_count, 0, 0, 0);
            }
            d.cmd_end_rendering(cmd);
        }
        self.timer.stop(ctx, cmd, slot);
        barrier::image(
            ctx,
            cmd,
            *self.color.image,
            vk::ImageAspectFlags::COLOR,
            ImageUse::new(
                vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
                Scope::COLOR_WRITE,
            ),
            ImageUse::new(vk::ImageLayout::TRANSFER_SRC_OPTIMAL, Scope::TRANSFER_READ),
        );
        if !to_host {
            return;
        }
        let region = [vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(vk::ImageAspectFlags::COLOR)
                    .layer_count(1),
            )
            .image_extent(vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            })];
        // SAFETY: `cmd` is recording outside rendering; the image is in TRANSFER_SRC_OPTIMAL and
        // the buffer holds the whole image.
        unsafe {
            d.cmd_copy_image_to_buffer(
                cmd,
                *self.color.image,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                *self.readback.buffer,
                &region,
            )
        };
        barrier::memory(ctx, cmd, Scope::TRANSFER_WRITE, Scope::HOST_READ);
    }

    /// The last rendered frame: RGBA8, rows top to bottom.
    pub fn pixels(&self) -> &[u8] {
        self.readback.read()
    }
}

/// Checker cells of about 1/15 of the ground, rounded to whole metres.
pub fn checker_size(ground_size: f32) -> f32 {
    (ground_size / 15.0).round().max(1.0)
}

fn create_pipeline(
    ctx: &GpuContext,
    module: vk::ShaderModule,
    layout: vk::PipelineLayout,
    vertex: &std::ffi::CStr,
    fragment: &std::ffi::CStr,
    cull: vk::CullModeFlags,
) -> Result<Owned<vk::Pipeline>, GpuError> {
    let stages = [
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(module)
            .name(vertex),
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::FRAGMENT)
            .module(module)
            .name(fragment),
    ];
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default();
    let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
        .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default()
        .viewport_count(1)
        .scissor_count(1);
    // Box faces are counter-clockwise seen from outside. Vulkan's framebuffer y points down and
    // the projection flips y to match, which leaves that winding counter-clockwise on screen.
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(cull)
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0);
    let multisample = vk::PipelineMultisampleStateCreateInfo::default()
        .rasterization_samples(vk::SampleCountFlags::TYPE_1);
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(true)
        .depth_write_enable(true)
        .depth_compare_op(vk::CompareOp::LESS);
    let blend_attachment = [vk::PipelineColorBlendAttachmentState::default()
        .color_write_mask(vk::ColorComponentFlags::RGBA)];
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachment);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let color_formats = [COLOR_FORMAT];
    let mut rendering = vk::PipelineRenderingCreateInfo::default()
        .color_attachment_formats(&color_formats)
        .depth_attachment_format(DEPTH_FORMAT);
    let info = [vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&input_assembly)
        .viewport_state(&viewport)
        .rasterization_state(&raster)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(layout)
        .push_next(&mut rendering)];
    // SAFETY: the create info and everything it points to live until the call returns.
    unsafe {
        ctx.device
            .create_graphics_pipelines(vk::PipelineCache::null(), &info, None)
    }
    .map(|p| Owned::new(&ctx.device, p[0]))
    .map_err(|(_, result)| GpuError::Vulkan {
        what: "vkCreateGraphicsPipelines",
        result,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn corner(c: u16) -> Vec3 {
        Vec3::new(
            f32::from(c & 1),
            f32::from((c >> 1) & 1),
            f32::from((c >> 2) & 1),
        ) - Vec3::splat(0.5)
    }

    /// CORNER_NORMALS as draw.wgsl defines it.
    fn shader_corner_normals() -> Vec<Vec3> {
        let wgsl = include_str!("../../shaders/draw.wgsl");
        let table = wgsl
            .split("const CORNER_NORMALS")
            .nth(1)
            .and_then(|rest| rest.split(");").next())
            .expect("draw.wgsl defines CORNER_NORMALS");
        table
            .split("vec3<f32>(")
            .skip(1)
            .map(|v| {
                let n: Vec<f32> = v
                    .split(')')
                    .next()
                    .unwrap()
                    .split(',')
                    .map(|x| x.trim().parse().unwrap())
                    .collect();
                Vec3::new(n[0], n[1], n[2])
            })
            .collect()
    }

    #[test]
    fn every_triangle_faces_out_and_starts_at_a_corner_with_its_normal() {
        let normals = shader_corner_normals();
        assert_eq!(normals.len(), 8);
        let mut provoking = Vec::new();
        for triangle in BOX_INDICES.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| corner(triangle[k]));
            let normal = (b - a).cross(c - a).normalize();
            // Outward: the normal points the way of the triangle's centre from the box's.
            assert!(normal.dot(a + b + c) > 0.0, "{triangle:?} faces in");
            assert_eq!(normals[triangle[0] as usize], normal, "{triangle:?}");
            provoking.push(triangle[0]);
        }
        provoking.dedup();
        let mut distinct = provoking.clone();
        distinct.sort();
        distinct.dedup();
        assert_eq!(
            distinct.len(),
            6,
            "one provoking corner per face: {provoking:?}"
        );
    }
}
