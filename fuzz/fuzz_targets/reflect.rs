//! SPIR-V reflection: any bytes, as little-endian words, reflect or are
//! refused; never a panic, a hang or an unbounded allocation.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let words: Vec<u32> = data
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    let _ = lanterna::reflect::reflect(&words, "fuzz.spv");
});
