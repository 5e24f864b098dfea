//! Recording a frame's compiled draws: a loop over plain data that any
//! thread can run, through a bind state that skips binds that change
//! nothing.

use ash::vk;

use crate::commands::BindState;
use crate::graph::run::draw_list::DrawList;
use crate::graph::run::draw_list::{DrawCmd, NO_OFFSET};

/// Records `cmds` (of `list`) through `state`, which skips binds that
/// change nothing.
pub(crate) fn record_draws(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    state: &mut BindState,
    list: &DrawList,
    cmds: &[DrawCmd],
) {
    let rows = list.rows_buffer;
    for c in cmds {
        state.bind_pipeline(device, cmd, c.pipeline, c.layout);
        for (s, &set) in c.sets.iter().enumerate() {
            if set == vk::DescriptorSet::null() {
                continue;
            }
            let offsets: &[u32] = if c.offsets[s] == NO_OFFSET {
                &[]
            } else {
                std::slice::from_ref(&c.offsets[s])
            };
            state.bind_set(device, cmd, s as u32, set, offsets);
        }
        if c.push.1 > 0 {
            let bytes = &list.push[c.push.0 as usize..(c.push.0 + c.push.1) as usize];
            state.push_constants(device, cmd, c.push_stages, 0, bytes);
        }
        for (b, &buffer) in c.vertex[..c.vertex_buffers as usize].iter().enumerate() {
            state.bind_vertex_buffer(device, cmd, b as u32, buffer, 0);
        }
        match (c.index, c.indirect) {
            (Some((buffer, index_type)), Some((offset, n))) => {
                state.bind_index_buffer(device, cmd, buffer, 0, index_type);
                state.draw_indirect(device, cmd, true, rows, offset, n, 20);
            }
            (Some((buffer, index_type)), None) => {
                state.bind_index_buffer(device, cmd, buffer, 0, index_type);
                state.draw_indexed(device, cmd, c.count, c.instances, c.at);
            }
            (None, _) => state.draw(device, cmd, c.count, c.instances, 0),
        }
    }
}
