//! The cull pass (`shaders/cull.wgsl`): each agent's level of detail and whether it is in view,
//! then the agents drawn at each level listed in agent order, with each level's indirect draw
//! (near and middle: an instance a body; far: its indices in one instance). It owns its lists
//! and arguments; the draw pass binds them in its set, as its vertex shaders read the lists,
//! and draws from the arguments.

use ash::vk;

use super::layout::draw as slots;
use super::layout::{CullParams, GpuDrawArgs};
use super::lod;
use super::shaders;
use super::RenderError;
use crate::vk::barrier::Scope;
use crate::vk::buffer::{Buffer, Location};
use crate::vk::descriptors::{Binding, StorageSet};
use crate::vk::recorder::{Recorder, Use};
use crate::vk::shader::{self, ComputeEntry};
use crate::vk::{GpuContext, Owned};

/// What the cull pass writes: the lists, each agent's level, and the draw arguments.
pub struct CullLists {
    /// The agents drawn at each level, `agent_count` slots a level.
    pub visible: Buffer,
    /// Each agent's level, kept from frame to frame for hysteresis.
    levels: Buffer,
    /// Each agent's level this frame, hidden where it is not drawn.
    drawn: Buffer,
    /// Per block of agents: where its drawn agents start in each list.
    blocks: Buffer,
    /// One `VkDrawIndexedIndirectCommand` a drawn level.
    pub draw_args: Buffer,
    /// The skin pass's workgroups, for an indirect dispatch.
    pub skin_groups: Buffer,
    /// The last frame's draw arguments, copied with its pixels.
    args_readback: Buffer,
    agent_count: u32,
    /// Indices of a far body, by which the far draw's index count counts bodies.
    far_indices: u32,
}

/// Bodies drawn at each drawn level by these draw arguments.
fn bodies_drawn(args: &[GpuDrawArgs], far_indices_per_body: u32) -> [u32; 3] {
    [
        args[0].instance_count,
        args[1].instance_count,
        args[2]
            .index_count
            .checked_div(far_indices_per_body)
            .unwrap_or(0),
    ]
}

impl CullLists {
    pub fn new(ctx: &GpuContext, agents: usize, far_indices: u32) -> Result<Self, RenderError> {
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        // The lists and levels are read back by tests (CullLists::read_drawn).
        let readable = storage | vk::BufferUsageFlags::TRANSFER_SRC;
        let draw_args = Buffer::new(
            ctx,
            "level draw arguments",
            std::mem::size_of::<[GpuDrawArgs; 3]>() as u64,
            storage
                | vk::BufferUsageFlags::INDIRECT_BUFFER
                | vk::BufferUsageFlags::TRANSFER_DST
                | vk::BufferUsageFlags::TRANSFER_SRC,
            Location::Device,
        )?;
        Ok(CullLists {
            skin_groups: Buffer::new(
                ctx,
                "skin pass workgroups",
                12,
                storage | vk::BufferUsageFlags::INDIRECT_BUFFER,
                Location::Device,
            )?,
            visible: Buffer::new(
                ctx,
                "visible agents",
                4 * agents as u64 * lod::Level::DRAWN.len() as u64,
                readable,
                Location::Device,
            )?,
            levels: Buffer::with_data(ctx, "agent levels", readable, &vec![lod::NO_LEVEL; agents])?,
            // One u32 an agent; a storage buffer holds something, even for no agents.
            drawn: Buffer::new(
                ctx,
                "agents drawn this frame",
                4 * agents.max(1) as u64,
                storage,
                Location::Device,
            )?,
            blocks: Buffer::new(
                ctx,
                "list block starts",
                16 * agents.div_ceil(slots::LIST_BLOCK_AGENTS as usize).max(1) as u64,
                storage,
                Location::Device,
            )?,
            args_readback: Buffer::new(
                ctx,
                "level draw arguments readback",
                draw_args.size,
                vk::BufferUsageFlags::TRANSFER_DST,
                Location::Host,
            )?,
            draw_args,
            agent_count: agents as u32,
            far_indices,
        })
    }

    /// The buffers at the cull pass's bindings of the draw pass's set.
    pub fn bindings(&self) -> [(Binding, &Buffer); 6] {
        [
            (slots::VISIBLE, &self.visible),
            (slots::DRAW_ARGS, &self.draw_args),
            (slots::LEVELS, &self.levels),
            (slots::DRAWN, &self.drawn),
            (slots::BLOCKS, &self.blocks),
            (slots::SKIN_GROUPS, &self.skin_groups),
        ]
    }

    /// Records the copy of the draw arguments to the host, after the draws that read them.
    pub fn record_read_back_args(&self, rec: &mut Recorder) {
        rec.read_back(&self.draw_args, &self.args_readback);
    }

    /// Bodies drawn at the near, middle and far levels in the last frame copied to the host.
    pub fn level_counts(&self) -> [u32; 3] {
        bodies_drawn(
            bytemuck::cast_slice(self.args_readback.read()),
            self.far_indices,
        )
    }

    /// The agents the last frame drew at each drawn level, as the cull pass listed them (in
    /// agent order), and each agent's level code (render::lod::Level, or lod::NO_LEVEL before
    /// any frame), read back.
    pub fn read_drawn(&self, ctx: &GpuContext) -> Result<([Vec<u32>; 3], Vec<u32>), RenderError> {
        let host = |label, from: &Buffer| {
            Buffer::new(
                ctx,
                label,
                from.size,
                vk::BufferUsageFlags::TRANSFER_DST,
                Location::Host,
            )
        };
        let (visible, levels, args) = (
            host("visible agents readback", &self.visible)?,
            host("agent levels readback", &self.levels)?,
            host("level draw arguments readback", &self.draw_args)?,
        );
        ctx.submit_and_wait(|cmd| {
            let mut rec = Recorder::new(ctx, cmd);
            rec.read_back(&self.visible, &visible);
            rec.read_back(&self.levels, &levels);
            rec.read_back(&self.draw_args, &args);
        })?;
        let lists: &[u32] = bytemuck::cast_slice(visible.read());
        let counts = bodies_drawn(bytemuck::cast_slice(args.read()), self.far_indices);
        let slots = self.agent_count as usize;
        let drawn = [0, 1, 2].map(|level| {
            let count = counts[level] as usize;
            lists[level * slots..level * slots + count].to_vec()
        });
        Ok((drawn, bytemuck::cast_slice(levels.read()).to_vec()))
    }
}

/// The cull pass's pipelines over its lists, on a layout of the draw pass's set.
pub struct CullPass {
    pub lists: CullLists,
    /// The draw pass's set with the cull parameters; the skin pass shares it.
    pub layout: Owned<vk::PipelineLayout>,
    cull: ComputeEntry,
    compact: ComputeEntry,
    scatter: ComputeEntry,
}

impl CullPass {
    pub fn new(
        ctx: &GpuContext,
        lists: CullLists,
        storage: &StorageSet,
    ) -> Result<CullPass, RenderError> {
        let layout = storage.pipeline_layout(
            ctx,
            "cull",
            vk::ShaderStageFlags::COMPUTE,
            std::mem::size_of::<CullParams>(),
        )?;
        let module = shader::create_module(ctx, "cull.wgsl", shaders::CULL_SPV)?;
        let pipeline = |uses, label| ComputeEntry::new(ctx, *module, *layout, storage, uses, label);
        Ok(CullPass {
            cull: pipeline(&slots::CULL_USES, "cull pipeline")?,
            compact: pipeline(&slots::COMPACT_USES, "compact pipeline")?,
            scatter: pipeline(&slots::CULL_SCATTER_USES, "scatter pipeline")?,
            lists,
            layout,
        })
    }

    /// Records the reset of the draw arguments to `reset` (the counts zero), once the last
    /// frame's draws, its copy of the arguments and its cull are done with them.
    pub fn record_reset(&self, rec: &mut Recorder, reset: &[GpuDrawArgs; 3]) {
        let (args, device) = (*self.lists.draw_args.buffer, &rec.ctx().device);
        rec.pass(&[Use::write(args, Scope::TRANSFER_WRITE)], |cmd| {
            // SAFETY: `cmd` is recording outside rendering; the buffer has TRANSFER_DST usage
            // and holds the three commands.
            unsafe { device.cmd_update_buffer(cmd, args, 0, bytemuck::cast_slice(reset)) };
        });
    }

    /// Records the passes that fill the lists: each agent's level, where each block starts in
    /// each list, then the lists. `set` is the draw pass's.
    pub fn record_lists(&self, rec: &mut Recorder, set: vk::DescriptorSet, params: &CullParams) {
        let mut dispatch = |entry: &ComputeEntry, groups| {
            let dispatch = shader::Dispatch {
                pipeline: *entry.pipeline,
                layout: *self.layout,
                set,
                push: bytemuck::bytes_of(params),
            };
            rec.dispatch(&entry.uses, &dispatch, groups);
        };
        let agents = params.agent_count;
        dispatch(&self.cull, agents.div_ceil(slots::CULL_WORKGROUP_SIZE));
        dispatch(&self.compact, 1);
        let blocks = agents.div_ceil(slots::LIST_BLOCK_AGENTS);
        dispatch(&self.scatter, blocks.div_ceil(slots::CULL_WORKGROUP_SIZE));
    }
}
