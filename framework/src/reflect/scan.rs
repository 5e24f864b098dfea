//! A structural check of a SPIR-V module before any reflector sees it: the
//! header, the version, the id bound, and every instruction's length. What
//! passes can be walked without reading past the end or looping.

/// The SPIR-V magic number in the module's own byte order.
const MAGIC: u32 = 0x0723_0203;

/// The largest id bound accepted. The SPIR-V limits table recommends
/// 4,194,303; a module claiming more is rejected before anything is
/// allocated for it.
pub const MAX_ID_BOUND: u32 = 4_194_303;

/// Why a module failed the structural check.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum ScanError {
    /// The bytes or header are not a SPIR-V 1.0–1.6 module's.
    Header(String),
    /// An instruction (at `word`) cannot be walked, or its ids loop.
    Instruction {
        /// Where it starts (0 for a loop among several).
        word: usize,
        /// What is wrong.
        reason: String,
    },
    /// No `OpEntryPoint`.
    NoEntryPoint,
}

impl std::fmt::Display for ScanError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ScanError::Header(r) | ScanError::Instruction { reason: r, .. } => f.write_str(r),
            ScanError::NoEntryPoint => f.write_str("the module has no OpEntryPoint"),
        }
    }
}

/// Words of a module given as bytes (a `.spv` file), in host order. Accepts
/// both byte orders, as the SPIR-V specification asks.
pub(crate) fn words_from_bytes(bytes: &[u8]) -> Result<Vec<u32>, ScanError> {
    if !bytes.len().is_multiple_of(4) {
        return Err(ScanError::Header(format!(
            "{} bytes is not a whole number of 32-bit words",
            bytes.len()
        )));
    }
    let mut words: Vec<u32> = bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    if words.first() == Some(&MAGIC.swap_bytes()) {
        for w in &mut words {
            *w = w.swap_bytes();
        }
    }
    Ok(words)
}

/// Checks the header and walks every instruction. Returns the SPIR-V
/// version as (major, minor).
pub(crate) fn scan(words: &[u32]) -> Result<(u8, u8), ScanError> {
    if words.len() < 5 {
        return Err(ScanError::Header(format!(
            "{} words: a module has a five-word header at least",
            words.len()
        )));
    }
    if words[0] != MAGIC {
        return Err(ScanError::Header(format!(
            "first word {:#010x} is not the SPIR-V magic number 0x07230203 (not a SPIR-V module)",
            words[0]
        )));
    }
    let version = words[1];
    let (major, minor) = ((version >> 16) & 0xff, (version >> 8) & 0xff);
    if version & 0xff00_00ff != 0 || major != 1 || minor > 6 {
        return Err(ScanError::Header(format!(
            "version word {version:#010x}: only SPIR-V 1.0 to 1.6 are supported"
        )));
    }
    let bound = words[3];
    if bound == 0 || bound > MAX_ID_BOUND {
        return Err(ScanError::Header(format!(
            "id bound {bound} is outside 1..={MAX_ID_BOUND}"
        )));
    }
    if words[4] != 0 {
        return Err(ScanError::Header(format!(
            "reserved header word is {} (must be 0)",
            words[4]
        )));
    }
    let mut i = 5;
    let mut entry_points = 0;
    // OpAccessChain result → base: the reflector follows these to the
    // variable, so a cycle would never end (found by cargo fuzz).
    let mut chains: std::collections::HashMap<u32, u32> = Default::default();
    while i < words.len() {
        let count = (words[i] >> 16) as usize;
        let opcode = words[i] & 0xffff;
        if count == 0 {
            return Err(ScanError::Instruction {
                word: i,
                reason: format!("instruction at word {i} has a word count of 0"),
            });
        }
        if i + count > words.len() {
            return Err(ScanError::Instruction {
                word: i,
                reason: format!(
                    "instruction at word {i} (opcode {opcode}) claims {count} words, \
                     but the module ends after {} (truncated?)",
                    words.len() - i
                ),
            });
        }
        if spirq::spirv::Op::from_u32(opcode).is_none() {
            return Err(ScanError::Instruction {
                word: i,
                reason: format!(
                    "instruction at word {i} has opcode {opcode}, which the reflector does not \
                     know (an extension newer than SPIR-V 1.6 and spirq 1.3)"
                ),
            });
        }
        if opcode == 15 {
            entry_points += 1;
        }
        if opcode == OP_SPEC_CONSTANT_OP && count >= 4 {
            let inner = words[i + 3];
            if !allowed_in_spec_constant_op(inner) {
                return Err(ScanError::Instruction {
                    word: i,
                    reason: format!(
                        "OpSpecConstantOp at word {i} computes opcode {inner}, which SPIR-V does \
                         not allow in a specialization constant"
                    ),
                });
            }
        }
        if opcode == OP_ACCESS_CHAIN && count >= 4 {
            chains.insert(words[i + 2], words[i + 3]);
        }
        i += count;
    }
    if entry_points == 0 {
        return Err(ScanError::NoEntryPoint);
    }
    check_access_chains(&chains)?;
    Ok((major as u8, minor as u8))
}

const OP_ACCESS_CHAIN: u32 = 65;
const OP_SPEC_CONSTANT_OP: u32 = 52;

/// Whether SPIR-V allows `opcode` inside `OpSpecConstantOp` (the Shader
/// list and the Kernel list of its definition). Any other made the id
/// check's parser (rspirv) panic on operands it cannot read there (found
/// by cargo fuzz).
fn allowed_in_spec_constant_op(opcode: u32) -> bool {
    use spirq::spirv::Op;
    matches!(
        Op::from_u32(opcode),
        Some(
            Op::SConvert
                | Op::UConvert
                | Op::FConvert
                | Op::SNegate
                | Op::Not
                | Op::IAdd
                | Op::ISub
                | Op::IMul
                | Op::UDiv
                | Op::SDiv
                | Op::UMod
                | Op::SRem
                | Op::SMod
                | Op::ShiftRightLogical
                | Op::ShiftRightArithmetic
                | Op::ShiftLeftLogical
                | Op::BitwiseOr
                | Op::BitwiseXor
                | Op::BitwiseAnd
                | Op::VectorShuffle
                | Op::CompositeExtract
                | Op::CompositeInsert
                | Op::LogicalOr
                | Op::LogicalAnd
                | Op::LogicalNot
                | Op::LogicalEqual
                | Op::LogicalNotEqual
                | Op::Select
                | Op::IEqual
                | Op::INotEqual
                | Op::ULessThan
                | Op::SLessThan
                | Op::UGreaterThan
                | Op::SGreaterThan
                | Op::ULessThanEqual
                | Op::SLessThanEqual
                | Op::UGreaterThanEqual
                | Op::SGreaterThanEqual
                | Op::QuantizeToF16
                | Op::ConvertFToS
                | Op::ConvertSToF
                | Op::ConvertFToU
                | Op::ConvertUToF
                | Op::ConvertPtrToU
                | Op::ConvertUToPtr
                | Op::GenericCastToPtr
                | Op::PtrCastToGeneric
                | Op::Bitcast
                | Op::FNegate
                | Op::FAdd
                | Op::FSub
                | Op::FMul
                | Op::FDiv
                | Op::FRem
                | Op::FMod
                | Op::AccessChain
                | Op::InBoundsAccessChain
                | Op::PtrAccessChain
                | Op::InBoundsPtrAccessChain
        )
    )
}

/// A copy of the module with every `OpSpecConstantOp` replaced by an
/// `OpUndef` of the same type and id; `None` when it has none. The module
/// has passed [`scan`].
pub(crate) fn without_spec_constant_ops(words: &[u32]) -> Option<Vec<u32>> {
    const OP_UNDEF: u32 = 1;
    let mut out = words[..5.min(words.len())].to_vec();
    let mut changed = false;
    let mut i = 5;
    while i < words.len() {
        let count = ((words[i] >> 16) as usize).max(1);
        let end = (i + count).min(words.len());
        if words[i] & 0xffff == OP_SPEC_CONSTANT_OP && count >= 3 {
            out.extend_from_slice(&[3 << 16 | OP_UNDEF, words[i + 1], words[i + 2]]);
            changed = true;
        } else {
            out.extend_from_slice(&words[i..end]);
        }
        i = end;
    }
    changed.then_some(out)
}

/// The default value of each specialization constant, by its `SpecId`:
/// `OpSpecConstantTrue`/`False`/`OpSpecConstant` decorated with `SpecId`,
/// whose type is a bool, a 32- or 64-bit integer or float. The module has
/// passed [`scan`], so every instruction's length is in range.
pub(crate) fn spec_defaults(
    words: &[u32],
) -> std::collections::HashMap<u32, super::types::SpecValue> {
    use super::types::SpecValue;
    use std::collections::HashMap;
    const OP_DECORATE: u32 = 71;
    const DECORATION_SPEC_ID: u32 = 1;
    // type id → (kind: 0 bool, 1 int, 2 float; width; signed)
    let mut types: HashMap<u32, (u8, u32, bool)> = HashMap::new();
    let mut spec_ids: HashMap<u32, u32> = HashMap::new();
    // result id → (type id, value words)
    let mut constants: HashMap<u32, (u32, Vec<u32>)> = HashMap::new();
    let mut i = 5;
    while i < words.len() {
        let count = ((words[i] >> 16) as usize).max(1);
        let op = words[i] & 0xffff;
        let args = &words[(i + 1).min(words.len())..(i + count).min(words.len())];
        match (op, args) {
            (OP_DECORATE, [target, DECORATION_SPEC_ID, id, ..]) => {
                spec_ids.insert(*target, *id);
            }
            (20, [result, ..]) => {
                types.insert(*result, (0, 32, false));
            }
            (21, [result, width, signed, ..]) => {
                types.insert(*result, (1, *width, *signed != 0));
            }
            (22, [result, width, ..]) => {
                types.insert(*result, (2, *width, true));
            }
            (48, [ty, result, ..]) => {
                constants.insert(*result, (*ty, vec![1]));
            }
            (49, [ty, result, ..]) => {
                constants.insert(*result, (*ty, vec![0]));
            }
            (50, [ty, result, value @ ..]) => {
                constants.insert(*result, (*ty, value.to_vec()));
            }
            _ => {}
        }
        i += count;
    }
    let mut out = HashMap::new();
    for (result, spec_id) in spec_ids {
        let Some((ty, value)) = constants.get(&result) else {
            continue;
        };
        let low = value.first().copied().unwrap_or(0);
        let wide = low as u64 | (value.get(1).copied().unwrap_or(0) as u64) << 32;
        let v = match types.get(ty) {
            Some((0, _, _)) => SpecValue::Bool(low != 0),
            Some((1, 32, true)) => SpecValue::I32(low as i32),
            Some((1, 32, false)) => SpecValue::U32(low),
            Some((1, 64, true)) => SpecValue::I64(wide as i64),
            Some((1, 64, false)) => SpecValue::U64(wide),
            Some((2, 32, _)) => SpecValue::F32(f32::from_bits(low)),
            Some((2, 64, _)) => SpecValue::F64(f64::from_bits(wide)),
            _ => continue,
        };
        out.insert(spec_id, v);
    }
    out
}

/// Refuses access chains that lead back to themselves. Each chain is walked
/// at most once: ids already known to reach a variable end a walk early.
fn check_access_chains(chains: &std::collections::HashMap<u32, u32>) -> Result<(), ScanError> {
    let mut reaches_base = std::collections::HashSet::new();
    for &start in chains.keys() {
        let mut seen = std::collections::HashSet::new();
        let mut id = start;
        while let Some(&base) = chains.get(&id) {
            if reaches_base.contains(&id) {
                break;
            }
            if !seen.insert(id) {
                return Err(ScanError::Instruction {
                    word: 0,
                    reason: format!(
                        "OpAccessChain %{start} is based, through access chains, on itself (%{id})"
                    ),
                });
            }
            id = base;
        }
        reaches_base.extend(seen);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_access_chains_in_a_cycle() {
        let mut w = header();
        w.extend([(2 << 16) | 15, 0]); // an OpEntryPoint (shape only)
        w.extend([(4 << 16) | 65, 1, 10, 11]); // %10 = chain of %11
        w.extend([(4 << 16) | 65, 1, 11, 12]); // %11 = chain of %12
        w.extend([(4 << 16) | 65, 1, 12, 13]); // %12 = chain of %13 (a variable)
        assert!(scan(&w).is_ok());
        w.extend([(4 << 16) | 65, 1, 13, 10]); // %13 = chain of %10: a cycle
        let e = scan(&w).unwrap_err();
        assert!(
            e.to_string()
                .contains("based, through access chains, on itself"),
            "{e}"
        );
    }

    fn header() -> Vec<u32> {
        vec![MAGIC, 0x0001_0300, 0, 10, 0]
    }

    #[test]
    fn rejects_short_foreign_and_future_modules() {
        assert!(scan(&[MAGIC])
            .unwrap_err()
            .to_string()
            .contains("five-word header"));
        let mut w = header();
        w[0] = 0x1234_5678;
        assert!(scan(&w)
            .unwrap_err()
            .to_string()
            .contains("not a SPIR-V module"));
        let mut w = header();
        w[1] = 0x0001_0700;
        assert!(scan(&w).unwrap_err().to_string().contains("1.0 to 1.6"));
        let mut w = header();
        w[3] = u32::MAX;
        assert!(scan(&w).unwrap_err().to_string().contains("id bound"));
    }

    #[test]
    fn rejects_zero_length_and_overlong_instructions() {
        let mut w = header();
        w.push(0);
        assert!(scan(&w)
            .unwrap_err()
            .to_string()
            .contains("word count of 0"));
        let mut w = header();
        w.push((100 << 16) | 15);
        assert!(scan(&w).unwrap_err().to_string().contains("truncated"));
    }

    #[test]
    fn rejects_unknown_opcodes() {
        let mut w = header();
        w.push((1 << 16) | 4470);
        assert!(scan(&w).unwrap_err().to_string().contains("opcode 4470"));
    }

    #[test]
    fn needs_an_entry_point() {
        let mut w = header();
        w.push(1 << 16); // OpNop
        assert!(scan(&w).unwrap_err().to_string().contains("OpEntryPoint"));
        let mut w = header();
        w.extend([(4 << 16) | 15, 0, 1, 0x6e69_616d]);
        assert_eq!(scan(&w), Ok((1, 3)));
    }

    #[test]
    fn bytes_in_either_order() {
        let w = header();
        let le: Vec<u8> = w.iter().flat_map(|x| x.to_le_bytes()).collect();
        let be: Vec<u8> = w.iter().flat_map(|x| x.to_be_bytes()).collect();
        assert_eq!(words_from_bytes(&le).unwrap(), w);
        assert_eq!(words_from_bytes(&be).unwrap(), w);
        assert!(words_from_bytes(&le[..7])
            .unwrap_err()
            .to_string()
            .contains("whole number"));
    }
}
