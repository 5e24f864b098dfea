//! Recording a frame's compiled draws on several threads. Each pass's
//! draws are cut into chunks; the chunks, in frame order, are dealt to the
//! threads in contiguous runs of about equal draw counts; each thread
//! records its chunks into secondary command buffers from a command pool
//! of its own (one a thread and frame slot, reset when the slot's frame
//! has finished). The primary buffer then executes a pass's chunks in
//! order inside its rendering scope: the same commands as one thread
//! would record, so the same images.

use std::ops::Range;

use ash::vk;

use super::draw_list::{record_draws, DrawList};
use crate::commands::{BindState, CommandCounts};
use crate::error::{Error, Result, VkContext};

/// Draws a chunk holds at least (fewer only when a pass has fewer).
const MIN_CHUNK: usize = 256;

/// One run of a pass's draws, recorded into one secondary buffer.
#[derive(Debug, Clone)]
pub(crate) struct Chunk {
    /// The pass's index in the plan's order.
    pub(crate) pass: usize,
    /// Its draws: a range of the frame's [`DrawList`].
    pub(crate) range: Range<usize>,
    pub(crate) colors: Vec<vk::Format>,
    pub(crate) depth: Option<vk::Format>,
    pub(crate) extent: vk::Extent2D,
}

/// Cuts the draws `range` of pass `pass` into at most `threads` chunks of
/// at least [`MIN_CHUNK`] draws each (one for a short pass).
pub(crate) fn chunks_of(
    pass: usize,
    range: Range<usize>,
    threads: usize,
    formats: (&[vk::Format], Option<vk::Format>),
    extent: vk::Extent2D,
    out: &mut Vec<Chunk>,
) {
    let len = range.len();
    let pieces = threads.min(len.div_ceil(MIN_CHUNK)).max(1);
    for k in 0..pieces {
        let a = range.start + k * len / pieces;
        let b = range.start + (k + 1) * len / pieces;
        out.push(Chunk {
            pass,
            range: a..b,
            colors: formats.0.to_vec(),
            depth: formats.1,
            extent,
        });
    }
}

/// One recording thread's command pool and the secondary buffers made
/// from it.
#[derive(Debug, Default)]
struct Pool {
    pool: vk::CommandPool,
    buffers: Vec<vk::CommandBuffer>,
}

/// A frame slot's recording threads' pools.
#[derive(Debug, Default)]
pub(crate) struct Workers {
    pools: Vec<Pool>,
    /// Whether the slot's last frame used them (so they need a reset).
    used: bool,
}

impl Workers {
    /// Resets every pool; the slot's last frame has finished.
    pub(crate) fn reset(&mut self, device: &ash::Device) -> Result<()> {
        if !self.used {
            return Ok(());
        }
        for p in &self.pools {
            // SAFETY: the frame that executed these buffers has finished.
            unsafe { device.reset_command_pool(p.pool, vk::CommandPoolResetFlags::empty()) }
                .vk("vkResetCommandPool")?;
        }
        self.used = false;
        Ok(())
    }

    /// Records `chunks` of `list` on `threads` threads (the calling one
    /// among them). Returns each chunk's secondary buffer, in order, and
    /// what they recorded together.
    pub(crate) fn record(
        &mut self,
        device: &ash::Device,
        family: u32,
        list: &DrawList,
        chunks: &[Chunk],
        threads: usize,
    ) -> Result<(Vec<vk::CommandBuffer>, CommandCounts)> {
        let threads = threads.clamp(1, chunks.len().max(1));
        // Contiguous runs of chunks of about equal draw counts.
        let total: usize = chunks.iter().map(|c| c.range.len()).sum();
        let mut runs: Vec<Range<usize>> = Vec::with_capacity(threads);
        let mut start = 0;
        let mut done = 0;
        for t in 0..threads {
            let goal = total * (t + 1) / threads;
            let mut end = start;
            while end < chunks.len() && (done < goal || end == start) {
                done += chunks[end].range.len();
                end += 1;
            }
            if t + 1 == threads {
                end = chunks.len();
            }
            runs.push(start..end);
            start = end;
        }
        // Pools and buffers, made here, each used by one thread below.
        self.used = true;
        while self.pools.len() < threads {
            let info = vk::CommandPoolCreateInfo::default()
                .queue_family_index(family)
                .flags(vk::CommandPoolCreateFlags::TRANSIENT);
            // SAFETY: valid create info on a live device.
            let pool =
                unsafe { device.create_command_pool(&info, None) }.vk("vkCreateCommandPool")?;
            self.pools.push(Pool {
                pool,
                buffers: Vec::new(),
            });
        }
        for (run, pool) in runs.iter().zip(&mut self.pools) {
            let need = run.len();
            if pool.buffers.len() < need {
                let info = vk::CommandBufferAllocateInfo::default()
                    .command_pool(pool.pool)
                    .level(vk::CommandBufferLevel::SECONDARY)
                    .command_buffer_count((need - pool.buffers.len()) as u32);
                // SAFETY: the pool is this thread's own and idle.
                let more = unsafe { device.allocate_command_buffers(&info) }
                    .vk("vkAllocateCommandBuffers")?;
                pool.buffers.extend(more);
            }
        }
        let jobs: Vec<(&[Chunk], &[vk::CommandBuffer])> = runs
            .iter()
            .zip(&self.pools)
            .map(|(run, pool)| (&chunks[run.clone()], &pool.buffers[..run.len()]))
            .collect();
        let results: Vec<Result<CommandCounts>> = std::thread::scope(|scope| {
            let mut handles = Vec::new();
            for &(chunks, buffers) in &jobs[1..] {
                handles.push(scope.spawn(move || record_run(device, list, chunks, buffers)));
            }
            let mut results = vec![record_run(device, list, jobs[0].0, jobs[0].1)];
            for h in handles {
                results.push(h.join().unwrap_or_else(|_| {
                    Err(Error::InvalidInput {
                        what: "a recording thread".to_string(),
                        why: "it panicked".to_string(),
                    })
                }));
            }
            results
        });
        let mut counts = CommandCounts::default();
        for r in results {
            counts += r?;
        }
        let buffers = jobs.iter().flat_map(|(_, b)| b.iter().copied()).collect();
        Ok((buffers, counts))
    }

    /// Destroys the pools (and their buffers); the slot's frames have
    /// finished.
    pub(crate) fn destroy(&mut self, device: &ash::Device) {
        for p in self.pools.drain(..) {
            // SAFETY: no frame that executes these buffers is pending.
            unsafe { device.destroy_command_pool(p.pool, None) };
        }
    }
}

/// Records each chunk into its buffer.
fn record_run(
    device: &ash::Device,
    list: &DrawList,
    chunks: &[Chunk],
    buffers: &[vk::CommandBuffer],
) -> Result<CommandCounts> {
    let mut counts = CommandCounts::default();
    for (chunk, &cmd) in chunks.iter().zip(buffers) {
        let mut rendering = vk::CommandBufferInheritanceRenderingInfo::default()
            .color_attachment_formats(&chunk.colors)
            .depth_attachment_format(chunk.depth.unwrap_or(vk::Format::UNDEFINED))
            .rasterization_samples(vk::SampleCountFlags::TYPE_1);
        let inheritance = vk::CommandBufferInheritanceInfo::default().push_next(&mut rendering);
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(
                vk::CommandBufferUsageFlags::RENDER_PASS_CONTINUE
                    | vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT,
            )
            .inheritance_info(&inheritance);
        // SAFETY: the buffer was reset with its pool, which only this
        // thread uses this frame.
        unsafe { device.begin_command_buffer(cmd, &begin) }.vk("vkBeginCommandBuffer")?;
        // Secondaries inherit no dynamic state: the scope's viewport and
        // scissor, as the primary sets them.
        let mut state = BindState::default();
        state.set_viewport(
            device,
            cmd,
            vk::Viewport {
                x: 0.0,
                y: 0.0,
                width: chunk.extent.width as f32,
                height: chunk.extent.height as f32,
                min_depth: 0.0,
                max_depth: 1.0,
            },
        );
        state.set_scissor(
            device,
            cmd,
            vk::Rect2D {
                offset: vk::Offset2D { x: 0, y: 0 },
                extent: chunk.extent,
            },
        );
        record_draws(
            device,
            cmd,
            &mut state,
            list,
            &list.cmds[chunk.range.clone()],
        );
        // SAFETY: recording is complete.
        unsafe { device.end_command_buffer(cmd) }.vk("vkEndCommandBuffer")?;
        counts += state.counts;
    }
    Ok(counts)
}
