//! The runner's settings and what it reports: profiling, cache limits,
//! recording threads, and the counts and times of the last frame.

use crate::commands::CommandCounts;
use crate::graph::run::descriptor_cache::DescriptorStats;
use crate::graph::run::execute::{GraphRunner, MAX_RECORDING_THREADS};
use crate::graph::run::profile::PassTime;
use crate::pipeline::PipelineCache;

impl GraphRunner {
    /// Times each pass of the frames run from now on with timestamp
    /// queries (see [`GraphRunner::pass_times`]). Returns whether the device
    /// can: a queue without timestamps logs why and leaves profiling off.
    pub fn set_profiling(&mut self, on: bool) -> bool {
        if on && self.shared.info.timestamp_bits == 0 {
            log::warn!(
                "lanterna: '{}' has no timestamps on its queue (timestampValidBits = 0): \
                 per-pass GPU times are not available",
                self.shared.info.name
            );
            self.profiling = false;
            return false;
        }
        self.profiling = on;
        true
    }

    /// Whether frames time their passes.
    pub fn profiling(&self) -> bool {
        self.profiling
    }

    /// The GPU time of each pass of the latest profiled frame that has
    /// finished (in execution order); `None` before one has.
    pub fn pass_times(&self) -> Option<&[PassTime]> {
        self.slots
            .iter()
            .filter_map(|s| s.profile.as_ref()?.results.as_ref())
            .max_by_key(|(frame, _)| *frame)
            .map(|(_, times)| times.as_slice())
    }

    /// Plans answered from the shape cache, and plans compiled.
    pub fn plan_cache_stats(&self) -> (u64, u64) {
        (self.plan_hits, self.plan_misses)
    }

    /// Keeps at most `limit` compiled plans (at least 1), evicting the least
    /// recently used (default [`DEFAULT_PLAN_LIMIT`](crate::graph::DEFAULT_PLAN_LIMIT)).
    pub fn set_plan_limit(&mut self, limit: usize) {
        drop(self.plans.set_limit(limit));
    }

    /// Plans held, and plans evicted so far.
    pub fn plan_cache_size(&self) -> (usize, u64) {
        (self.plans.len(), self.plans.evictions())
    }

    /// The cache of the pipelines of declared draws.
    pub fn pipeline_cache(&self) -> &PipelineCache {
        &self.pipelines
    }

    /// The frame slot the next frame runs in (0 to frames in flight − 1):
    /// the index of the per-frame buffers it may use.
    pub fn next_slot(&self) -> usize {
        (self.frame % self.slots.len() as u64) as usize
    }

    /// How many frames may be in flight at once.
    pub fn frames_in_flight(&self) -> usize {
        self.slots.len()
    }

    /// Descriptor pools held by frames in flight (one per descriptor set a
    /// pass made and retained), freed as their frames end.
    pub fn retained_descriptor_pools(&self) -> usize {
        self.slots.iter().map(|s| s.retained.len()).sum()
    }

    /// The graphics commands the last frame recorded, by kind, and the
    /// binds it skipped because they changed nothing.
    pub fn command_counts(&self) -> CommandCounts {
        self.counts
    }

    /// The persistent descriptor sets: how many were made, reused, freed
    /// and are held.
    pub fn descriptor_stats(&self) -> DescriptorStats {
        self.descriptors.stats()
    }

    /// Uniform arena buffers allocated so far (one a frame slot, unless a
    /// frame needed more than its slot's held), and the bytes of per-draw
    /// uniform data the last frame wrote.
    pub fn uniform_arena_stats(&self) -> (u64, u64) {
        self.arena_stats
    }

    /// Records the declared draws of frames from now on on `threads`
    /// threads (at least 1; 1 records on the calling thread alone). A frame
    /// with at least [`PARALLEL_DRAWS`](crate::graph::PARALLEL_DRAWS) declared draws splits its passes'
    /// draws into chunks recorded in parallel into secondary command
    /// buffers, executed in order: the same commands, the same images; it
    /// uses as many of the threads as its draws fill (1,024 draws a thread
    /// at least). The default is the number of cores, at most
    /// [`MAX_RECORDING_THREADS`], but 1 on a CPU device such as lavapipe,
    /// whose rasterizer runs on those cores (a second recording thread
    /// made frames slower there).
    pub fn set_recording_threads(&mut self, threads: usize) {
        self.recording_threads = threads.clamp(1, MAX_RECORDING_THREADS);
    }

    /// How later plans order independent passes
    /// ([`Order::MemorySaving`](crate::graph::Order::MemorySaving) cuts the
    /// transient memory alive at once). Plans are kept per order.
    pub fn set_order(&mut self, order: crate::graph::compile::order::Order) {
        self.order = order;
    }

    /// Whether passes that ask for the async compute queue
    /// ([`PassBuilder::on_async_queue`](crate::graph::PassBuilder::on_async_queue))
    /// get it: on the context's dedicated compute family where the device
    /// has one (the default there), or else as a second submission to the
    /// main queue, ordered by timeline semaphores (off by default: it
    /// overlaps nothing, but tests the same plan). Plans are kept per
    /// setting.
    pub fn set_async_queue(&mut self, on: bool) {
        self.async_lane = on;
    }

    /// Whether the async lane is on ([`GraphRunner::set_async_queue`]).
    pub fn async_queue(&self) -> bool {
        self.async_lane
    }

    /// Threads that record declared draws.
    pub fn recording_threads(&self) -> usize {
        self.recording_threads
    }

    /// How long the last frame took to record its commands once its
    /// declared draws were compiled: the recording threads' secondary
    /// buffers and the primary buffer (wall time on the calling thread;
    /// submission not included).
    pub fn recording_time(&self) -> std::time::Duration {
        self.recording_time
    }

    /// How long the last `run` took on the calling thread before it
    /// submitted the frame: the plan found, uploads written, draws
    /// compiled and recorded, buffers ended: the CPU a frame costs the
    /// application, apart from the device's work (which a CPU device
    /// such as lavapipe does on the same cores).
    pub fn cpu_time(&self) -> std::time::Duration {
        self.cpu_time
    }

    /// How long the last frame took to compile its declared draws into
    /// commands (pipelines found, descriptor sets found or written, draws
    /// ordered, uniform data copied to the arena), before recording.
    pub fn compile_time(&self) -> std::time::Duration {
        self.compile_time
    }

    /// Frames run so far.
    pub fn frames(&self) -> u64 {
        self.frame
    }
}
