//! Property test: the valid model of gltf_mutation.rs, mutated at random
//! (numbers to negative, huge, out-of-range and past-f32 values, buffer
//! floats to NaN and infinity, nodes into cycles and second parents),
//! loads into a model whose every vertex is finite, or is refused in one
//! line naming the file; never a panic. The unmutated seed loads (so the
//! mutations start from a valid file), and a NaN in its positions is
//! always refused.

use std::path::Path;

use lanterna_scene::gltf_model::{load_bytes, load_with, LoadOptions};
use proptest::prelude::*;

use crate::gltf_mutation::mutated;

/// `Ok` for a model whose every vertex is finite, `Err` with the one line
/// naming the file; anything else fails the test.
fn outcome(text: &str) -> Result<(), String> {
    match load_bytes(Path::new("mutated.gltf"), text.as_bytes()) {
        Ok(model) => {
            assert!(
                model.positions().all(|p| p.is_finite()),
                "a non-finite vertex"
            );
            Ok(())
        }
        Err(e) => {
            let line = e.to_string();
            assert_eq!(line.lines().count(), 1, "{line}");
            assert!(line.contains("mutated.gltf"), "{line}");
            Err(line)
        }
    }
}

#[test]
fn the_seed_loads() {
    let text = mutated(&[]);
    let dir = std::env::temp_dir().join(format!("lanterna-gltf-props-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("seed.gltf");
    std::fs::write(&path, &text).unwrap();
    let model = load_with(
        &path,
        LoadOptions {
            time: Some(0.5),
            ..LoadOptions::default()
        },
    )
    .unwrap();
    assert_eq!(model.primitives.len(), 1);
    assert_eq!(model.cameras.len(), 1);
    // The sparse value moved vertex 2 to z = 0.5.
    assert!(model.positions().any(|p| (p.z - 0.5).abs() < 1e-6));
    // Operation 2 writes NaN (selector 0) into the buffer's first float:
    // position 0's x, always refused.
    assert!(outcome(&mutated(&[2, 0, 0]))
        .unwrap_err()
        .contains("POSITION"));
    // cargo fuzz's find: two huge but finite numbers whose product
    // overflowed, loaded as a model of NaN vertices (now the huge vertex is
    // refused first, by the magnitude rule of issue 34).
    let e = outcome(&mutated(&[0x69, 0x0f, 0x06, 0x6e, 0x6d, 0x02])).unwrap_err();
    assert!(
        e.contains("where projection overflows") || e.contains("within ±1e15"),
        "{e}"
    );
}

proptest! {
    // A fixed seed, so ci/test is reproducible; LANTERNA_PROPTEST_CASES
    // and a random seed (LANTERNA_PROPTEST_RANDOM=1) explore further.
    #![proptest_config(ProptestConfig {
        cases: std::env::var("LANTERNA_PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(512),
        rng_seed: if std::env::var("LANTERNA_PROPTEST_RANDOM").as_deref() == Ok("1") {
            proptest::test_runner::RngSeed::Random
        } else {
            proptest::test_runner::RngSeed::Fixed(19)
        },
        ..ProptestConfig::default()
    })]
    #[test]
    fn mutated_models_load_plausibly_or_are_refused(ops in proptest::collection::vec(any::<u8>(), 0..48)) {
        let _ = outcome(&mutated(&ops));
    }
}
