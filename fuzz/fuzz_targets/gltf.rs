//! glTF: any bytes (JSON or GLB) load into a model or are refused.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = lanterna_scene::gltf_model::load_bytes(std::path::Path::new("fuzz.gltf"), data);
});
