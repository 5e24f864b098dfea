//! Which descriptor bindings a module indexes non-uniformly
//! (`nonuniformEXT(i)` in GLSL, implied for WGSL's `binding_array`): the
//! bindings whose variable an access chain decorated `NonUniform` (or
//! indexed by a `NonUniform` id) starts from. A plain word scan of a module
//! that passed the structural scan.

use std::collections::{HashMap, HashSet};

const OP_DECORATE: u32 = 71;
const OP_ACCESS_CHAIN: u32 = 65;
const OP_IN_BOUNDS_ACCESS_CHAIN: u32 = 66;
const DECORATION_NON_UNIFORM: u32 = 5300;
const DECORATION_BINDING: u32 = 33;
const DECORATION_DESCRIPTOR_SET: u32 = 34;

/// The `(set, binding)`s indexed non-uniformly.
pub(crate) fn nonuniform_bindings(words: &[u32]) -> HashSet<(u32, u32)> {
    let mut nonuniform = HashSet::new();
    let (mut sets, mut bindings) = (HashMap::new(), HashMap::new());
    let mut chains: Vec<(u32, u32, Vec<u32>)> = Vec::new();
    let mut at = 5;
    while at < words.len() {
        let (len, op) = ((words[at] >> 16) as usize, words[at] & 0xffff);
        if len == 0 || at + len > words.len() {
            break;
        }
        let w = &words[at + 1..at + len];
        match op {
            OP_DECORATE if w.len() >= 2 => match w[1] {
                DECORATION_NON_UNIFORM => {
                    nonuniform.insert(w[0]);
                }
                DECORATION_DESCRIPTOR_SET if w.len() >= 3 => {
                    sets.insert(w[0], w[2]);
                }
                DECORATION_BINDING if w.len() >= 3 => {
                    bindings.insert(w[0], w[2]);
                }
                _ => {}
            },
            // Result type, result, base, indices...
            OP_ACCESS_CHAIN | OP_IN_BOUNDS_ACCESS_CHAIN if w.len() >= 3 => {
                chains.push((w[1], w[2], w[3..].to_vec()))
            }
            _ => {}
        }
        at += len;
    }
    chains
        .iter()
        .filter(|(result, _, indices)| {
            nonuniform.contains(result) || indices.iter().any(|i| nonuniform.contains(i))
        })
        .filter_map(|(_, base, _)| Some((*sets.get(base)?, *bindings.get(base)?)))
        .collect()
}
