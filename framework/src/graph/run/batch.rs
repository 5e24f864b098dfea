//! Compiled draws ordered and batched: opaque draws that write depth
//! sorted by state (so each bind is recorded once), and (issue 30) declared
//! draws with rows: each draw's row of a storage
//! block its vertex shader indexes by `gl_InstanceIndex` goes into the
//! frame slot's row arena, and runs of such draws that bind the same
//! state become one `vkCmdDrawIndexedIndirect` of their commands (read
//! from the same arena, after the rows).

use crate::error::{Error, Result};
use crate::graph::declare::desc::PassDesc;
use crate::graph::declare::draw::Draw;
use ash::vk;

use crate::graph::run::draw_inputs::MAX_DRAW_SETS;
use crate::graph::run::draw_list::{Compiler, DrawCmd};

/// A draw's row once in the frame's rows: the sets its own data touches,
/// the row block's name and set, and the row's index.
pub(crate) type RowOf<'d> = (u32, Option<(&'d str, u32)>, Option<u32>);

/// Bytes the frame's rows and batches take in the row arena: (rows, at
/// most, each row aligned to its own size; indirect commands, at most).
pub(crate) fn row_bytes<'d>(draws: impl Iterator<Item = &'d Draw<'d>>) -> (u64, u64) {
    let (mut rows, mut commands) = (0u64, 0u64);
    for d in draws {
        if d.row.is_some() {
            rows += 2 * d.push.as_slice().len() as u64;
            commands += 20;
        }
    }
    (rows.div_ceil(16) * 16, commands)
}

impl Compiler<'_, '_> {
    /// The draw's row appended to the frame's rows (its offset a multiple
    /// of its size): the row block's set added to `own_sets`, that block's
    /// name and set, and the row's index (its first instance).
    #[inline]
    pub(crate) fn row_of<'d>(
        &mut self,
        layout: &crate::pipeline::ResourceLayout,
        pass: &PassDesc,
        draw: &'d Draw<'_>,
        own_sets: u32,
    ) -> Result<RowOf<'d>> {
        let Some(name) = draw.row else {
            return Ok((own_sets, None, None));
        };
        let what = || {
            format!(
                "the row of block '{name}' of a draw in pass '{}'",
                pass.name
            )
        };
        let found = layout.find(name).filter(|(_, b)| {
            b.kind == crate::reflect::DescriptorKind::StorageBuffer && b.count == 1
        });
        let Some((set, _)) = found else {
            return Err(Error::InvalidInput {
                what: what(),
                why: "the draw's shaders declare no storage block of that name (a row is an \
                      element of `buffer NAME { T rows[]; }`)"
                    .into(),
            });
        };
        let bytes = draw.push.as_slice();
        if bytes.is_empty() || draw.instances != 1 || self.rows.is_none() {
            return Err(Error::InvalidInput {
                what: what(),
                why: if bytes.is_empty() {
                    "it is empty".into()
                } else if draw.instances != 1 {
                    format!(
                        "the draw draws {} instances; a draw with a row draws one",
                        draw.instances
                    )
                } else {
                    "the frame has no row arena".into()
                },
            });
        }
        let size = bytes.len();
        let at = self.list.rows.len().div_ceil(size) * size;
        self.list.rows.resize(at, 0);
        self.list.rows.extend_from_slice(bytes);
        Ok((
            own_sets | 1 << set,
            Some((name, set)),
            Some((at / size) as u32),
        ))
    }
}

/// Replaces each run of two or more batchable draws of `cmds[start..]`
/// that bind the same state by one indirect draw of their commands
/// (appended to `indirect`, which lies at `base` in the row arena).
pub(crate) fn batch(cmds: &mut Vec<DrawCmd>, start: usize, indirect: &mut Vec<u8>, base: u64) {
    let same = |a: &DrawCmd, b: &DrawCmd| {
        a.pipeline == b.pipeline
            && a.layout == b.layout
            && a.sets == b.sets
            && a.offsets == b.offsets
            && a.vertex == b.vertex
            && a.vertex_buffers == b.vertex_buffers
            && a.index == b.index
    };
    let mut out = start;
    let mut i = start;
    while i < cmds.len() {
        let mut j = i + 1;
        if cmds[i].batchable {
            while j < cmds.len() && cmds[j].batchable && same(&cmds[i], &cmds[j]) {
                j += 1;
            }
        }
        let mut c = cmds[i];
        if j - i > 1 {
            let offset = base + indirect.len() as u64;
            for d in &cmds[i..j] {
                let (first_index, vertex_offset, first_instance) = d.at;
                for w in [
                    d.count,
                    d.instances,
                    first_index,
                    vertex_offset as u32,
                    first_instance,
                ] {
                    indirect.extend_from_slice(&w.to_le_bytes());
                }
            }
            c.indirect = Some((offset, (j - i) as u32));
        }
        cmds[out] = c;
        out += 1;
        i = j;
    }
    cmds.truncate(out);
}

impl DrawCmd {
    fn key(
        &self,
    ) -> (
        u32,
        [vk::DescriptorSet; MAX_DRAW_SETS],
        vk::Buffer,
        Option<vk::Buffer>,
    ) {
        (
            self.rank,
            self.sets,
            self.vertex[0],
            self.index.map(|i| i.0),
        )
    }
}

/// Sorts each run of reorderable draws (stably) by state.
pub(crate) fn sort_reorderable_runs(cmds: &mut [DrawCmd]) {
    let mut i = 0;
    while i < cmds.len() {
        if !cmds[i].reorderable {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < cmds.len() && cmds[j].reorderable {
            j += 1;
        }
        // A run already in order (one pipeline, one mesh: the common
        // case) is left as it is: checking costs a comparison a draw,
        // where the stable sort would allocate and move every draw.
        let run = &mut cmds[i..j];
        if !run.is_sorted_by_key(DrawCmd::key) {
            run.sort_by_key(DrawCmd::key);
        }
        i = j;
    }
}
