//! Recording a frame's compiled draws on several threads. Each pass's
//! draws are cut into chunks of about [`CHUNK`] draws; each thread takes
//! the next chunk not yet taken (so a thread that starts late or runs on a
//! busy core takes fewer) and records it into a secondary command buffer
//! from a command pool of its own (one a thread and frame slot, reset when
//! the slot's frame has finished). The primary buffer then executes a pass's chunks in
//! order inside its rendering scope: the same commands as one thread
//! would record, so the same images.

use std::ops::Range;

use ash::vk;

use crate::commands::{BindState, CommandCounts};
use crate::error::{Error, Result, VkContext};
use crate::graph::run::draw_list::DrawList;
use crate::graph::run::draw_record::record_draws;

/// Declared draws a frame needs before its recording is split over
/// threads: below it, starting threads costs more than it saves.
pub const PARALLEL_DRAWS: usize = 2048;

/// The fewest draws a recording thread is given: a frame records on as many
/// of the runner's threads as its draws fill this way.
pub(in crate::graph) const DRAWS_PER_THREAD: usize = 1024;

/// Draws a chunk holds, about (a pass is cut into equal chunks).
const CHUNK: usize = 256;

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
    /// The pass's samples a texel.
    pub(crate) samples: u32,
}

/// Cuts the draws `range` of pass `pass` into equal chunks of about
/// [`CHUNK`] draws (one for a short pass).
pub(crate) fn chunks_of(
    pass: usize,
    range: Range<usize>,
    formats: (&[vk::Format], Option<vk::Format>, u32),
    extent: vk::Extent2D,
    out: &mut Vec<Chunk>,
) {
    let len = range.len();
    let pieces = len.div_ceil(CHUNK).max(1);
    for k in 0..pieces {
        let a = range.start + k * len / pieces;
        let b = range.start + (k + 1) * len / pieces;
        out.push(Chunk {
            pass,
            range: a..b,
            colors: formats.0.to_vec(),
            depth: formats.1,
            samples: formats.2,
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
        // Each thread may take every chunk: as many buffers in each pool,
        // made here (kept for the next frames), each pool used by one
        // thread below.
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
        for pool in &mut self.pools[..threads] {
            let need = chunks.len();
            if pool.buffers.len() < need {
                let info = vk::CommandBufferAllocateInfo::default()
                    .command_pool(pool.pool)
                    .level(vk::CommandBufferLevel::SECONDARY)
                    .command_buffer_count((need - pool.buffers.len()) as u32);
                // SAFETY: the pool is idle (its frame finished, or new).
                let more = unsafe { device.allocate_command_buffers(&info) }
                    .vk("vkAllocateCommandBuffers")?;
                pool.buffers.extend(more);
            }
        }
        let next = std::sync::atomic::AtomicUsize::new(0);
        let take = || next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let pools = &self.pools[..threads];
        type Taken = Result<(Vec<(usize, vk::CommandBuffer)>, CommandCounts)>;
        let results: Vec<Taken> = std::thread::scope(|scope| {
            let take = &take;
            let handles: Vec<_> = pools[1..]
                .iter()
                .map(|pool| {
                    scope.spawn(move || record_taken(device, list, chunks, &pool.buffers, take))
                })
                .collect();
            let mut results = vec![record_taken(device, list, chunks, &pools[0].buffers, take)];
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
        let mut buffers = vec![vk::CommandBuffer::null(); chunks.len()];
        for r in results {
            let (taken, c) = r?;
            counts += c;
            for (chunk, buffer) in taken {
                buffers[chunk] = buffer;
            }
        }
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

/// Takes chunks (by `take`) until none is left, recording each into the
/// next of `buffers` (the thread's own); returns which chunk went where.
fn record_taken(
    device: &ash::Device,
    list: &DrawList,
    chunks: &[Chunk],
    buffers: &[vk::CommandBuffer],
    take: &dyn Fn() -> usize,
) -> Result<(Vec<(usize, vk::CommandBuffer)>, CommandCounts)> {
    let mut counts = CommandCounts::default();
    let mut taken = Vec::new();
    loop {
        let c = take();
        let (Some(chunk), Some(&cmd)) = (chunks.get(c), buffers.get(taken.len())) else {
            break;
        };
        counts += record_chunk(device, list, chunk, cmd)?;
        taken.push((c, cmd));
    }
    Ok((taken, counts))
}

/// Records one chunk into `cmd`.
fn record_chunk(
    device: &ash::Device,
    list: &DrawList,
    chunk: &Chunk,
    cmd: vk::CommandBuffer,
) -> Result<CommandCounts> {
    {
        let mut rendering = vk::CommandBufferInheritanceRenderingInfo::default()
            .color_attachment_formats(&chunk.colors)
            .depth_attachment_format(chunk.depth.unwrap_or(vk::Format::UNDEFINED))
            .rasterization_samples(crate::graph::declare::desc::sample_flag(chunk.samples));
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
        Ok(state.counts)
    }
}
