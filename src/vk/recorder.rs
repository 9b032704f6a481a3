//! Records passes with the barriers their uses need. Each pass says which buffers it reads and
//! writes, and which images it uses in which layout, at which stages; the recorder keeps, per
//! resource, the last write and the reads since, and puts before each pass the one barrier
//! that waits for exactly what that pass depends on (read after write, write after read or
//! write, a layout change). A resource's first use in a recording waits for any earlier use
//! of it in the queue (a previous frame's draw or copy), since the recorder does not see
//! earlier submissions.

use ash::vk;

use super::barrier::Scope;
use super::buffer::Buffer;
use super::image::subresource_range;
use super::shader::Dispatch;
use super::GpuContext;

/// How a pass uses a resource.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    Read,
    /// Written, and perhaps read too: it waits for every earlier use.
    Write,
}

/// One resource a pass uses, at `scope`.
#[derive(Debug, Clone, Copy)]
pub enum Use {
    Buffer {
        buffer: vk::Buffer,
        access: Access,
        scope: Scope,
    },
    Image {
        image: vk::Image,
        aspect: vk::ImageAspectFlags,
        layout: vk::ImageLayout,
        access: Access,
        scope: Scope,
        /// Its earlier contents are not needed (a render target cleared on load).
        discard: bool,
    },
}

impl Use {
    pub fn read(buffer: vk::Buffer, scope: Scope) -> Use {
        Use::Buffer {
            buffer,
            access: Access::Read,
            scope,
        }
    }

    pub fn write(buffer: vk::Buffer, scope: Scope) -> Use {
        Use::Buffer {
            buffer,
            access: Access::Write,
            scope,
        }
    }
}

/// Any earlier use of a buffer in the queue: crowd's passes read and write buffers in compute,
/// vertex and transfer work and read them as indirect arguments.
const EARLIER_BUFFER_USE: Scope = Scope::new(
    vk::PipelineStageFlags::from_raw(
        vk::PipelineStageFlags::COMPUTE_SHADER.as_raw()
            | vk::PipelineStageFlags::VERTEX_SHADER.as_raw()
            | vk::PipelineStageFlags::DRAW_INDIRECT.as_raw()
            | vk::PipelineStageFlags::TRANSFER.as_raw(),
    ),
    vk::AccessFlags::from_raw(
        vk::AccessFlags::SHADER_WRITE.as_raw() | vk::AccessFlags::TRANSFER_WRITE.as_raw(),
    ),
);

/// Any earlier use of an image in the queue: rendered to, copied or blitted from.
const EARLIER_IMAGE_USE: Scope = Scope::new(
    vk::PipelineStageFlags::from_raw(
        vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT.as_raw()
            | vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS.as_raw()
            | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS.as_raw()
            | vk::PipelineStageFlags::TRANSFER.as_raw(),
    ),
    vk::AccessFlags::from_raw(
        vk::AccessFlags::COLOR_ATTACHMENT_WRITE.as_raw()
            | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw(),
    ),
);

const NOTHING: Scope = Scope::new(vk::PipelineStageFlags::empty(), vk::AccessFlags::empty());

/// What the recorder knows of one resource.
#[derive(Debug, Clone, Copy)]
struct Tracked {
    /// The last write.
    written: Scope,
    /// The uses that waited for the last write, and so see it.
    seen_by: Scope,
    /// Reads since the last write, which a write must wait for.
    reads: Scope,
    layout: vk::ImageLayout,
}

impl Tracked {
    fn earlier(scope: Scope) -> Tracked {
        Tracked {
            written: scope,
            seen_by: NOTHING,
            reads: scope,
            layout: vk::ImageLayout::UNDEFINED,
        }
    }
}

/// The barrier before a pass, gathered from its uses: one global memory barrier for the
/// buffers, one barrier per image whose layout changes.
#[derive(Debug, Default)]
struct Pending {
    src_stages: vk::PipelineStageFlags,
    src_access: vk::AccessFlags,
    dst_stages: vk::PipelineStageFlags,
    dst_access: vk::AccessFlags,
    images: Vec<vk::ImageMemoryBarrier<'static>>,
}

impl Pending {
    /// `after` waits for `before` (whose writes it then sees).
    fn wait(
        &mut self,
        before_stages: vk::PipelineStageFlags,
        before_writes: vk::AccessFlags,
        after: Scope,
    ) {
        self.src_stages |= before_stages;
        self.src_access |= before_writes;
        self.dst_stages |= after.stages;
        self.dst_access |= after.access;
    }

    fn is_empty(&self) -> bool {
        self.src_stages.is_empty() && self.images.is_empty()
    }
}

fn contains(outer: Scope, inner: Scope) -> bool {
    outer.stages.contains(inner.stages) && outer.access.contains(inner.access)
}

fn tracked<K: PartialEq + Copy>(
    list: &mut Vec<(K, Tracked)>,
    key: K,
    earlier: Scope,
) -> &mut Tracked {
    let at = match list.iter().position(|(k, _)| *k == key) {
        Some(at) => at,
        None => {
            list.push((key, Tracked::earlier(earlier)));
            list.len() - 1
        }
    };
    &mut list[at].1
}

/// What the recorded passes did to each resource, and so what the next pass waits for.
#[derive(Default)]
struct Tracker {
    buffers: Vec<(vk::Buffer, Tracked)>,
    images: Vec<(vk::Image, Tracked)>,
}

impl Tracker {
    /// The barrier a pass with `uses` needs after the passes before.
    fn before(&mut self, uses: &[Use]) -> Pending {
        let mut pending = Pending::default();
        for &u in uses {
            match u {
                Use::Buffer {
                    buffer,
                    access,
                    scope,
                } => {
                    let t = tracked(&mut self.buffers, buffer, EARLIER_BUFFER_USE);
                    use_resource(t, access, scope, &mut pending);
                }
                Use::Image {
                    image,
                    aspect,
                    layout,
                    access,
                    scope,
                    discard,
                } => {
                    let t = tracked(&mut self.images, image, EARLIER_IMAGE_USE);
                    if layout == t.layout && !discard {
                        use_resource(t, access, scope, &mut pending);
                        continue;
                    }
                    // A layout change writes the image: it waits for every earlier use.
                    let old_layout = if discard {
                        vk::ImageLayout::UNDEFINED
                    } else {
                        t.layout
                    };
                    pending.images.push(
                        vk::ImageMemoryBarrier::default()
                            .src_access_mask(t.written.access)
                            .dst_access_mask(scope.access)
                            .old_layout(old_layout)
                            .new_layout(layout)
                            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                            .image(image)
                            .subresource_range(subresource_range(aspect)),
                    );
                    pending.wait(
                        t.written.stages | t.reads.stages,
                        vk::AccessFlags::empty(),
                        scope,
                    );
                    t.layout = layout;
                    match access {
                        // The transition is the last write; this use has seen it.
                        Access::Read => {
                            t.written = Scope::new(scope.stages, vk::AccessFlags::empty());
                            t.seen_by = scope;
                            t.reads = scope;
                        }
                        Access::Write => {
                            t.written = scope;
                            t.seen_by = NOTHING;
                            t.reads = NOTHING;
                        }
                    }
                }
            }
        }
        pending
    }
}

/// Records passes into one command buffer, with the barriers between them.
pub struct Recorder<'a> {
    ctx: &'a GpuContext,
    cmd: vk::CommandBuffer,
    tracker: Tracker,
}

impl<'a> Recorder<'a> {
    /// A recorder for `cmd`, which is recording outside rendering.
    pub fn new(ctx: &'a GpuContext, cmd: vk::CommandBuffer) -> Recorder<'a> {
        Recorder {
            ctx,
            cmd,
            tracker: Tracker::default(),
        }
    }

    pub fn ctx(&self) -> &'a GpuContext {
        self.ctx
    }

    pub fn cmd(&self) -> vk::CommandBuffer {
        self.cmd
    }

    /// Records the barrier that `uses` need after what was recorded before, then `commands`.
    pub fn pass(&mut self, uses: &[Use], commands: impl FnOnce(vk::CommandBuffer)) {
        self.wait_for(uses);
        commands(self.cmd);
    }

    /// Records `dispatch` over `groups` workgroups after the barrier its `uses` need.
    pub fn dispatch(&mut self, uses: &[Use], dispatch: &Dispatch, groups: u32) {
        self.wait_for(uses);
        dispatch.record(self.ctx, self.cmd, groups);
    }

    /// Records `dispatch` with its workgroup counts read from `args` at `offset`, after the
    /// barrier its `uses` and that read need.
    pub fn dispatch_indirect(
        &mut self,
        uses: &[Use],
        dispatch: &Dispatch,
        args: vk::Buffer,
        offset: u64,
    ) {
        let mut all = uses.to_vec();
        all.push(Use::read(args, Scope::INDIRECT_READ));
        self.wait_for(&all);
        dispatch.record_indirect(self.ctx, self.cmd, args, offset);
    }

    /// Copies `region` of `from` into `to`, after the work before that uses them.
    pub fn copy(&mut self, from: &Buffer, to: &Buffer, region: vk::BufferCopy) {
        self.wait_for(&[
            Use::read(*from.buffer, Scope::TRANSFER_READ),
            Use::write(*to.buffer, Scope::TRANSFER_WRITE),
        ]);
        from.record_copy(self.ctx, self.cmd, to, region);
    }

    /// Copies the whole of `from` into the host buffer `to`, readable by the host once the
    /// submission has finished.
    pub fn read_back(&mut self, from: &Buffer, to: &Buffer) {
        self.copy(from, to, vk::BufferCopy::default().size(from.size));
        self.to_host(to);
    }

    /// Makes what the work before wrote into the host buffer `to` readable by the host, once
    /// the submission has finished.
    pub fn to_host(&mut self, to: &Buffer) {
        self.wait_for(&[Use::read(*to.buffer, Scope::HOST_READ)]);
    }

    /// Records the barrier that `uses` need after what was recorded before.
    pub fn wait_for(&mut self, uses: &[Use]) {
        let pending = self.tracker.before(uses);
        if pending.is_empty() {
            return;
        }
        let src = if pending.src_stages.is_empty() {
            vk::PipelineStageFlags::TOP_OF_PIPE
        } else {
            pending.src_stages
        };
        let memory = [vk::MemoryBarrier::default()
            .src_access_mask(pending.src_access)
            .dst_access_mask(pending.dst_access)];
        let global: &[vk::MemoryBarrier] =
            if pending.src_access.is_empty() && pending.dst_access.is_empty() {
                &[]
            } else {
                &memory
            };
        // SAFETY: `cmd` is recording outside rendering (`Recorder::new`'s contract); the
        // barriers name images of this device and live until the call returns.
        unsafe {
            self.ctx.device.cmd_pipeline_barrier(
                self.cmd,
                src,
                pending.dst_stages,
                vk::DependencyFlags::empty(),
                global,
                &[],
                &pending.images,
            )
        };
    }
}

/// Adds what a use of a tracked resource (in its current layout) waits for.
fn use_resource(t: &mut Tracked, access: Access, scope: Scope, pending: &mut Pending) {
    match access {
        Access::Read => {
            if !contains(t.seen_by, scope) {
                pending.wait(t.written.stages, t.written.access, scope);
                t.seen_by = t.seen_by.and(scope);
            }
            t.reads = t.reads.and(scope);
        }
        Access::Write => {
            pending.wait(t.written.stages | t.reads.stages, t.written.access, scope);
            t.written = scope;
            t.seen_by = NOTHING;
            t.reads = NOTHING;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ash::vk::Handle;

    const COMPUTE_READ: Scope = Scope::new(
        vk::PipelineStageFlags::COMPUTE_SHADER,
        vk::AccessFlags::SHADER_READ,
    );
    const COMPUTE_WRITE: Scope = Scope::new(
        vk::PipelineStageFlags::COMPUTE_SHADER,
        vk::AccessFlags::SHADER_WRITE,
    );

    fn buffer(n: u64) -> vk::Buffer {
        vk::Buffer::from_raw(n)
    }

    /// A tracker that has seen `buffers` written by compute and waited for.
    fn written_by_compute(buffers: &[vk::Buffer]) -> Tracker {
        let mut tracker = Tracker::default();
        let writes: Vec<_> = buffers
            .iter()
            .map(|&b| Use::write(b, COMPUTE_WRITE))
            .collect();
        tracker.before(&writes);
        tracker
    }

    #[test]
    fn a_first_use_waits_for_any_earlier_write_in_the_queue() {
        let pending = Tracker::default().before(&[Use::read(buffer(1), COMPUTE_READ)]);
        assert_eq!(pending.src_stages, EARLIER_BUFFER_USE.stages);
        assert_eq!(pending.src_access, EARLIER_BUFFER_USE.access);
        assert_eq!(pending.dst_access, vk::AccessFlags::SHADER_READ);
    }

    #[test]
    fn a_read_waits_for_the_write_once_per_scope() {
        let mut tracker = written_by_compute(&[buffer(1)]);
        let read = tracker.before(&[Use::read(buffer(1), COMPUTE_READ)]);
        assert_eq!(read.src_stages, vk::PipelineStageFlags::COMPUTE_SHADER);
        assert_eq!(read.src_access, vk::AccessFlags::SHADER_WRITE);
        assert!(tracker
            .before(&[Use::read(buffer(1), COMPUTE_READ)])
            .is_empty());
        let copy = tracker.before(&[Use::read(buffer(1), Scope::TRANSFER_READ)]);
        assert_eq!(copy.dst_stages, vk::PipelineStageFlags::TRANSFER);
        assert_eq!(copy.dst_access, vk::AccessFlags::TRANSFER_READ);
    }

    #[test]
    fn a_write_waits_for_the_reads_since_the_last_write() {
        let mut tracker = written_by_compute(&[buffer(1)]);
        tracker.before(&[Use::read(buffer(1), Scope::TRANSFER_READ)]);
        let write = tracker.before(&[Use::write(buffer(1), COMPUTE_WRITE)]);
        assert!(write.src_stages.contains(vk::PipelineStageFlags::TRANSFER));
        assert!(write
            .src_stages
            .contains(vk::PipelineStageFlags::COMPUTE_SHADER));
    }

    #[test]
    fn passes_on_other_buffers_need_no_barrier() {
        let mut tracker = written_by_compute(&[buffer(1), buffer(2)]);
        tracker.before(&[Use::read(buffer(2), COMPUTE_READ)]);
        tracker.before(&[Use::write(buffer(1), COMPUTE_WRITE)]);
        assert!(tracker
            .before(&[Use::read(buffer(2), COMPUTE_READ)])
            .is_empty());
    }

    #[test]
    fn an_image_changes_layout_once_and_a_discarded_one_starts_undefined() {
        let image = vk::Image::from_raw(7);
        let target = |layout, access, scope, discard| Use::Image {
            image,
            aspect: vk::ImageAspectFlags::COLOR,
            layout,
            access,
            scope,
            discard,
        };
        let mut tracker = Tracker::default();
        let draw = tracker.before(&[target(
            vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            Access::Write,
            Scope::COLOR_WRITE,
            true,
        )]);
        assert_eq!(draw.images.len(), 1);
        assert_eq!(draw.images[0].old_layout, vk::ImageLayout::UNDEFINED);
        let copy = target(
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            Access::Read,
            Scope::TRANSFER_READ,
            false,
        );
        let to_copy = tracker.before(&[copy]);
        assert_eq!(
            to_copy.images[0].old_layout,
            vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL
        );
        assert_eq!(
            to_copy.images[0].src_access_mask,
            vk::AccessFlags::COLOR_ATTACHMENT_WRITE
        );
        assert!(to_copy
            .src_stages
            .contains(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT));
        assert!(tracker.before(&[copy]).is_empty());
    }
}
