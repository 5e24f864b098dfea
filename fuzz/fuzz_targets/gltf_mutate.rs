//! glTF, mutated where the validators look: the valid model of
//! scene/tests/gltf_mutation.rs has its JSON numbers and indices and its
//! buffer's bytes changed as the fuzz input says, then loads into a model
//! or is refused in one line; never a panic, a hang or an unbounded
//! allocation.
#![no_main]
use libfuzzer_sys::fuzz_target;

#[path = "../../scene/tests/gltf_mutation.rs"]
#[allow(dead_code)]
mod gltf_mutation;

fuzz_target!(|data: &[u8]| {
    let text = gltf_mutation::mutated(data);
    match lanterna_scene::gltf_model::load_bytes(std::path::Path::new("fuzz.gltf"), text.as_bytes()) {
        Ok(model) => assert!(model.positions().all(|p| p.is_finite())),
        Err(e) => assert_eq!(e.to_string().lines().count(), 1, "{e}"),
    }
});
