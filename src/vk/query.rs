//! Timestamp queries: GPU time between two points of a submission.

use std::sync::Arc;

use ash::vk;

use super::Context;
use super::context::{Garbage, Shared};
use crate::error::{Result, vk_err};

/// A pool of timestamp queries.
pub(crate) struct QueryPool {
    shared: Arc<Shared>,
    raw: vk::QueryPool,
    count: u32,
}

impl Drop for QueryPool {
    fn drop(&mut self) {
        self.shared.retire(Garbage::QueryPool(self.raw));
    }
}

impl QueryPool {
    /// A pool of `count` timestamps.
    pub fn timestamps(ctx: &Context, name: &str, count: u32) -> Result<Self> {
        let info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(count.max(1));
        // SAFETY: valid create info.
        let raw = unsafe { ctx.device().create_query_pool(&info, None) }.map_err(vk_err("vkCreateQueryPool"))?;
        ctx.set_name(raw, name);
        Ok(Self { shared: ctx.shared.clone(), raw, count: count.max(1) })
    }

    pub(super) fn raw(&self) -> vk::QueryPool {
        self.raw
    }

    /// Number of queries.
    pub fn count(&self) -> u32 {
        self.count
    }

    /// Milliseconds from query `begin` to query `end`, or `None` while either is not yet
    /// available (never blocks: a query that is never written cannot hang the caller).
    pub fn elapsed_ms(&self, begin: u32, end: u32) -> Result<Option<f64>> {
        let read = |i: u32| -> Result<Option<u64>> {
            let mut data = [[0u64; 2]];
            // SAFETY: `i` is in range (checked by the caller's indices below); the
            // availability word tells whether the value is valid.
            unsafe {
                self.shared.device.get_query_pool_results(
                    self.raw,
                    i,
                    &mut data,
                    vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WITH_AVAILABILITY,
                )
            }
            .or_else(|r| if r == vk::Result::NOT_READY { Ok(()) } else { Err(r) })
            .map_err(vk_err("vkGetQueryPoolResults"))?;
            Ok((data[0][1] != 0).then_some(data[0][0]))
        };
        assert!(begin < self.count && end < self.count, "queries {begin}, {end} of {}", self.count);
        let (Some(a), Some(b)) = (read(begin)?, read(end)?) else { return Ok(None) };
        Ok(Some(b.saturating_sub(a) as f64 * f64::from(self.shared.info.timestamp_period_ns) / 1.0e6))
    }
}
