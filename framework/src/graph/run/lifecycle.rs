//! A runner's life: its frame slots made, frames waited for, and
//! everything freed once the device has finished with it.

use std::collections::HashMap;

use crate::commands::CommandCounts;
use crate::context::Context;
use crate::error::Result;
use crate::graph::run::descriptor_cache::DescriptorCache;
use crate::graph::run::draw_list::DrawList;
use crate::graph::run::execute::{default_recording_threads, GraphRunner, DEFAULT_PLAN_LIMIT};
use crate::graph::run::frame_slot::{wait_slot, FrameSlot};
use crate::lru::Lru;
use crate::pipeline::PipelineCache;

impl GraphRunner {
    /// A runner with two frames in flight.
    pub fn new(ctx: &Context) -> Result<Self> {
        Self::with_frames(ctx, 2)
    }

    /// A runner with `frames` (at least 1) frames in flight.
    pub fn with_frames(ctx: &Context, frames: usize) -> Result<Self> {
        let mut runner = GraphRunner {
            ctx: ctx.clone(),
            shared: ctx.shared.clone(),
            slots: Vec::new(),
            frame: 0,
            plans: Lru::new(DEFAULT_PLAN_LIMIT),
            plan_hits: 0,
            plan_misses: 0,
            pipelines: PipelineCache::new(ctx)?,
            outstanding: false,
            profiling: false,
            descriptors: DescriptorCache::new(ctx.shared.device()),
            draw_list: DrawList::default(),
            counts: CommandCounts::default(),
            arena_stats: (0, 0),
            recording_threads: default_recording_threads(ctx.shared.info.device_type),
            compile_time: std::time::Duration::ZERO,
            recording_time: std::time::Duration::ZERO,
            cpu_time: std::time::Duration::ZERO,
            histories: HashMap::new(),
            order: crate::graph::compile::order::Order::Declaration,
            warm: std::collections::HashSet::new(),
            async_lane: ctx.shared.async_queue.is_some(),
            timelines: None,
            timeline_values: [0, 0],
        };
        let device = runner.shared.device().clone();
        for _ in 0..frames.max(1) {
            runner
                .slots
                .push(FrameSlot::new(&device, runner.shared.queue_family)?);
        }
        Ok(runner)
    }

    /// Waits until the frame that last ran in [`GraphRunner::next_slot`] has
    /// finished, so its per-frame buffers may be updated (acquire does this
    /// too).
    pub fn wait_next_slot(&mut self) -> Result<()> {
        let device = self.shared.device().clone();
        let index = self.next_slot();
        wait_slot(&device, &mut self.slots[index])
    }

    /// Waits until every frame in flight has finished: their fences and
    /// their frame serials, so that what those frames retired (a bindless
    /// heap's removed indices, say) is free to reuse after it.
    pub fn wait_idle(&mut self) -> Result<()> {
        let device = self.shared.device().clone();
        for slot in &mut self.slots {
            wait_slot(&device, slot)?;
        }
        // A fence may signal before the frame's timeline value is seen
        // (lavapipe signals them one after the other): wait for the serials
        // too, so that what those frames retired is free after this.
        self.shared.wait_frames_since(0);
        Ok(())
    }
}

impl Drop for GraphRunner {
    fn drop(&mut self) {
        let device = self.shared.device().clone();
        let mut idle = true;
        for slot in &mut self.slots {
            if wait_slot(&device, slot).is_err() {
                idle = false;
                // SAFETY: idling the device makes freeing below valid even
                // when a fence wait failed.
                let _ = unsafe { device.device_wait_idle() };
            }
            slot.destroy(&device);
        }
        if !idle {
            // SAFETY: as above, nothing may be pending when the pools go.
            let _ = unsafe { device.device_wait_idle() };
        }
        self.descriptors.destroy();
        if let Some(timelines) = self.timelines.take() {
            for t in timelines {
                // SAFETY: every frame has finished (waited above).
                unsafe { device.destroy_semaphore(t, None) };
            }
        }
    }
}
