//! Recording a frame's submissions: each command buffer begun, the main
//! lane's history prologue and start releases, every pass of the
//! submission (barriers, draws or dispatches and record closure, between
//! timestamps and in a debug label, then its releases), and the frame's
//! end (final barriers and readback copies); then every buffer ended.

use std::collections::HashMap;
use std::ops::Range;

use ash::vk;

use crate::commands::{CommandCounts, Recorder};
use crate::context::{Context, Shared};
use crate::error::{Result, VkContext};
use crate::graph::compile::plan::Plan;
use crate::graph::compile::queues::{Lane, Submission};
use crate::graph::declare::builder::RenderGraph;
use crate::graph::declare::desc::{PassKind, ResourceId};
use crate::graph::declare::dispatch::Dispatch;
use crate::graph::declare::pass_context::{PassContext, Physical, RecordFn, Target};
use crate::graph::run::descriptor_cache::DescriptorCache;
use crate::graph::run::draw_list::DrawList;
use crate::graph::run::history::{self, HistoryImages};
use crate::graph::run::profile::SlotProfile;
use crate::graph::run::record::{in_pass, record_barriers, record_graphics};
use crate::memory::Buffer;

/// Everything recording a frame's submissions reads: the plan and its
/// graph, the frame's resources, its compiled draws and secondaries.
pub(in crate::graph) struct FrameRecording<'f, 'p> {
    pub ctx: &'f Context,
    pub shared: &'f Shared,
    pub plan: &'f Plan,
    pub graph: &'f RenderGraph<'f>,
    pub physical: &'f [Physical<'p>],
    pub history_valid: &'f [bool],
    pub histories: &'f HashMap<String, HistoryImages>,
    pub dispatches: &'f [Vec<Dispatch<'f>>],
    pub list: &'f DrawList,
    pub ranges: &'f [Range<usize>],
    pub secondaries: &'f [Vec<vk::CommandBuffer>],
    pub readbacks: &'f [(ResourceId, Buffer)],
    pub frame: u64,
}

/// What recording a frame changes besides its command buffers.
pub(in crate::graph) struct RecordingState<'s, 'r> {
    /// Each pass's record closure, taken when it runs.
    pub records: &'s mut [Option<RecordFn<'r>>],
    /// Descriptor pools of sets a pass retained for the frame.
    pub retained: &'s mut Vec<vk::DescriptorPool>,
    pub descriptors: &'s mut DescriptorCache,
    /// The slot's queries, when profiling, and the pass names of the
    /// profiled frame with whether it is a warm-up.
    pub profile: Option<(&'s mut SlotProfile, Vec<String>, bool)>,
    /// The command buffers begun (to end them, also after an error).
    pub begun: &'s mut Vec<vk::CommandBuffer>,
    pub counts: CommandCounts,
}

impl FrameRecording<'_, '_> {
    /// Records every submission into its command buffer (`cmds`, one a
    /// submission), leaving each begun and not ended.
    pub(in crate::graph) fn record(
        &self,
        cmds: &[vk::CommandBuffer],
        state: &mut RecordingState<'_, '_>,
    ) -> Result<()> {
        let submissions: &[Submission] = &self.plan.submissions;
        let first_main = submissions.iter().position(|s| s.lane == Lane::Main);
        let last_main = submissions.iter().rposition(|s| s.lane == Lane::Main);
        let device = self.shared.device();
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        for (si, sub) in submissions.iter().enumerate() {
            let cmd = cmds[si];
            // SAFETY: the buffer was reset with its pool.
            unsafe { device.begin_command_buffer(cmd, &begin) }.vk("vkBeginCommandBuffer")?;
            state.begun.push(cmd);
            if si == 0 {
                if let Some((profile, names, new_plan)) = &mut state.profile {
                    let host_reset = self
                        .shared
                        .info
                        .features
                        .contains(crate::Feature::HostQueryReset);
                    profile.begin(
                        device,
                        (host_reset, cmd),
                        (self.frame, *new_plan),
                        std::mem::take(names),
                    );
                }
            }
            let mut rec = Recorder::new(self.shared, cmd);
            if Some(si) == first_main {
                let (plan, desc) = (self.plan, &self.graph.desc);
                history::record_prologue(&mut rec, self.histories, desc, &plan.history_states);
                record_barriers(&mut rec, &plan.start_releases, self.physical, desc)?;
            }
            for i in sub.passes.clone() {
                self.record_pass(&mut rec, cmd, i, state)?;
            }
            if Some(si) == last_main {
                self.record_frame_end(&mut rec)?;
            }
            rec.finish();
            state.counts += rec.counts();
        }
        Ok(())
    }

    /// The pass at position `i`: its barriers, its commands (draws or
    /// dispatches and its record closure) between its timestamps and in a
    /// debug label, and the ownership releases after it.
    fn record_pass(
        &self,
        rec: &mut Recorder<'_>,
        cmd: vk::CommandBuffer,
        i: usize,
        state: &mut RecordingState<'_, '_>,
    ) -> Result<()> {
        let (plan, desc, graph) = (self.plan, &self.graph.desc, self.graph);
        let device = self.shared.device();
        let p = plan.order[i];
        let pass = &desc.passes[p];
        rec.begin_label(&pass.name);
        record_barriers(rec, &plan.barriers[i], self.physical, desc)?;
        if let Some((profile, ..)) = &state.profile {
            profile.stamp(device, cmd, i, false);
        }
        let record = state.records[p].take();
        let result = match pass.kind {
            PassKind::Graphics => record_graphics(
                rec,
                graph.id,
                pass,
                self.physical,
                self.history_valid,
                desc,
                record,
                state.retained,
                (self.list, &self.list.cmds[self.ranges[i].clone()]),
                &self.secondaries[i],
            ),
            _ => self.record_compute(rec, p, record, state),
        };
        if let Some((profile, ..)) = &state.profile {
            profile.stamp(device, cmd, i, true);
        }
        rec.end_label();
        result.map_err(|e| in_pass(e, &pass.name))?;
        if let Some(releases) = plan.releases.get(i) {
            record_barriers(rec, releases, self.physical, desc)?;
        }
        Ok(())
    }

    /// A compute or transfer pass: its declared dispatches, then its record
    /// closure.
    fn record_compute(
        &self,
        rec: &mut Recorder<'_>,
        p: usize,
        record: Option<RecordFn<'_>>,
        state: &mut RecordingState<'_, '_>,
    ) -> Result<()> {
        let (desc, graph) = (&self.graph.desc, self.graph);
        let pass = &desc.passes[p];
        for d in &self.dispatches[p] {
            d.record(
                self.ctx,
                rec,
                &pass.name,
                self.physical,
                graph.id,
                (&mut *state.descriptors, self.frame),
            )?;
        }
        match record {
            Some(f) => {
                let mut cx = PassContext {
                    graph: graph.id,
                    name: &pass.name,
                    physical: self.physical,
                    history_valid: self.history_valid,
                    declared: &pass.uses,
                    resources: &desc.resources,
                    target: Target::Commands(rec),
                    retained: state.retained,
                };
                f(&mut cx)
            }
            None => Ok(()),
        }
    }

    /// The end of the main lane's last submission: the final barriers, and
    /// the readback copies made visible to the host.
    fn record_frame_end(&self, rec: &mut Recorder<'_>) -> Result<()> {
        let (plan, desc) = (self.plan, &self.graph.desc);
        record_barriers(rec, &plan.final_barriers, self.physical, desc)?;
        for (r, buffer) in self.readbacks {
            match self.physical[*r] {
                Physical::Image(img) => rec.copy_image_to_buffer(img, buffer),
                // An upload's buffer may be bigger than the declared size.
                Physical::Buffer(b) => rec.copy_region(b, buffer, (0, 0, buffer.size()))?,
                Physical::Unused => {}
            }
        }
        if !self.readbacks.is_empty() {
            let to_host = [vk::MemoryBarrier2::default()
                .src_stage_mask(vk::PipelineStageFlags2::ALL_TRANSFER)
                .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                .dst_stage_mask(vk::PipelineStageFlags2::HOST)
                .dst_access_mask(vk::AccessFlags2::HOST_READ)];
            rec.pipeline_barrier(&[], &[], &to_host);
        }
        Ok(())
    }
}

/// Ends every begun command buffer (also after a recording error, so the
/// pool can reset them); the first error of either.
pub(in crate::graph) fn end_buffers(
    device: &ash::Device,
    begun: &[vk::CommandBuffer],
    recorded: Result<()>,
) -> Result<()> {
    let mut ended = Ok(());
    for &cmd in begun {
        // SAFETY: recording is over (also after an error, to reset later).
        let e = unsafe { device.end_command_buffer(cmd) }.vk("vkEndCommandBuffer");
        ended = ended.and(e);
    }
    recorded?;
    ended
}
