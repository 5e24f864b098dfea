//! A compute shader's workgroup size: the `LocalSize` execution mode, or the
//! constant decorated `BuiltIn WorkgroupSize` (which wins when both are
//! present, as the SPIR-V specification says), with the specialization
//! constant behind each component when there is one
//! (`layout(local_size_x_id = N) in;`).

use std::collections::HashMap;

/// The workgroup size of a compute entry point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct WorkgroupSize {
    /// The size in x, y and z, with every specialization constant at its
    /// default.
    pub size: [u32; 3],
    /// For each component, the `constant_id` of the specialization constant
    /// that sets it, if one does.
    pub spec_ids: [Option<u32>; 3],
}

const OP_EXECUTION_MODE: u32 = 16;
const OP_EXECUTION_MODE_ID: u32 = 331;
const OP_DECORATE: u32 = 71;
const OP_CONSTANT: u32 = 43;
const OP_CONSTANT_COMPOSITE: u32 = 44;
const OP_SPEC_CONSTANT: u32 = 50;
const OP_SPEC_CONSTANT_COMPOSITE: u32 = 51;
const MODE_LOCAL_SIZE: u32 = 17;
const MODE_LOCAL_SIZE_ID: u32 = 38;
const DECORATION_SPEC_ID: u32 = 1;
const DECORATION_BUILT_IN: u32 = 11;
const BUILT_IN_WORKGROUP_SIZE: u32 = 25;

/// The workgroup size of the entry point whose function is `function`;
/// `None` when the module declares none for it. The module has passed the
/// structural scan.
pub(crate) fn workgroup_size(words: &[u32], function: Option<u32>) -> Option<WorkgroupSize> {
    let mut literal: Option<[u32; 3]> = None;
    let mut by_id: Option<[u32; 3]> = None;
    let mut builtin: Option<u32> = None;
    let mut spec_ids: HashMap<u32, u32> = HashMap::new();
    // result id → its value (first word) for scalar constants.
    let mut scalars: HashMap<u32, u32> = HashMap::new();
    let mut composites: HashMap<u32, [u32; 3]> = HashMap::new();
    let mut i = 5;
    while i < words.len() {
        let count = ((words[i] >> 16) as usize).max(1);
        let op = words[i] & 0xffff;
        let args = &words[(i + 1).min(words.len())..(i + count).min(words.len())];
        let ours = |f: u32| function.is_none_or(|want| want == f);
        match (op, args) {
            (OP_EXECUTION_MODE, [f, MODE_LOCAL_SIZE, x, y, z, ..]) if ours(*f) => {
                literal = Some([*x, *y, *z]);
            }
            (OP_EXECUTION_MODE_ID, [f, MODE_LOCAL_SIZE_ID, x, y, z, ..]) if ours(*f) => {
                by_id = Some([*x, *y, *z]);
            }
            (OP_DECORATE, [target, DECORATION_BUILT_IN, BUILT_IN_WORKGROUP_SIZE, ..]) => {
                builtin = Some(*target);
            }
            (OP_DECORATE, [target, DECORATION_SPEC_ID, id, ..]) => {
                spec_ids.insert(*target, *id);
            }
            (OP_CONSTANT | OP_SPEC_CONSTANT, [_, result, value, ..]) => {
                scalars.insert(*result, *value);
            }
            (OP_CONSTANT_COMPOSITE | OP_SPEC_CONSTANT_COMPOSITE, [_, result, x, y, z]) => {
                composites.insert(*result, [*x, *y, *z]);
            }
            _ => {}
        }
        i += count;
    }
    let from_ids = |ids: [u32; 3]| -> Option<WorkgroupSize> {
        let mut size = [0; 3];
        for (s, id) in size.iter_mut().zip(ids) {
            *s = *scalars.get(&id)?;
        }
        Some(WorkgroupSize {
            size,
            spec_ids: ids.map(|id| spec_ids.get(&id).copied()),
        })
    };
    builtin
        .and_then(|id| composites.get(&id).copied())
        .and_then(from_ids)
        .or_else(|| by_id.and_then(from_ids))
        .or(literal.map(|size| WorkgroupSize {
            size,
            spec_ids: [None; 3],
        }))
}

/// The function id of each entry point, by name, in module order.
pub(crate) fn entry_functions(words: &[u32]) -> Vec<(String, u32)> {
    let mut out = Vec::new();
    let mut i = 5;
    while i < words.len() {
        let count = ((words[i] >> 16) as usize).max(1);
        let end = (i + count).min(words.len());
        if words[i] & 0xffff == 15 && count >= 4 {
            let function = words[i + 2];
            let name_words = &words[i + 3..end];
            let bytes: Vec<u8> = name_words.iter().flat_map(|w| w.to_le_bytes()).collect();
            let len = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
            out.push((
                String::from_utf8_lossy(&bytes[..len]).into_owned(),
                function,
            ));
        }
        i = end;
    }
    out
}
