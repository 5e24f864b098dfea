//! Every plan the samples' scene files and the glTF viewer make (the
//! scene renderer: forward, PBR, skybox, MSAA, transmission's two steps
//! and mip chain, tone mapping), captured as the runner compiles them:
//! each proves, every mutant the reference finds wrong is flagged, and
//! placement stays near its lower bound.

use std::path::PathBuf;

use lanterna_scene::gltf_model::load;
use lanterna_scene::view::{render, Orbit, View};
use lanterna_tests::mutation::{check_plan, Tally};
use serde_json::json;

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn every_plan_the_scene_files_and_the_viewer_make_proves_and_flags_every_wrong_mutant() {
    let ctx = lanterna::Context::with_desc(
        lanterna::ContextDesc::default().validation(lanterna::Validation::Off),
    )
    .unwrap();
    lanterna::testing::capture_plans();
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(workspace().join("samples/scenes"))
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    scenes.sort();
    for path in &scenes {
        let scene =
            lanterna_scene::load_sized(path, Some(96), Some(64)).unwrap_or_else(|e| panic!("{e}"));
        lanterna_scene::render(&ctx, &scene).unwrap_or_else(|e| panic!("{e}"));
    }
    for name in [
        "AlphaBlendModeTest",
        "MeshPrimitiveModes",
        "MetalRoughSpheresNoTextures",
        "TextureSettingsTest",
    ] {
        let model = load(&crate::conformance::model_path(name)).unwrap_or_else(|e| panic!("{e}"));
        let orbit = Orbit {
            azimuth: 0.0,
            elevation: 0.0,
            distance: None,
        };
        let view = View::framing_from(&model, 96, 64, orbit);
        render(&ctx, &model, &view, (96, 64)).unwrap_or_else(|e| panic!("{e}"));
    }
    // Transmission: what is behind, mipmapped, then the glass over it.
    let glass = json!({
        "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.9, 0.9, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.4},
        "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0}}
    });
    let mut d = crate::gltf_features::quad_doc(0.0, glass);
    d["extensionsUsed"] = json!(["KHR_materials_transmission"]);
    let model = load(&crate::gltf_features::write("plans-transmission.gltf", &d))
        .unwrap_or_else(|e| panic!("{e}"));
    render(&ctx, &model, &crate::support::view(), (64, 64)).unwrap_or_else(|e| panic!("{e}"));
    let plans = lanterna::testing::captured_plans();
    drop(ctx);
    let mut tally = Tally::default();
    let mut passes = 0;
    for (desc, plan) in &plans {
        check_plan(desc, plan, &mut tally);
        passes = passes.max(plan.order.len());
        let m = &plan.memory;
        assert!(
            m.aliased_bytes * 100 <= m.peak_live * 105,
            "{} aliased against peak {}",
            m.aliased_bytes,
            m.peak_live
        );
    }
    eprintln!("verifier on the plans of 6 scene files and 5 glTF views (largest {passes} passes): {tally:?}");
    assert!(tally.plans >= 11, "{tally:?}");
    assert!(
        passes >= 8,
        "the transmission plan has its mip chain: {passes} passes"
    );
}
