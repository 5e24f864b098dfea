//! A frame's declared draws compiled, before anything is recorded, into
//! plain bind-and-draw commands: each draw's pipeline (one cache lookup a
//! run of draws that share it), its descriptor sets (the pass's shared
//! bindings written once, the draw's own from the persistent cache), its
//! push constants and per-draw uniform bytes, its buffers. Opaque draws
//! that write depth are then ordered by pipeline, sets and mesh, so the
//! recorder (which skips binds that change nothing) binds each once.
//! Recording a list is a loop over plain data that any thread can run.

use std::ops::Range;
use std::sync::Arc;

use ash::vk;

use crate::context::Context;
use crate::descriptors::DescriptorSetBuilder;
use crate::error::{Error, GraphError, Result};
use crate::graph::declare::bound::PassSet;
use crate::graph::declare::bound::{declared_names, Bound, Named};
use crate::graph::declare::desc::PassDesc;
use crate::graph::declare::draw::Draw;
use crate::graph::declare::pass_context::Physical;
use crate::graph::run::bind::{resolve, Resolved};
use crate::graph::run::descriptor_cache::{DescriptorCache, ResourceKey};
use crate::graph::run::draw_inputs::{
    check_set_count, draw_desc, same_sets_source, vertex_input, MAX_DRAW_SETS,
    MAX_DRAW_VERTEX_BUFFERS,
};
use crate::memory::Buffer;
use crate::pipeline::{GraphicsPipeline, LayoutSource, PipelineCache};

pub(crate) const NO_OFFSET: u32 = u32::MAX;

/// One draw, ready to record.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DrawCmd {
    pub(crate) pipeline: vk::Pipeline,
    pub(crate) layout: vk::PipelineLayout,
    /// The pipeline's order of first appearance in its pass (sort key).
    pub(crate) rank: u32,
    pub(crate) push_stages: vk::ShaderStageFlags,
    pub(crate) sets: [vk::DescriptorSet; MAX_DRAW_SETS],
    pub(crate) offsets: [u32; MAX_DRAW_SETS],
    /// Push-constant bytes: a range of [`DrawList::push`], pushed at 0.
    pub(crate) push: (u32, u32),
    pub(crate) vertex: [vk::Buffer; MAX_DRAW_VERTEX_BUFFERS],
    pub(crate) vertex_buffers: u8,
    pub(crate) index: Option<(vk::Buffer, vk::IndexType)>,
    pub(crate) count: u32,
    pub(crate) instances: u32,
    pub(crate) reorderable: bool,
    /// First index, vertex offset (a mesh pool's slice) and first instance
    /// (a draw's row).
    pub(crate) at: (u32, i32, u32),
    /// A draw with a row and no push constants: batched with its like.
    pub(crate) batchable: bool,
    /// Drawn by `vkCmdDrawIndexedIndirect` of this many commands at this
    /// offset of the row arena (a batch), instead of one draw.
    pub(crate) indirect: Option<(u64, u32)>,
}

/// A frame's compiled draws.
#[derive(Debug, Default)]
pub(crate) struct DrawList {
    pub(crate) cmds: Vec<DrawCmd>,
    pub(crate) push: Vec<u8>,
    /// The bytes of the frame's uniform arena, as they are uploaded.
    pub(crate) uniform: Vec<u8>,
    /// The rows of draws with rows, as uploaded at the row arena's start.
    pub(crate) rows: Vec<u8>,
    /// The batches' indirect commands, uploaded after the rows.
    pub(crate) indirect: Vec<u8>,
    /// The row arena the batches' commands are read from.
    pub(crate) rows_buffer: vk::Buffer,
}

impl DrawList {
    /// Empties the list, keeping its capacity.
    pub(crate) fn clear(&mut self) {
        self.cmds.clear();
        self.push.clear();
        self.uniform.clear();
        self.rows.clear();
        self.indirect.clear();
    }
}

/// What compiling a frame's draws uses.
pub(crate) struct Compiler<'c, 'p> {
    pub(crate) ctx: &'c Context,
    pub(crate) cache: &'c PipelineCache,
    pub(crate) descriptors: &'c mut DescriptorCache,
    /// The pipelines the frame binds, held until it ends.
    pub(crate) used: &'c mut Vec<Arc<GraphicsPipeline>>,
    pub(crate) frame: u64,
    pub(crate) physical: &'c [Physical<'p>],
    pub(crate) graph: u64,
    /// The frame slot's uniform arena and the offset alignment.
    pub(crate) arena: Option<&'c Buffer>,
    pub(crate) align: u64,
    /// The frame slot's row arena (rows, then indirect commands from the
    /// offset given), and whether batches may be multi-draw.
    pub(crate) rows: Option<(&'c Buffer, u64)>,
    pub(crate) multi_draw: bool,
    pub(crate) list: &'c mut DrawList,
    /// Scratch: resources of the set being looked up.
    pub(crate) keys: Vec<(u32, ResourceKey)>,
}

/// The set a draw before used at one set number: its pipeline layout, what
/// it holds, and the set.
type LastSet = (
    vk::PipelineLayout,
    Vec<(u32, ResourceKey)>,
    vk::DescriptorSet,
);

/// Where a name of a draw's set comes from.
#[derive(Clone, Copy)]
enum Source<'b, 'a> {
    Bound(&'b Bound<'a>),
    /// The draw's uniform data (in the frame's arena).
    Arena,
    /// The frame's row arena (a draw's row block).
    Rows,
}

/// A draw's uniform data once in the arena's bytes: its block name, set
/// and offset.
type ArenaAt<'d> = (&'d str, u32, u64);

/// What compiling a pass's draws keeps from one draw to the next.
struct PassScratch<'d, 'a> {
    /// The pass's pipelines in order of first appearance (the sort rank).
    ranks: Vec<vk::Pipeline>,
    /// Sets written from the pass's bindings alone: (layout, set, set).
    shared: Vec<(vk::PipelineLayout, u32, vk::DescriptorSet)>,
    /// The last draw's own set, by set number: its layout and resources.
    last_own: Vec<Option<LastSet>>,
    /// Which of the pass's bindings some draw used.
    pass_names_used: Vec<bool>,
    /// One list of a set's entries, refilled for each set of each draw.
    entries: Vec<(&'d str, Source<'d, 'a>)>,
}

impl PassScratch<'_, '_> {
    /// The pipeline's rank in the pass: its order of first appearance.
    #[inline]
    fn rank_of(&mut self, raw: vk::Pipeline) -> u32 {
        match self.ranks.iter().position(|&p| p == raw) {
            Some(r) => r as u32,
            None => {
                self.ranks.push(raw);
                self.ranks.len() as u32 - 1
            }
        }
    }
}

impl<'p> Compiler<'_, 'p> {
    /// Compiles `draws` of `pass` (with the pass's shared `bindings`) onto
    /// the list; returns their range. `in_order`: keep declaration order.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn compile_pass(
        &mut self,
        pass: &PassDesc,
        (bindings, pass_sets): (&[Named<'_>], &[PassSet<'_>]),
        draws: &[Draw<'_>],
        (colors, depth, samples): (&[vk::Format], Option<vk::Format>, u32),
        in_order: bool,
    ) -> Result<Range<usize>> {
        let start = self.list.cmds.len();
        let mut current: Option<(usize, Arc<GraphicsPipeline>)> = None;
        let mut scratch = PassScratch {
            ranks: Vec::new(),
            shared: Vec::new(),
            last_own: vec![None; MAX_DRAW_SETS],
            pass_names_used: vec![false; bindings.len()],
            entries: Vec::new(),
        };
        for (i, draw) in draws.iter().enumerate() {
            let pipeline = match &mut current {
                Some((j, p)) if draws[*j].same_pipeline(draw) => &*p,
                slot => {
                    let desc = draw_desc(pass, draw, (colors, depth, samples));
                    let p = self.cache.graphics(&desc)?;
                    self.used.push(p.clone());
                    &slot.insert((i, p)).1
                }
            };
            let layout = pipeline.resources();
            let rank = scratch.rank_of(pipeline.raw());
            check_set_count(layout, pass)?;
            // A draw binding what the draw before it bound, through the
            // same pipeline, with no uniform data or row of its own, takes
            // that draw's sets as they are (the common case: every draw
            // naming the camera).
            let before = self.list.cmds.last().filter(|c| {
                i > 0
                    && self.list.cmds.len() > start
                    && c.pipeline == pipeline.raw()
                    && same_sets_source(&draws[i - 1], draw)
            });
            let (sets, offsets, row_at) = if let Some(c) = before {
                (c.sets, c.offsets, None)
            } else {
                let (own_sets, arena_at) = self.own_sets(layout, pass, draw)?;
                let (own_sets, row_set, row_at) = self.row_of(layout, pass, draw, own_sets)?;
                let (sets, offsets) = self.draw_sets(
                    pipeline,
                    pass,
                    (draw, bindings, pass_sets),
                    (own_sets, arena_at, row_set),
                    &mut scratch,
                )?;
                (sets, offsets, row_at)
            };
            let (push, push_stages) = self.push_constants((layout, pipeline.name()), pass, draw)?;
            let (vertex, index, mut count) = vertex_input(draw, pass)?;
            let (mut first_index, mut vertex_offset) = (0, 0);
            if let Some((n, first, offset)) = draw.slice {
                (count, first_index, vertex_offset) = (n, first, offset);
            }
            let first_instance: u32 = row_at.unwrap_or_default();
            self.list.cmds.push(DrawCmd {
                pipeline: pipeline.raw(),
                layout: pipeline.raw_layout(),
                rank,
                push_stages,
                sets,
                offsets,
                push,
                vertex,
                vertex_buffers: draw.mesh.buffers.len() as u8,
                index,
                count,
                instances: draw.instances,
                reorderable: !in_order && depth.is_some() && draw.reorderable(),
                at: (first_index, vertex_offset, first_instance),
                batchable: row_at.is_some() && push.1 == 0 && index.is_some(),
                indirect: None,
            });
        }
        if !draws.is_empty() {
            if let Some(k) = scratch.pass_names_used.iter().position(|u| !u) {
                return Err(GraphError::UnusedPassBinding {
                    pass: pass.name.clone(),
                    name: bindings[k].0.to_string(),
                }
                .into());
            }
        }
        if let Some((buffer, _)) = self.rows {
            self.list.rows_buffer = buffer.raw();
        }
        Ok(start..self.list.cmds.len())
    }

    /// Which sets the draw's own bindings and uniform data touch (a bit a
    /// set), with its uniform data's block name, set and offset once
    /// written into the arena's bytes (its window aligned).
    #[inline]
    fn own_sets<'d>(
        &mut self,
        layout: &crate::pipeline::ResourceLayout,
        pass: &PassDesc,
        draw: &'d Draw<'_>,
    ) -> Result<(u32, Option<ArenaAt<'d>>)> {
        let unknown = |name: &str| GraphError::UnknownBinding {
            pass: pass.name.clone(),
            name: name.to_string(),
            declared: declared_names(layout),
        };
        let mut own_sets = 0u32;
        for (name, _) in &draw.bindings {
            let (set, _) = layout.find(name).ok_or_else(|| unknown(name))?;
            own_sets |= 1 << set;
        }
        let Some((name, data)) = &draw.uniform else {
            return Ok((own_sets, None));
        };
        let (set, binding) = layout.find(name).ok_or_else(|| unknown(name))?;
        let block = binding.block_size.map_or(data.len() as u64, u64::from);
        if data.len() as u64 != block {
            return Err(Error::SizeMismatch {
                what: format!(
                    "uniform data for block '{name}' of a draw in pass '{}'",
                    pass.name
                ),
                given: data.len() as u64,
                expected: block,
            });
        }
        let at = self.list.uniform.len() as u64;
        self.list.uniform.extend_from_slice(data);
        let end = (self.list.uniform.len() as u64).div_ceil(self.align) * self.align;
        self.list.uniform.resize(end as usize, 0);
        Ok((own_sets | 1 << set, Some((name, set, at))))
    }

    /// The draw's descriptor set of each set number its layout has, with
    /// the arena offset of the set holding its uniform data: a set only the
    /// pass's bindings fill is written once a pass and layout; one the
    /// draw's own bindings touch takes the draw's names first, then the
    /// pass's for the names it does not give.
    #[inline]
    fn draw_sets<'d, 'a>(
        &mut self,
        pipeline: &GraphicsPipeline,
        pass: &PassDesc,
        (draw, bindings, pass_sets): (&'d Draw<'a>, &'d [Named<'a>], &[PassSet<'_>]),
        (own_sets, arena_at, row_set): (u32, Option<ArenaAt<'d>>, Option<(&'d str, u32)>),
        scratch: &mut PassScratch<'d, 'a>,
    ) -> Result<([vk::DescriptorSet; MAX_DRAW_SETS], [u32; MAX_DRAW_SETS])> {
        let layout = pipeline.resources();
        let mut sets = [vk::DescriptorSet::null(); MAX_DRAW_SETS];
        let mut offsets = [NO_OFFSET; MAX_DRAW_SETS];
        for (s, set_bindings) in layout.sets.iter().enumerate() {
            if set_bindings.is_empty() {
                continue;
            }
            let s32 = s as u32;
            // A whole set the pass binds (a bindless heap), when it fits.
            let whole = pass_sets.iter().find(|p| p.index == s32);
            if let Some(p) = whole.filter(|p| p.bindings == set_bindings.as_slice()) {
                sets[s] = p.raw;
                continue;
            }
            if set_bindings.iter().any(|b| b.count == 0) {
                return Err(Error::InvalidInput {
                    what: format!(
                        "a draw in pass '{}' with pipeline '{}'",
                        pass.name,
                        pipeline.name()
                    ),
                    why: format!(
                        "its set {s} is a bindless heap's (a runtime-sized array){}: bind the \
                         heap for the pass with PassBuilder::bind_set",
                        if whole.is_some() {
                            ", and the set the pass binds there has other bindings"
                        } else {
                            ""
                        }
                    ),
                });
            }
            let playout = pipeline.raw_layout();
            if own_sets & (1 << s) == 0 {
                if let Some(&(_, _, set)) = scratch
                    .shared
                    .iter()
                    .find(|(l, n, _)| *l == playout && *n == s32)
                {
                    sets[s] = set;
                    continue;
                }
            }
            let entries = &mut scratch.entries;
            entries.clear();
            for (name, bound) in &draw.bindings {
                if layout.find(name).map(|f| f.0) == Some(s32) {
                    entries.push((name, Source::Bound(bound)));
                }
            }
            if let Some((name, set, at)) = arena_at {
                if set == s32 {
                    entries.push((name, Source::Arena));
                    offsets[s] = at as u32;
                }
            }
            if let Some((name, set)) = row_set {
                if set == s32 {
                    entries.push((name, Source::Rows));
                }
            }
            for (k, (name, bound)) in bindings.iter().enumerate() {
                if layout.find(name).map(|f| f.0) == Some(s32)
                    && !entries.iter().any(|(n, _)| n == name)
                {
                    scratch.pass_names_used[k] = true;
                    entries.push((name, Source::Bound(bound)));
                }
            }
            let set = self.set_for(pipeline, pass, s32, entries, &mut scratch.last_own[s])?;
            if own_sets & (1 << s) == 0 {
                scratch.shared.push((playout, s32, set));
            }
            sets[s] = set;
        }
        Ok((sets, offsets))
    }

    /// The draw's push constants appended to the list, checked against the
    /// pipeline's range: their (offset, length) in the list and stages.
    #[inline]
    fn push_constants(
        &mut self,
        (layout, pipeline_name): (&crate::pipeline::ResourceLayout, &str),
        pass: &PassDesc,
        draw: &Draw<'_>,
    ) -> Result<((u32, u32), vk::ShaderStageFlags)> {
        let push_at = self.list.push.len() as u32;
        // A draw with a row keeps its row's bytes where pushes go.
        let push = if draw.row.is_some() {
            &[]
        } else {
            draw.push.as_slice()
        };
        if push.is_empty() {
            return Ok(((push_at, 0), vk::ShaderStageFlags::empty()));
        }
        let stages = layout.whole_push(
            push.len(),
            || format!("a draw in pass '{}'", pass.name),
            pipeline_name,
        )?;
        self.list.push.extend_from_slice(push);
        Ok(((push_at, push.len() as u32), stages))
    }

    /// The set `set` of `pipeline` holding `entries`, from the cache (or
    /// the draw before's, when it held the same).
    fn set_for(
        &mut self,
        pipeline: &GraphicsPipeline,
        pass: &PassDesc,
        set: u32,
        entries: &[(&str, Source<'_, '_>)],
        last: &mut Option<LastSet>,
    ) -> Result<vk::DescriptorSet> {
        let layout = pipeline.resources();
        let arenas = (self.arena, self.rows.map(|r| r.0));
        let mut keys = std::mem::take(&mut self.keys);
        keys.clear();
        let (physical, graph) = (self.physical, self.graph);
        let resolve_entry = |name: &str, source| {
            resolve_entry(name, source, physical, graph, &pass.name, arenas, layout)
        };
        for &(name, source) in entries {
            let binding = layout.find(name).map_or(0, |f| f.1.binding);
            let r = resolve_entry(name, source)?;
            keys.push((binding, r.key()));
        }
        let playout = pipeline.raw_layout();
        if let Some((l, k, s)) = last.as_ref() {
            if *l == playout && *k == keys {
                let s = *s;
                self.keys = keys;
                return Ok(s);
            }
        }
        let ctx = self.ctx;
        let found = self.descriptors.get_or_write(
            &layout.sets[set as usize],
            &keys,
            self.frame,
            |allocate| {
                let mut builder = DescriptorSetBuilder::new(ctx, pipeline, set);
                for &(name, source) in entries {
                    builder = resolve_entry(name, source)?.write(builder, name)?;
                }
                builder.build_with(|set_layout, _| allocate(set_layout))
            },
        );
        let found = found?;
        *last = Some((playout, keys.clone(), found));
        self.keys = keys;
        Ok(found)
    }
}

/// The resource `source` gives the binding `name` of `layout`.
fn resolve_entry<'r>(
    name: &str,
    source: Source<'_, 'r>,
    physical: &[Physical<'r>],
    graph: u64,
    pass: &str,
    (arena, rows): (Option<&'r Buffer>, Option<&'r Buffer>),
    layout: &crate::pipeline::ResourceLayout,
) -> Result<Resolved<'r>> {
    Ok(match source {
        Source::Bound(b) => resolve(b, physical, graph, pass, name)?,
        Source::Arena => {
            let arena = arena.ok_or_else(|| Error::InvalidInput {
                what: format!("uniform data '{name}' in pass '{pass}'"),
                why: "the frame has no uniform arena".to_string(),
            })?;
            let range = layout.find(name).and_then(|f| f.1.block_size).unwrap_or(1);
            Resolved::Dynamic(arena, range as u64)
        }
        Source::Rows => match rows {
            Some(b) => Resolved::Buffer(b),
            None => {
                return Err(Error::InvalidInput {
                    what: format!("the rows of block '{name}' in pass '{pass}'"),
                    why: "the frame has no row arena".to_string(),
                })
            }
        },
    })
}
