//! The draw pass: a cull pass in compute picks each agent's level of detail and lists the
//! agents in view (render::lod, shaders/cull.wgsl); then each level is one indirect, instanced
//! draw of its boxes, placed in the vertex shader straight from the animation pass's output
//! buffer (nothing of the crowd goes through the CPU), over a two-colour ground, into an
//! offscreen RGBA8 target with a depth buffer, copied back to the host for writing images.
//!
//! One file of about 650 lines: `DrawPass::new` binds one descriptor set for the cull, skin and
//! draw pipelines, and `record_draw` is one rendering scope; the boxes (render::boxes), the
//! cull pass (render::cull), the targets (render::targets) and the mesh (render::mesh) are
//! their own files.

use ash::vk;

use super::animate::Animation;
use super::boxes::{wall_bones, LevelGeometry, BOX_INDICES};
use super::cull::{CullLists, CullPass};
use super::layout::draw as slots;
use super::layout::{
    CullParams, DrawParams, GpuBone, GpuDrawArgs, GpuMeshVertex, JointMatrix, Palette,
};
use super::lod::{BodyBoxes, Level, LodSettings};
use super::mesh::{MeshData, MeshLook};
use super::shaders;
use super::targets::{Targets, COLOR_FORMAT, DEPTH_FORMAT};
use super::RenderError;
use crate::render::scene::{self, Camera};
use crate::vk::barrier::Scope;
use crate::vk::buffer::{Buffer, Location};
use crate::vk::descriptors::{EntryUses, StorageSet};
use crate::vk::frame::{Idle, FRAMES_IN_FLIGHT};
use crate::vk::image::{whole_color_copy, Image};
use crate::vk::recorder::{Access, Recorder, Use};
use crate::vk::timer::Timer;
use crate::vk::{shader, GpuContext, Owned};
use bytemuck::Zeroable;

/// What the draw pipelines' stages read of the set.
const DRAW_USES: EntryUses = EntryUses {
    entry: c"draw stages",
    reads: &slots::DRAW_READS,
    writes: &[],
};

pub struct DrawPass {
    cull: CullPass,
    bone_pipeline: Owned<vk::Pipeline>,
    impostor_pipeline: Owned<vk::Pipeline>,
    ground_pipeline: Owned<vk::Pipeline>,
    wall_pipeline: Owned<vk::Pipeline>,
    pipeline_layout: Owned<vk::PipelineLayout>,
    descriptors: StorageSet,
    /// [`DRAW_USES`] of the set, at the vertex and fragment stages.
    draw_uses: Vec<Use>,
    timer: Timer,
    _bones: Buffer,
    _walls: Buffer,
    box_indices: Buffer,
    wall_count: u32,
    /// Per level: where its boxes start in the bones buffer, and how many a body has.
    level_boxes: [(u32, u32); 3],
    /// Per level: where its indices start in the body index buffer, and how many a body has.
    level_indices: [(u32, u32); 3],
    body_indices: Buffer,
    /// The skinned mesh the near and middle levels draw instead of boxes, if any.
    mesh: Option<MeshLook>,
    /// Bound at the mesh's bindings when there is none.
    _mesh_placeholder: (Buffer, Buffer),
    radius: f32,
    lod: LodSettings,
    show_levels: bool,
    /// Per-agent colour multipliers; the viewer highlights the selected agent.
    tints: Buffer,
    _palette: Buffer,
    targets: Targets,
    agent_count: u32,
    joint_count: u32,
    ground_size: f32,
}

/// GPU times of one rendered frame, when the device has timestamps.
#[derive(Debug, Clone, Copy, Default)]
pub struct FrameTiming {
    pub compute_ns: Option<f64>,
    pub draw_ns: Option<f64>,
    /// The skin pass alone (within the draw's time), for a skinned mesh.
    pub skin_ns: Option<f64>,
}

impl DrawPass {
    /// Draws `agents` of `bodies` from the matrices `animation` writes, on a ground of side
    /// `ground_size`, with the obstacles' `walls`, at the default levels of detail.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        ctx: &GpuContext,
        bodies: &BodyBoxes,
        agents: usize,
        ground_size: f32,
        walls: &[scene::WallBox],
        animation: &dyn Animation,
        width: u32,
        height: u32,
    ) -> Result<DrawPass, RenderError> {
        if !ctx.dynamic_rendering {
            return Err(RenderError::NeedsVulkan13(ctx.device_name()));
        }
        let targets = Targets::new(ctx, width, height)?;
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let mesh_placeholder = (
            Buffer::with_data(ctx, "no mesh vertices", storage, &[GpuMeshVertex::zeroed()])?,
            Buffer::with_data(
                ctx,
                "no inverse binds",
                storage,
                &[JointMatrix::from_mat4(&glam::Mat4::IDENTITY)],
            )?,
        );
        let LevelGeometry {
            bones,
            indices,
            level_boxes,
            mut level_indices,
        } = LevelGeometry::new(bodies, agents);
        let tints: Vec<[f32; 4]> = (0..agents).map(scene::agent_tint).collect();
        let palette = Palette {
            ground_light: scene::GROUND_LIGHT,
            ground_dark: scene::GROUND_DARK,
            surroundings: scene::SURROUNDINGS,
            mesh_color: bodies.mesh().map_or([1.0; 4], |m| m.base_color),
        };
        let mesh = bodies
            .mesh()
            .map(|m| {
                let atlas = bodies
                    .impostor()
                    .expect("a mesh's bodies have its impostor");
                MeshData::upload(ctx, m, atlas, agents, bodies.joint_count())
            })
            .transpose()?;
        if let Some(mesh) = &mesh {
            level_indices[Level::Near as usize] = (0, mesh.index_count);
            level_indices[Level::Middle as usize] = (mesh.index_count, mesh.middle_index_count);
        }
        let mesh_bindings = match &mesh {
            Some(m) => m.bindings(),
            None => [
                (slots::MESH_VERTICES, &mesh_placeholder.0),
                (slots::INVERSE_BINDS, &mesh_placeholder.1),
                (slots::SKIN_MATRICES, &mesh_placeholder.1),
                (slots::SKINNED_POSITIONS, &mesh_placeholder.1),
            ],
        };
        let bone_buffer = Buffer::with_data(ctx, "bones", storage, &bones)?;
        let tints = Buffer::with_data(ctx, "agent tints", storage, &tints)?;
        let palette = Buffer::with_data(ctx, "palette", storage, &[palette])?;
        let wall_boxes = wall_bones(walls);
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
        let body_indices = Buffer::with_data(
            ctx,
            "body indices",
            vk::BufferUsageFlags::INDEX_BUFFER,
            &indices,
        )?;
        let lists = CullLists::new(ctx, agents, level_indices[Level::Far as usize].1)?;
        let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        let bound = [
            (slots::MATRICES, animation.output()),
            (slots::BONES, &bone_buffer),
            (slots::TINTS, &tints),
            (slots::PALETTE, &palette),
            (slots::WALLS, &wall_buffer),
        ];
        let bound: Vec<_> = bound
            .into_iter()
            .chain(lists.bindings())
            .chain(mesh_bindings)
            .collect();
        let descriptors =
            StorageSet::new(ctx, "draw", stages | vk::ShaderStageFlags::COMPUTE, &bound)?;
        let pipeline_layout =
            descriptors.pipeline_layout(ctx, "draw", stages, std::mem::size_of::<DrawParams>())?;
        let cull = CullPass::new(ctx, lists, &descriptors)?;
        let module = shader::create_module(ctx, "draw.wgsl", shaders::DRAW_SPV)?;
        let pipeline = |vertex, fragment, cull, label| {
            shader::graphics_pipeline(
                ctx,
                *module,
                *pipeline_layout,
                vertex,
                fragment,
                cull,
                (COLOR_FORMAT, DEPTH_FORMAT),
                label,
            )
        };
        let mesh = mesh
            .map(|data| MeshLook::new(ctx, data, *module, &descriptors, *cull.layout))
            .transpose()?;
        let bone_pipeline = pipeline(
            slots::BONE_VERTEX,
            slots::BONE_FRAGMENT,
            vk::CullModeFlags::BACK,
            "bone pipeline",
        )?;
        let impostor_pipeline = pipeline(
            slots::IMPOSTOR_VERTEX,
            slots::BONE_FRAGMENT,
            vk::CullModeFlags::NONE,
            "impostor pipeline",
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
            cull,
            bone_pipeline,
            impostor_pipeline,
            ground_pipeline,
            wall_pipeline,
            _walls: wall_buffer,
            box_indices,
            wall_count: wall_boxes.len() as u32,
            level_boxes,
            level_indices,
            body_indices,
            mesh,
            _mesh_placeholder: mesh_placeholder,
            radius: bodies.radius(),
            lod: LodSettings::default(),
            show_levels: false,
            pipeline_layout,
            draw_uses: descriptors.uses(
                &DRAW_USES,
                vk::PipelineStageFlags::VERTEX_SHADER | vk::PipelineStageFlags::FRAGMENT_SHADER,
            ),
            descriptors,
            timer: Timer::new(ctx, "draw timestamps", FRAMES_IN_FLIGHT)?,
            _bones: bone_buffer,
            tints,
            _palette: palette,
            targets,
            agent_count: agents as u32,
            joint_count: bodies.joint_count() as u32,
            ground_size,
        })
    }

    /// The levels of detail from the next frame on, and whether bodies are coloured by level.
    pub fn set_lod(&mut self, lod: LodSettings, show_levels: bool) {
        self.lod = lod;
        self.show_levels = show_levels;
    }

    /// Bodies drawn at the near, middle and far levels in the last frame copied to the host.
    pub fn level_counts(&self) -> [u32; 3] {
        self.cull.lists.level_counts()
    }

    /// Triangles drawn and vertices skinned in the last frame copied to the host, from its
    /// level counts: every body's triangles at its level (a far one's impostor too), and the
    /// vertices its level's triangles use for each body drawn as the mesh.
    pub fn frame_load(&self) -> (u64, u64) {
        let counts = self.level_counts();
        let triangles = counts
            .iter()
            .zip(&self.level_indices)
            .map(|(&n, &(_, indices))| u64::from(n) * u64::from(indices) / 3)
            .sum();
        let skinned = self.mesh.as_ref().map_or(0, |mesh| {
            u64::from(counts[0]) * u64::from(mesh.data.vertex_count)
                + u64::from(counts[1]) * u64::from(mesh.data.middle_vertex_count)
        });
        (triangles, skinned)
    }

    /// What the cull pass listed in the last frame ([`CullLists::read_drawn`]).
    pub fn read_drawn(&self, ctx: &GpuContext) -> Result<([Vec<u32>; 3], Vec<u32>), RenderError> {
        self.cull.lists.read_drawn(ctx)
    }

    /// Test mode: the skinned positions of agent `agent`'s mesh vertices, as the vertex shader
    /// makes them, from the last rendered frame's skinning matrices; `None` without a mesh.
    pub fn skinned_positions(
        &self,
        ctx: &GpuContext,
        agent: u32,
    ) -> Result<Option<Vec<glam::Vec3>>, RenderError> {
        let Some(mesh) = &self.mesh else {
            return Ok(None);
        };
        let buffer = &mesh.data.skinned_positions;
        let host = Buffer::new(
            ctx,
            "skinned positions readback",
            buffer.size,
            vk::BufferUsageFlags::TRANSFER_DST,
            Location::Host,
        )?;
        let params = DrawParams {
            joint_count: self.joint_count,
            visible_offset: agent,
            ..DrawParams::zeroed()
        };
        let vertices = (buffer.size / 16) as u32;
        ctx.submit_and_wait(|cmd| {
            let mut rec = Recorder::new(ctx, cmd);
            let dispatch = shader::Dispatch {
                pipeline: *mesh.skinned.pipeline,
                layout: *mesh.skinned_layout,
                set: self.descriptors.set,
                push: bytemuck::bytes_of(&params),
            };
            rec.dispatch(&mesh.skinned.uses, &dispatch, vertices.div_ceil(64));
            rec.read_back(buffer, &host);
        })?;
        let values: &[[f32; 4]] = bytemuck::cast_slice(host.read());
        Ok(Some(
            values
                .iter()
                .map(|v| glam::Vec3::new(v[0], v[1], v[2]))
                .collect(),
        ))
    }

    /// Draws at `width` x `height` from the next frame on: only the targets are made again.
    pub fn resize(
        &mut self,
        ctx: &GpuContext,
        idle: &Idle,
        width: u32,
        height: u32,
    ) -> Result<(), RenderError> {
        self.targets.resize(ctx, idle, width, height)
    }

    pub fn width(&self) -> u32 {
        self.targets.color.extent.width
    }

    pub fn height(&self) -> u32 {
        self.targets.color.extent.height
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
    ) -> Result<FrameTiming, RenderError> {
        ctx.submit_and_wait(|cmd| {
            self.record_frame(&mut Recorder::new(ctx, cmd), 0, animation, t, camera, true)
        })?;
        self.timing(ctx, 0, animation)
    }

    /// Poses the crowd at `t` and runs the cull pass alone from `camera`, drawing nothing:
    /// each agent's level moves on as it would in a drawn frame. A render that starts inside
    /// a recorded run passes its earlier frames through here, so that the hysteresis holds
    /// the levels a render from the start would hold. Waits for the GPU.
    pub fn advance_levels(
        &self,
        ctx: &GpuContext,
        animation: &dyn Animation,
        t: f32,
        camera: &Camera,
    ) -> Result<(), RenderError> {
        let extent = self.targets.color.extent;
        let view_proj = camera
            .view_proj(extent.width as f32 / extent.height as f32)
            .to_cols_array_2d();
        ctx.submit_and_wait(|cmd| {
            let mut rec = Recorder::new(ctx, cmd);
            animation.record_roots(&mut rec, t);
            self.record_cull(&mut rec, 0, camera, view_proj);
        })?;
        Ok(())
    }

    /// Whether an agent's level depends on its earlier frames' (the level of detail has
    /// hysteresis).
    pub fn levels_remember(&self) -> bool {
        self.lod.hysteresis > 0.0
    }

    /// Records a frame into `cmd`, timed in frame slot `slot`: compute, draw, and with
    /// `to_host` the copy to the host. The colour target is left in `TRANSFER_SRC_OPTIMAL`,
    /// ready to be copied or blitted.
    #[allow(clippy::too_many_arguments)]
    pub fn record_frame(
        &self,
        rec: &mut Recorder,
        slot: usize,
        animation: &dyn Animation,
        t: f32,
        camera: &Camera,
        to_host: bool,
    ) {
        let extent = self.targets.color.extent;
        let view_proj = camera
            .view_proj(extent.width as f32 / extent.height as f32)
            .to_cols_array_2d();
        let params = DrawParams {
            view_proj,
            light: camera.light_direction().extend(scene::AMBIENT).to_array(),
            joint_count: self.joint_count,
            ground_size: self.ground_size,
            checker_size: checker_size(self.ground_size),
            first_box: 0,
            visible_offset: 0,
            level: 0,
            show_levels: u32::from(self.show_levels),
            far_vertices: 4 * self.level_boxes[2].1,
            eye: camera.eye.extend(1.0).to_array(),
        };
        animation.record(rec, t, slot);
        // Drawing is timed from the cull pass on.
        self.timer.start(rec.ctx(), rec.cmd(), slot);
        self.record_cull(rec, slot, camera, view_proj);
        self.record_draw(rec, slot, &params, to_host);
    }

    /// GPU times of the last frame in slot `slot`, once its submission has finished.
    pub fn timing(
        &self,
        ctx: &GpuContext,
        slot: usize,
        animation: &dyn Animation,
    ) -> Result<FrameTiming, RenderError> {
        Ok(FrameTiming {
            compute_ns: animation.compute_ns(ctx, slot)?,
            draw_ns: self.timer.read_ns(ctx, slot)?,
            skin_ns: match &self.mesh {
                Some(mesh) => mesh.skin_timer.read_ns(ctx, slot)?,
                None => None,
            },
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
        *self.targets.color.image
    }

    /// Records the cull pass: the draw arguments reset, each agent's level, then the agents in
    /// view listed by level in agent order, with the lists' lengths in the draw arguments.
    fn record_cull(
        &self,
        rec: &mut Recorder,
        slot: usize,
        camera: &Camera,
        view_proj: [[f32; 4]; 4],
    ) {
        let extent = self.targets.color.extent;
        let cull = CullParams {
            view_proj,
            agent_count: self.agent_count,
            joint_count: self.joint_count,
            radius: self.radius,
            pixels_per_unit: camera.pixels_per_unit(extent.height),
            near_pixels: self.lod.near_pixels,
            middle_pixels: self.lod.middle_pixels,
            far_pixels: self.lod.far_pixels,
            hysteresis: self.lod.hysteresis,
            far_indices: self.level_indices[2].1,
            pad0: 0,
            pad1: 0,
            pad2: 0,
        };
        // Near and middle count instances; far counts indices, in one instance.
        let args = Level::DRAWN.map(|level| {
            let (first_index, per_body) = self.level_indices[level as usize];
            let far = level == Level::Far;
            GpuDrawArgs {
                index_count: if far { 0 } else { per_body },
                instance_count: u32::from(far),
                first_index,
                vertex_offset: 0,
                first_instance: 0,
            }
        });
        self.cull.record_reset(rec, &args);
        self.cull.record_lists(rec, self.descriptors.set, &cull);
        // Only the bodies drawn as the mesh (near and middle) are skinned, as many workgroups
        // as the cull pass counted for them.
        if let Some(mesh) = &self.mesh {
            let dispatch = shader::Dispatch {
                pipeline: *mesh.skin.pipeline,
                layout: *self.cull.layout,
                set: self.descriptors.set,
                push: bytemuck::bytes_of(&cull),
            };
            let groups = *self.cull.lists.skin_groups.buffer;
            // Timed from before the barrier that waits for the cull pass's counts.
            mesh.skin_timer.start(rec.ctx(), rec.cmd(), slot);
            rec.dispatch_indirect(&mesh.skin.uses, &dispatch, groups, 0);
            mesh.skin_timer.stop(rec.ctx(), rec.cmd(), slot);
        }
    }

    /// Records the draw into `cmd`, which is recording outside rendering; the objects it uses
    /// belong to this pass, which outlives the submission.
    fn record_draw(&self, rec: &mut Recorder, slot: usize, params: &DrawParams, to_host: bool) {
        let (ctx, cmd) = (rec.ctx(), rec.cmd());
        let d = &ctx.device;
        let extent = self.targets.color.extent;
        let target = |image: &Image, aspect, layout, scope| Use::Image {
            image: *image.image,
            aspect,
            layout,
            access: Access::Write,
            scope,
            discard: true,
        };
        let mut uses = self.draw_uses.clone();
        uses.extend([
            Use::read(*self.cull.lists.draw_args.buffer, Scope::INDIRECT_READ),
            target(
                &self.targets.color,
                vk::ImageAspectFlags::COLOR,
                vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
                Scope::COLOR_WRITE,
            ),
            target(
                &self.targets.depth,
                vk::ImageAspectFlags::DEPTH,
                vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
                Scope::DEPTH_READ_WRITE,
            ),
        ]);
        rec.wait_for(&uses);
        // SAFETY: `cmd` is recording (see above); the targets are in the layouts the barriers
        // just set, and every bound object belongs to this pass.
        unsafe {
            let color_attachment = [vk::RenderingAttachmentInfo::default()
                .image_view(*self.targets.color.view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::STORE)
                .clear_value(vk::ClearValue {
                    color: vk::ClearColorValue {
                        float32: scene::SKY,
                    },
                })];
            let depth_attachment = vk::RenderingAttachmentInfo::default()
                .image_view(*self.targets.depth.view)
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
            let push = |params: &DrawParams| {
                d.cmd_push_constants(
                    cmd,
                    *self.pipeline_layout,
                    vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                    0,
                    bytemuck::bytes_of(params),
                )
            };
            push(params);
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, *self.ground_pipeline);
            d.cmd_draw(cmd, 6, 1, 0, 0);
            let stride = std::mem::size_of::<GpuDrawArgs>() as u32;
            for level in Level::DRAWN {
                let (pipeline, indices) = match (level, &self.mesh) {
                    (Level::Far, Some(mesh)) => {
                        d.cmd_bind_descriptor_sets(
                            cmd,
                            vk::PipelineBindPoint::GRAPHICS,
                            *mesh.layout,
                            1,
                            &[mesh.data.impostor.set],
                            &[],
                        );
                        (*mesh.impostor_pipeline, &self.body_indices)
                    }
                    (Level::Far, None) => (*self.impostor_pipeline, &self.body_indices),
                    (_, Some(mesh)) => {
                        d.cmd_bind_descriptor_sets(
                            cmd,
                            vk::PipelineBindPoint::GRAPHICS,
                            *mesh.layout,
                            1,
                            &[mesh.data.texture.set],
                            &[],
                        );
                        (*mesh.pipeline, &mesh.data.indices)
                    }
                    (_, None) => (*self.bone_pipeline, &self.body_indices),
                };
                d.cmd_bind_index_buffer(cmd, *indices.buffer, 0, vk::IndexType::UINT32);
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
                push(&DrawParams {
                    first_box: self.level_boxes[level as usize].0,
                    visible_offset: level.code() * self.agent_count,
                    level: level.code(),
                    ..*params
                });
                d.cmd_draw_indexed_indirect(
                    cmd,
                    *self.cull.lists.draw_args.buffer,
                    u64::from(level.code() * stride),
                    1,
                    stride,
                );
            }
            if self.wall_count > 0 {
                let indices = BOX_INDICES.len() as u32;
                d.cmd_bind_index_buffer(cmd, *self.box_indices.buffer, 0, vk::IndexType::UINT16);
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, *self.wall_pipeline);
                d.cmd_draw_indexed(cmd, indices, self.wall_count, 0, 0, 0);
            }
            d.cmd_end_rendering(cmd);
        }
        self.timer.stop(ctx, cmd, slot);
        let color = *self.targets.color.image;
        rec.wait_for(&[Use::Image {
            image: color,
            aspect: vk::ImageAspectFlags::COLOR,
            layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            access: Access::Read,
            scope: Scope::TRANSFER_READ,
            discard: false,
        }]);
        if !to_host {
            return;
        }
        let region = [whole_color_copy(extent.width, extent.height)];
        let readback = &self.targets.readback;
        rec.pass(
            &[Use::write(*readback.buffer, Scope::TRANSFER_WRITE)],
            |cmd| {
                // SAFETY: `cmd` is recording outside rendering; the image is in
                // TRANSFER_SRC_OPTIMAL and the buffer holds the whole image.
                unsafe {
                    d.cmd_copy_image_to_buffer(
                        cmd,
                        color,
                        vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                        *readback.buffer,
                        &region,
                    )
                };
            },
        );
        rec.to_host(readback);
        self.cull.lists.record_read_back_args(rec);
    }

    /// The last rendered frame: RGBA8, rows top to bottom.
    pub fn pixels(&self) -> &[u8] {
        self.targets.readback.read()
    }
}

/// Checker cells of about 1/15 of the ground, rounded to whole metres.
pub fn checker_size(ground_size: f32) -> f32 {
    (ground_size / 15.0).round().max(1.0)
}
