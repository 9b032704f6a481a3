//! GPU timestamps: a pair of queries around a stretch of commands, one pair per frame slot so
//! that frames in flight do not share them.

use ash::vk;

use super::{GpuContext, GpuError, Owned, VkContext};

/// Two timestamp queries per slot, when the device's queue can write timestamps.
pub struct Timer {
    pool: Option<Owned<vk::QueryPool>>,
}

/// The first of a slot's two queries.
fn first(slot: usize) -> u32 {
    2 * slot as u32
}

impl Timer {
    /// Queries for `slots` frames that may be in flight at once.
    pub fn new(ctx: &GpuContext, label: &str, slots: usize) -> Result<Timer, GpuError> {
        if ctx.timestamp_period.is_none() {
            return Ok(Timer { pool: None });
        }
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(2 * slots as u32);
        // SAFETY: valid device and create info.
        let pool =
            unsafe { ctx.device.create_query_pool(&info, None) }.context("vkCreateQueryPool")?;
        ctx.label(pool, label);
        Ok(Timer {
            pool: Some(Owned::new(&ctx.device, pool)),
        })
    }

    /// Resets the slot's queries and writes the first one, before the commands to time.
    pub fn start(&self, ctx: &GpuContext, cmd: vk::CommandBuffer, slot: usize) {
        if let Some(pool) = self.pool.as_deref().copied() {
            // SAFETY: `cmd` is recording, outside a render pass; the pool belongs to this device.
            unsafe {
                ctx.device.cmd_reset_query_pool(cmd, pool, first(slot), 2);
                ctx.device.cmd_write_timestamp(
                    cmd,
                    vk::PipelineStageFlags::TOP_OF_PIPE,
                    pool,
                    first(slot),
                );
            }
        }
    }

    /// Writes the slot's second query, after the commands to time.
    pub fn stop(&self, ctx: &GpuContext, cmd: vk::CommandBuffer, slot: usize) {
        if let Some(pool) = self.pool.as_deref().copied() {
            // SAFETY: as in `start`.
            unsafe {
                ctx.device.cmd_write_timestamp(
                    cmd,
                    vk::PipelineStageFlags::BOTTOM_OF_PIPE,
                    pool,
                    first(slot) + 1,
                )
            };
        }
    }

    /// Nanoseconds between the slot's two queries, once the submission that wrote them has
    /// finished.
    pub fn read_ns(&self, ctx: &GpuContext, slot: usize) -> Result<Option<f64>, GpuError> {
        let (Some(pool), Some(period)) = (self.pool.as_deref().copied(), ctx.timestamp_period)
        else {
            return Ok(None);
        };
        let mut ticks = [0u64; 2];
        // SAFETY: both queries were written by the submission the caller waited for.
        unsafe {
            ctx.device
                .get_query_pool_results(
                    pool,
                    first(slot),
                    &mut ticks,
                    vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
                )
                .context("vkGetQueryPoolResults")?;
        }
        Ok(Some(
            ticks[1].saturating_sub(ticks[0]) as f64 * f64::from(period),
        ))
    }
}
