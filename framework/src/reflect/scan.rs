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
pub(crate) type ScanError = String;

/// Words of a module given as bytes (a `.spv` file), in host order. Accepts
/// both byte orders, as the SPIR-V specification asks.
pub(crate) fn words_from_bytes(bytes: &[u8]) -> Result<Vec<u32>, ScanError> {
    if !bytes.len().is_multiple_of(4) {
        return Err(format!(
            "{} bytes is not a whole number of 32-bit words",
            bytes.len()
        ));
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
        return Err(format!(
            "{} words: a module has a five-word header at least",
            words.len()
        ));
    }
    if words[0] != MAGIC {
        return Err(format!(
            "first word {:#010x} is not the SPIR-V magic number 0x07230203 (not a SPIR-V module)",
            words[0]
        ));
    }
    let version = words[1];
    let (major, minor) = ((version >> 16) & 0xff, (version >> 8) & 0xff);
    if version & 0xff00_00ff != 0 || major != 1 || minor > 6 {
        return Err(format!(
            "version word {version:#010x}: only SPIR-V 1.0 to 1.6 are supported"
        ));
    }
    let bound = words[3];
    if bound == 0 || bound > MAX_ID_BOUND {
        return Err(format!("id bound {bound} is outside 1..={MAX_ID_BOUND}"));
    }
    if words[4] != 0 {
        return Err(format!("reserved header word is {} (must be 0)", words[4]));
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
            return Err(format!("instruction at word {i} has a word count of 0"));
        }
        if i + count > words.len() {
            return Err(format!(
                "instruction at word {i} (opcode {opcode}) claims {count} words, \
                 but the module ends after {} (truncated?)",
                words.len() - i
            ));
        }
        if spirq::spirv::Op::from_u32(opcode).is_none() {
            return Err(format!(
                "instruction at word {i} has opcode {opcode}, which the reflector does not \
                 know (an extension newer than SPIR-V 1.6 and spirq 1.3)"
            ));
        }
        if opcode == 15 {
            entry_points += 1;
        }
        if opcode == OP_ACCESS_CHAIN && count >= 4 {
            chains.insert(words[i + 2], words[i + 3]);
        }
        i += count;
    }
    if entry_points == 0 {
        return Err("the module has no OpEntryPoint".to_string());
    }
    check_access_chains(&chains)?;
    Ok((major as u8, minor as u8))
}

const OP_ACCESS_CHAIN: u32 = 65;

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
                return Err(format!(
                    "OpAccessChain %{start} is based, through access chains, on itself (%{id})"
                ));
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
        assert!(e.contains("based, through access chains, on itself"), "{e}");
    }

    fn header() -> Vec<u32> {
        vec![MAGIC, 0x0001_0300, 0, 10, 0]
    }

    #[test]
    fn rejects_short_foreign_and_future_modules() {
        assert!(scan(&[MAGIC]).unwrap_err().contains("five-word header"));
        let mut w = header();
        w[0] = 0x1234_5678;
        assert!(scan(&w).unwrap_err().contains("not a SPIR-V module"));
        let mut w = header();
        w[1] = 0x0001_0700;
        assert!(scan(&w).unwrap_err().contains("1.0 to 1.6"));
        let mut w = header();
        w[3] = u32::MAX;
        assert!(scan(&w).unwrap_err().contains("id bound"));
    }

    #[test]
    fn rejects_zero_length_and_overlong_instructions() {
        let mut w = header();
        w.push(0);
        assert!(scan(&w).unwrap_err().contains("word count of 0"));
        let mut w = header();
        w.push((100 << 16) | 15);
        assert!(scan(&w).unwrap_err().contains("truncated"));
    }

    #[test]
    fn rejects_unknown_opcodes() {
        let mut w = header();
        w.push((1 << 16) | 4470);
        assert!(scan(&w).unwrap_err().contains("opcode 4470"));
    }

    #[test]
    fn needs_an_entry_point() {
        let mut w = header();
        w.push(1 << 16); // OpNop
        assert!(scan(&w).unwrap_err().contains("OpEntryPoint"));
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
            .contains("whole number"));
    }
}
