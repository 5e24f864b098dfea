//! Radiance .hdr environments: any bytes decode into an environment of
//! finite, clamped radiance or are refused; never a panic, a hang or an
//! allocation past the side limit.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(env) = lanterna_passes::ibl::Environment::decode(data, std::path::Path::new("fuzz.hdr")) {
        assert!(env.texels.iter().all(|t| t.is_finite() && t.min_element() >= 0.0));
    }
});
