//! Per-pass GPU times: two timestamps around each pass of a frame, in a
//! query pool of the frame's slot, read back when the slot's fence has
//! signalled (so reading never waits).

use std::time::Duration;

use ash::vk;

use crate::error::{Result, VkContext};

/// The GPU time of one pass of a finished frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PassTime {
    /// The pass's name.
    pub pass: String,
    /// From its first command to its last, on the device.
    pub gpu: Duration,
    /// Whether the frame was the first its runner ran with this plan: its
    /// times include one-time costs (a driver compiling pipelines on first
    /// use, caches warming), so time a later frame to measure.
    pub warm_up: bool,
}

/// The passes' times as a table: one line per pass (name, milliseconds),
/// then the frame's total.
pub fn format_pass_times(times: &[PassTime]) -> String {
    let width = times.iter().map(|t| t.pass.len()).max().unwrap_or(4).max(5);
    let mut out = format!("{:<width$}  {:>10}\n", "pass", "GPU ms");
    for t in times {
        out.push_str(&format!(
            "{:<width$}  {:>10.3}\n",
            t.pass,
            t.gpu.as_secs_f64() * 1e3
        ));
    }
    let total: Duration = times.iter().map(|t| t.gpu).sum();
    out.push_str(&format!(
        "{:<width$}  {:>10.3}\n",
        "total",
        total.as_secs_f64() * 1e3
    ));
    if times.iter().any(|t| t.warm_up) {
        out.push_str(
            "(the first frame of its plan: one-time costs included; time a later frame)\n",
        );
    }
    out
}

/// A slot's timestamp queries.
pub(crate) struct SlotProfile {
    pub pool: vk::QueryPool,
    capacity: u32,
    /// The passes the slot's pending frame times, in order.
    pending: Vec<String>,
    /// The frame number and times of the slot's last finished frame.
    pub results: Option<(u64, Vec<PassTime>)>,
    frame: u64,
    /// Whether the pending frame is the first of its plan.
    warm_up: bool,
    /// Nanoseconds a tick.
    period_ns: f32,
    /// Valid bits of a timestamp.
    valid_bits: u32,
}

impl SlotProfile {
    /// A pool for `passes` passes (two queries each).
    pub fn new(
        device: &ash::Device,
        passes: usize,
        period_ns: f32,
        valid_bits: u32,
    ) -> Result<Self> {
        let capacity = (2 * passes.max(8)) as u32;
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(capacity);
        // SAFETY: valid create info on a live device.
        let pool = unsafe { device.create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
        Ok(SlotProfile {
            pool,
            capacity,
            pending: Vec::new(),
            results: None,
            frame: 0,
            warm_up: false,
            period_ns,
            valid_bits,
        })
    }

    /// Whether it holds queries for `passes` passes.
    pub fn fits(&self, passes: usize) -> bool {
        2 * passes as u32 <= self.capacity
    }

    /// Starts frame `frame` of `names`: resets the queries it will write,
    /// from the host where the device allows (`host_reset`: before any of
    /// the frame's submissions runs, whichever queue stamps first), else at
    /// the start of `cmd`, the frame's first command buffer.
    pub fn begin(
        &mut self,
        device: &ash::Device,
        (host_reset, cmd): (bool, vk::CommandBuffer),
        (frame, warm_up): (u64, bool),
        names: Vec<String>,
    ) {
        let count = 2 * names.len() as u32;
        if host_reset {
            // SAFETY: the slot's last frame finished (its fence was waited
            // for), so none of these queries is in use; hostQueryReset is
            // enabled.
            unsafe { device.reset_query_pool(self.pool, 0, count) };
        } else {
            // SAFETY: as above; recording is outside any rendering scope.
            unsafe { device.cmd_reset_query_pool(cmd, self.pool, 0, count) };
        }
        self.pending = names;
        self.frame = frame;
        self.warm_up = warm_up;
    }

    /// Writes the timestamp before (`end` false) or after pass `index`.
    pub fn stamp(&self, device: &ash::Device, cmd: vk::CommandBuffer, index: usize, end: bool) {
        let query = 2 * index as u32 + end as u32;
        // SAFETY: the query was reset at the frame's start and is written
        // once; recording is outside any rendering scope.
        unsafe {
            device.cmd_write_timestamp2(
                cmd,
                vk::PipelineStageFlags2::ALL_COMMANDS,
                self.pool,
                query,
            )
        };
    }

    /// After the slot's fence: reads the pending frame's times.
    pub fn collect(&mut self, device: &ash::Device) {
        let (period_ns, valid_bits) = (self.period_ns, self.valid_bits);
        if self.pending.is_empty() {
            return;
        }
        let names = std::mem::take(&mut self.pending);
        let mut raw = vec![0u64; 2 * names.len()];
        // SAFETY: every query was written by the finished frame.
        let read = unsafe {
            device.get_query_pool_results(self.pool, 0, &mut raw, vk::QueryResultFlags::TYPE_64)
        };
        if read.is_err() {
            return;
        }
        let mask = if valid_bits >= 64 {
            u64::MAX
        } else {
            (1u64 << valid_bits) - 1
        };
        let times = names
            .into_iter()
            .enumerate()
            .map(|(i, pass)| {
                let ticks = (raw[2 * i + 1] & mask).wrapping_sub(raw[2 * i] & mask) & mask;
                PassTime {
                    pass,
                    gpu: Duration::from_nanos((ticks as f64 * period_ns as f64) as u64),
                    warm_up: self.warm_up,
                }
            })
            .collect();
        self.results = Some((self.frame, times));
    }

    /// Destroys the pool; the slot's frames have finished.
    pub fn destroy(&self, device: &ash::Device) {
        // SAFETY: nothing in flight uses the pool.
        unsafe { device.destroy_query_pool(self.pool, None) };
    }
}
