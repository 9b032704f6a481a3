//! A skinned mesh on the GPU for the draw pass: its vertices, indices, inverse bind matrices
//! and base colour texture, and the pipeline that skins and draws it (`mesh_vertex`,
//! `mesh_fragment` in draw.wgsl) at the near and middle levels.

use ash::vk;

use super::draw::create_pipeline;
use super::layout::draw as slots;
use super::layout::{DrawParams, GpuMeshVertex, JointMatrix};
use crate::asset::mesh::SkinnedMesh;
use crate::vk::buffer::Buffer;
use crate::vk::descriptors::StorageSet;
use crate::vk::texture::Texture;
use crate::vk::{GpuContext, GpuError, Owned, VkContext};

pub struct MeshData {
    pub vertices: Buffer,
    pub inverse_binds: Buffer,
    pub indices: Buffer,
    pub index_count: u32,
    pub texture: Texture,
}

impl MeshData {
    /// Uploads `mesh`; a mesh without a texture samples one white texel.
    pub fn upload(ctx: &GpuContext, mesh: &SkinnedMesh) -> Result<MeshData, GpuError> {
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
            Some(t) => Texture::upload(ctx, "mesh texture", t.width, t.height, &t.rgba)?,
            None => Texture::upload(ctx, "mesh texture (white)", 1, 1, &[255; 4])?,
        };
        Ok(MeshData {
            vertices: Buffer::with_data(ctx, "mesh vertices", storage, &vertices)?,
            inverse_binds: Buffer::with_data(
                ctx,
                "inverse bind matrices",
                storage,
                &inverse_binds,
            )?,
            indices: Buffer::with_data(
                ctx,
                "mesh indices",
                vk::BufferUsageFlags::INDEX_BUFFER,
                &mesh.indices,
            )?,
            index_count: mesh.indices.len() as u32,
            texture,
        })
    }
}

/// The mesh and its pipeline, whose layout adds the texture's set (set 1) to the draw pass's.
pub struct MeshLook {
    pub pipeline: Owned<vk::Pipeline>,
    pub layout: Owned<vk::PipelineLayout>,
    pub data: MeshData,
}

impl MeshLook {
    pub fn new(
        ctx: &GpuContext,
        data: MeshData,
        module: vk::ShaderModule,
        storage: &StorageSet,
    ) -> Result<MeshLook, GpuError> {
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
        let pipeline = create_pipeline(
            ctx,
            module,
            *layout,
            slots::MESH_VERTEX,
            slots::MESH_FRAGMENT,
            vk::CullModeFlags::BACK,
        )?;
        ctx.label(*pipeline, "mesh pipeline");
        Ok(MeshLook {
            pipeline,
            layout,
            data,
        })
    }
}
