//! A skinned mesh on the GPU for the draw pass: its vertices, indices, inverse bind matrices
//! and base colour texture; the skin pass that forms each agent's skinning matrices
//! (shaders/skin.wgsl); the pipeline that skins and draws it (`mesh_vertex`, `mesh_fragment`
//! in draw.wgsl) at the near and middle levels, and its impostors' at the far level (the
//! atlas of `render::impostor`, `character_vertex` and `character_fragment`); and the test mode that reads skinned vertices
//! back (`skin_vertices`).

use ash::vk;

use super::layout::draw as slots;
use super::layout::{DrawParams, GpuMeshVertex, JointMatrix};
use super::shaders;
use super::targets::{COLOR_FORMAT, DEPTH_FORMAT};
use super::RenderError;
use crate::anim::skinning::SkinnedMesh;
use crate::render::impostor::ImpostorAtlas;
use crate::vk::buffer::{Buffer, Location};
use crate::vk::descriptors::StorageSet;
use crate::vk::frame::FRAMES_IN_FLIGHT;
use crate::vk::shader::ComputeEntry;
use crate::vk::texture::Texture;
use crate::vk::timer::Timer;
use crate::vk::{shader, GpuContext, Owned, VkContext};

/// The mesh's buffers, made before the draw pass's descriptor set, which binds them.
pub struct MeshData {
    pub vertices: Buffer,
    pub inverse_binds: Buffer,
    pub indices: Buffer,
    pub index_count: u32,
    /// The middle level's triangles (`anim::mesh_levels`), after the full mesh's in `indices`.
    pub middle_index_count: u32,
    /// Vertices a body skins in the vertex shader, at the near and the middle level.
    pub vertex_count: u32,
    pub middle_vertex_count: u32,
    pub texture: Texture,
    /// The far level's impostor atlas (`render::impostor`).
    pub impostor: Texture,
    /// Each agent's skinning matrices, written by the skin pass.
    pub skin_matrices: Buffer,
    /// Test mode: one agent's skinned positions.
    pub skinned_positions: Buffer,
}

impl MeshData {
    /// Uploads `mesh` for `agents` bodies of `joints` joints; a mesh without a texture samples
    /// one white texel.
    pub fn upload(
        ctx: &GpuContext,
        mesh: &SkinnedMesh,
        impostor: &ImpostorAtlas,
        agents: usize,
        joints: usize,
    ) -> Result<MeshData, RenderError> {
        let middle = crate::anim::mesh_levels::middle_level(mesh);
        let mut middle_vertices = middle.clone();
        middle_vertices.sort_unstable();
        middle_vertices.dedup();
        let max_groups = u64::from(ctx.properties.limits.max_compute_work_group_count[0]);
        let matrices = (agents * joints) as u64;
        let matrix_bytes = std::mem::size_of::<JointMatrix>() as u64;
        if matrices > max_groups * u64::from(slots::CULL_WORKGROUP_SIZE) {
            let limit = max_groups * u64::from(slots::CULL_WORKGROUP_SIZE);
            return Err(RenderError::CrowdTooLarge {
                humans: agents,
                joints,
                bytes: matrices * matrix_bytes,
                limit_name: "maxComputeWorkGroupCount[0] x 64 threads (in skinned joints)",
                limit,
                max_humans: limit / joints as u64,
            });
        }
        let vertices: Vec<GpuMeshVertex> = (0..mesh.positions.len())
            .map(|v| GpuMeshVertex {
                position: mesh.positions[v].to_array(),
                u: mesh.uvs[v].x,
                normal: mesh.normals[v].to_array(),
                v: mesh.uvs[v].y,
                joints: mesh.joints[v].map(u32::from),
                weights: mesh.weights[v],
            })
            .collect();
        let inverse_binds: Vec<JointMatrix> = mesh
            .inverse_bind
            .iter()
            .map(JointMatrix::from_mat4)
            .collect();
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let texture = match &mesh.texture {
            Some(t) => {
                let max_side = ctx.properties.limits.max_image_dimension2_d;
                let fitted = t.fitted(max_side);
                if let Some(f) = &fitted {
                    eprintln!(
                        "note: the mesh's texture is {} x {}, beyond this device's maxImageDimension2D of {max_side}: it is drawn scaled down to {} x {}",
                        t.width, t.height, f.width, f.height
                    );
                }
                let t = fitted.as_ref().unwrap_or(t);
                Texture::upload(ctx, "mesh texture", t.width, t.height, &t.rgba)?
            }
            None => Texture::upload(ctx, "mesh texture (white)", 1, 1, &[255; 4])?,
        };
        let impostor = Texture::upload(
            ctx,
            "impostor atlas",
            impostor.width,
            impostor.height,
            &impostor.rgba,
        )?;
        Ok(MeshData {
            impostor,
            vertices: Buffer::with_data(ctx, "mesh vertices", storage, &vertices)?,
            inverse_binds: Buffer::with_data(
                ctx,
                "inverse bind matrices",
                storage,
                &inverse_binds,
            )?,
            indices: Buffer::with_data(
                ctx,
                "mesh indices, full then middle level",
                vk::BufferUsageFlags::INDEX_BUFFER,
                &[mesh.indices.as_slice(), middle.as_slice()].concat(),
            )?,
            index_count: mesh.indices.len() as u32,
            middle_index_count: middle.len() as u32,
            middle_vertex_count: middle_vertices.len() as u32,
            vertex_count: mesh.positions.len() as u32,
            texture,
            skin_matrices: Buffer::new(
                ctx,
                "skinning matrices",
                matrices * matrix_bytes,
                storage,
                Location::Device,
            )?,
            skinned_positions: Buffer::new(
                ctx,
                "skinned positions (tests)",
                16 * vertices.len() as u64,
                storage | vk::BufferUsageFlags::TRANSFER_SRC,
                Location::Device,
            )?,
        })
    }

    /// The buffers at the mesh's bindings of the draw pass's set.
    pub fn bindings(&self) -> [(crate::vk::descriptors::Binding, &Buffer); 4] {
        [
            (slots::MESH_VERTICES, &self.vertices),
            (slots::INVERSE_BINDS, &self.inverse_binds),
            (slots::SKIN_MATRICES, &self.skin_matrices),
            (slots::SKINNED_POSITIONS, &self.skinned_positions),
        ]
    }
}

/// The mesh and its pipelines: the draw, whose layout adds the texture's set (set 1) to the
/// draw pass's; the skin pass, on the cull pass's layout; the test mode's.
pub struct MeshLook {
    pub pipeline: Owned<vk::Pipeline>,
    /// The far level's impostors from the character, on the same layout (the atlas at set 1).
    pub impostor_pipeline: Owned<vk::Pipeline>,
    pub layout: Owned<vk::PipelineLayout>,
    pub skin: ComputeEntry,
    /// GPU timestamps around the skin pass, per frame slot.
    pub skin_timer: Timer,
    pub skinned: ComputeEntry,
    pub skinned_layout: Owned<vk::PipelineLayout>,
    pub data: MeshData,
}

impl MeshLook {
    /// `draw_module` is draw.wgsl's; `storage` the draw pass's set; `cull_layout` the
    /// pipeline layout the cull and skin passes share.
    pub fn new(
        ctx: &GpuContext,
        data: MeshData,
        draw_module: vk::ShaderModule,
        storage: &StorageSet,
        cull_layout: vk::PipelineLayout,
    ) -> Result<MeshLook, RenderError> {
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT)
            .size(std::mem::size_of::<DrawParams>() as u32)];
        let layouts = [*storage.layout, *data.texture.layout];
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&layouts)
            .push_constant_ranges(&push);
        // SAFETY: the create info lives until the call returns.
        let layout = Owned::new(
            &ctx.device,
            unsafe { ctx.device.create_pipeline_layout(&info, None) }
                .context("vkCreatePipelineLayout")?,
        );
        ctx.label(*layout, "mesh pipeline layout");
        let graphics = |vertex, fragment, cull, label| {
            shader::graphics_pipeline(
                ctx,
                draw_module,
                *layout,
                vertex,
                fragment,
                cull,
                (COLOR_FORMAT, DEPTH_FORMAT),
                label,
            )
        };
        let impostor_pipeline = graphics(
            slots::CHARACTER_VERTEX,
            slots::CHARACTER_FRAGMENT,
            vk::CullModeFlags::NONE,
            "character impostor pipeline",
        )?;
        let pipeline = graphics(
            slots::MESH_VERTEX,
            slots::MESH_FRAGMENT,
            vk::CullModeFlags::BACK,
            "mesh pipeline",
        )?;
        let skin_module = shader::create_module(ctx, "skin.wgsl", shaders::SKIN_SPV)?;
        let skin = ComputeEntry::new(
            ctx,
            *skin_module,
            cull_layout,
            storage,
            &slots::SKIN_USES,
            "skin pipeline",
        )?;
        let skinned_layout = storage.pipeline_layout(
            ctx,
            "skinned positions",
            vk::ShaderStageFlags::COMPUTE,
            std::mem::size_of::<DrawParams>(),
        )?;
        let skinned = ComputeEntry::new(
            ctx,
            draw_module,
            *skinned_layout,
            storage,
            &slots::SKINNED_USES,
            "skinned positions pipeline",
        )?;
        Ok(MeshLook {
            skin_timer: Timer::new(ctx, "skin pass timestamps", FRAMES_IN_FLIGHT)?,
            pipeline,
            impostor_pipeline,
            layout,
            skin,
            skinned,
            skinned_layout,
            data,
        })
    }
}
