//! Reflection on 348 real modules (glslang output of Sascha Willems' Vulkan
//! examples, ../shared/corpus): every one reflects without a panic, and for
//! every vertex shader the inputs agree with `spirv-cross --reflect`, an
//! independent reflector.

use std::path::{Path, PathBuf};
use std::process::Command;

use lanterna::reflect::reflect_bytes;
use lanterna::Stage;

fn corpus_dir() -> PathBuf {
    std::env::var_os("LANTERNA_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/corpus/spirv-sascha-willems")
        })
}

fn modules() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "spv") {
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    walk(&corpus_dir(), &mut out);
    out.sort();
    out
}

#[test]
fn every_corpus_module_reflects() {
    let modules = modules();
    assert_eq!(modules.len(), 348, "the corpus holds 348 modules");
    let mut failures = Vec::new();
    let mut refused = Vec::new();
    for path in &modules {
        let bytes = std::fs::read(path).unwrap();
        match reflect_bytes(&bytes, &path.display().to_string()) {
            Ok(r) => assert!(!r.is_empty()),
            // Two modules use SPV_EXT_descriptor_heap's untyped pointers
            // (opcodes past SPIR-V 1.6 that spirq 1.3 and Debian's spirv-dis
            // do not know): they are refused with an error naming the
            // opcode, where spirq alone would panic.
            Err(e)
                if e.to_string().contains("descriptorheapuntyped")
                    && e.to_string().contains("opcode") =>
            {
                refused.push(e.to_string())
            }
            Err(e) => failures.push(e.to_string()),
        }
    }
    assert!(
        failures.is_empty(),
        "{} failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
    assert!(refused.len() <= 2, "{refused:?}");
    eprintln!(
        "{} reflected, {} refused: {refused:?}",
        modules.len() - refused.len(),
        refused.len()
    );
}

/// (location, GLSL type) of each input, as spirv-cross reports them; `None`
/// when spirv-cross itself fails on the module.
fn spirv_cross_inputs(path: &Path) -> Option<Vec<(u32, String)>> {
    let out = Command::new("spirv-cross")
        .arg(path)
        .arg("--reflect")
        .output()
        .expect("spirv-cross runs (ci/setup installs it)");
    if !out.status.success() {
        return None;
    }
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).ok()?;
    let mut inputs: Vec<(u32, String)> = json["inputs"]
        .as_array()
        .map(|a| a.as_slice())
        .unwrap_or_default()
        .iter()
        .map(|i| {
            let mut ty = i["type"].as_str().unwrap_or("?").to_string();
            for n in i["array"]
                .as_array()
                .map(|a| a.as_slice())
                .unwrap_or_default()
            {
                ty.push_str(&format!("[{}]", n));
            }
            (i["location"].as_u64().unwrap_or(u64::MAX) as u32, ty)
        })
        .collect();
    inputs.sort();
    Some(inputs)
}

#[test]
fn vertex_inputs_agree_with_spirv_cross() {
    let mut compared = 0;
    let mut skipped = Vec::new();
    let mut disagreements = Vec::new();
    for path in modules()
        .iter()
        .filter(|p| p.to_string_lossy().ends_with(".vert.spv"))
    {
        let bytes = std::fs::read(path).unwrap();
        let Ok(reflection) = reflect_bytes(&bytes, &path.display().to_string()) else {
            // The refused module of the test above; spirv-cross fails on it too.
            skipped.push(path.display().to_string());
            continue;
        };
        let ours = reflection
            .iter()
            .find(|r| r.stage == Stage::Vertex)
            .expect("a vertex entry point");
        let mut mine: Vec<(u32, String)> = ours
            .inputs
            .iter()
            .map(|i| (i.location, i.ty.glsl_name()))
            .collect();
        mine.sort();
        match spirv_cross_inputs(path) {
            None => skipped.push(path.display().to_string()),
            Some(theirs) => {
                compared += 1;
                if mine != theirs {
                    disagreements.push(format!(
                        "{}:\n  ours   {mine:?}\n  theirs {theirs:?}",
                        path.display()
                    ));
                }
            }
        }
    }
    assert!(disagreements.is_empty(), "{}", disagreements.join("\n"));
    // spirv-cross 2021.01 (Debian 12) throws on one module; every other
    // vertex shader is compared.
    assert!(skipped.len() <= 1, "spirv-cross failed on {skipped:?}");
    assert!(compared >= 140, "only {compared} compared");
    eprintln!("{compared} vertex shaders agree with spirv-cross; skipped {skipped:?}");
}

/// (set, binding, type, count) of each descriptor and the ids of the
/// specialization constants, as spirv-cross reports them.
#[allow(clippy::type_complexity)]
fn spirv_cross_resources(path: &Path) -> Option<(Vec<(u32, u32, String, u32)>, Vec<u32>)> {
    let out = Command::new("spirv-cross")
        .arg(path)
        .arg("--reflect")
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).ok()?;
    let mut descriptors = Vec::new();
    let kinds = [
        ("ubos", "uniform_buffer"),
        ("ssbos", "storage_buffer"),
        ("textures", "combined_image_sampler"),
        ("separate_images", "sampled_image"),
        ("separate_samplers", "sampler"),
        ("images", "storage_image"),
        ("subpass_inputs", "input_attachment"),
        ("acceleration_structures", "acceleration_structure"),
    ];
    for (key, kind) in kinds {
        for r in json[key]
            .as_array()
            .map(|a| a.as_slice())
            .unwrap_or_default()
        {
            let ty = r["type"].as_str().unwrap_or("");
            let kind = match (kind, ty.contains("Buffer")) {
                ("combined_image_sampler" | "sampled_image", true) => "uniform_texel_buffer",
                ("storage_image", true) => "storage_texel_buffer",
                (k, _) => k,
            };
            let count = r["array"]
                .as_array()
                .and_then(|a| a.first())
                .and_then(|n| n.as_u64())
                .unwrap_or(1) as u32;
            descriptors.push((
                r["set"].as_u64().unwrap_or(0) as u32,
                r["binding"].as_u64().unwrap_or(0) as u32,
                kind.to_string(),
                count,
            ));
        }
    }
    descriptors.sort();
    let mut specs: Vec<u32> = json["specialization_constants"]
        .as_array()
        .map(|a| a.as_slice())
        .unwrap_or_default()
        .iter()
        .filter_map(|s| s["id"].as_u64().map(|i| i as u32))
        .collect();
    specs.sort();
    Some((descriptors, specs))
}

#[test]
fn descriptors_and_spec_constants_agree_with_spirv_cross() {
    let mut compared = 0;
    let mut disagreements = Vec::new();
    for path in modules() {
        let bytes = std::fs::read(&path).unwrap();
        let Ok(reflection) = reflect_bytes(&bytes, &path.display().to_string()) else {
            continue; // the two refused modules
        };
        let Some((theirs, their_specs)) = spirv_cross_resources(&path) else {
            continue;
        };
        compared += 1;
        let r = &reflection[0];
        let mut ours: Vec<(u32, u32, String, u32)> = r
            .descriptors
            .iter()
            .map(|d| (d.set, d.binding, d.kind.name().to_string(), d.count))
            .collect();
        ours.sort();
        let our_specs: Vec<u32> = r.spec_constants.iter().map(|s| s.id).collect();
        if ours != theirs || our_specs != their_specs {
            disagreements.push(format!(
                "{}:\n  ours   {ours:?} {our_specs:?}\n  theirs {theirs:?} {their_specs:?}",
                path.display()
            ));
        }
    }
    assert!(
        disagreements.is_empty(),
        "{} disagree:\n{}",
        disagreements.len(),
        disagreements.join("\n")
    );
    assert!(compared >= 340, "only {compared} compared");
    eprintln!(
        "{compared} modules agree with spirv-cross on descriptors and specialization constants"
    );
}

#[test]
fn workgroup_sizes_agree_with_spirv_cross() {
    let mut compared = 0;
    let mut disagreements = Vec::new();
    for path in modules() {
        let bytes = std::fs::read(&path).unwrap();
        let Ok(reflection) = reflect_bytes(&bytes, &path.display().to_string()) else {
            continue;
        };
        let r = &reflection[0];
        if r.stage != lanterna::Stage::Compute {
            assert_eq!(r.workgroup_size, None, "{}", path.display());
            continue;
        }
        let out = Command::new("spirv-cross")
            .arg(&path)
            .arg("--reflect")
            .output()
            .unwrap();
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let ep = &json["entryPoints"][0];
        let size: Vec<u64> = ep["workgroup_size"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|v| v.as_u64())
            .collect();
        let is_spec: Vec<bool> = ep["workgroup_size_is_spec_constant_id"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|v| v.as_bool())
            .collect();
        let w = r
            .workgroup_size
            .expect("a compute shader has a workgroup size");
        // spirv-cross gives the constant_id where a component is one.
        let ours: Vec<u64> = (0..3)
            .map(|k| match (is_spec[k], w.spec_ids[k]) {
                (true, Some(id)) => id as u64,
                _ => w.size[k] as u64,
            })
            .collect();
        compared += 1;
        if ours != size {
            disagreements.push(format!(
                "{}: ours {ours:?}, theirs {size:?}",
                path.display()
            ));
        }
    }
    assert!(disagreements.is_empty(), "{}", disagreements.join("\n"));
    assert!(compared >= 10, "only {compared} compute shaders compared");
    eprintln!("{compared} compute shaders' workgroup sizes agree with spirv-cross");
}
