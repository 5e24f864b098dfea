//! A module cut at an instruction boundary passes the structural scan (every
//! instruction it still has is whole) but not the id check: every cut of
//! every corpus module, and of glslc- and naga-built modules, is refused
//! with a typed error before any reflector or driver sees it, as spirv-val
//! refuses them.

use std::path::PathBuf;
use std::process::Command;

use lanterna::reflect::{reflect, words_from_bytes};
use lanterna::ReflectError;

fn corpus_modules() -> Vec<PathBuf> {
    let root = std::env::var_os("LANTERNA_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("../../shared/corpus/spirv-sascha-willems")
        });
    let mut out = Vec::new();
    let mut dirs = vec![root];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "spv") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// Where each instruction of a well-formed module starts.
fn boundaries(words: &[u32]) -> Vec<usize> {
    let mut starts = Vec::new();
    let mut i = 5;
    while i < words.len() {
        starts.push(i);
        i += (words[i] >> 16) as usize;
    }
    starts
}

/// Every cut of `words` at an instruction boundary is refused by
/// reflection; returns how many cuts, and the kinds of error seen.
fn check_every_cut(words: &[u32], name: &str) -> (usize, Vec<&'static str>) {
    let mut kinds = Vec::new();
    let cuts = boundaries(words);
    for &cut in &cuts {
        let e = match reflect(&words[..cut], name) {
            Ok(r) => panic!(
                "{name} cut at word {cut} of {} reflects as if whole ({} entry points)",
                words.len(),
                r.len()
            ),
            Err(e) => e,
        };
        let kind = match e.reflect_error() {
            Some(ReflectError::NoEntryPoint { .. }) => "no entry point",
            Some(ReflectError::UndefinedId { .. }) => "undefined id",
            Some(ReflectError::UnendedFunction { .. }) => "unended function",
            Some(ReflectError::EntryPointNotFunction { .. }) => "entry point not a function",
            other => panic!("{name} cut at word {cut}: unexpected {other:?}: {e}"),
        };
        assert!(e.to_string().contains(name), "{e}");
        if !kinds.contains(&kind) {
            kinds.push(kind);
        }
    }
    (cuts.len(), kinds)
}

#[test]
fn every_cut_of_every_corpus_module_is_refused() {
    let mut modules = 0;
    let mut cuts = 0;
    let mut kinds = Vec::new();
    for path in corpus_modules() {
        let bytes = std::fs::read(&path).unwrap();
        let name = path.display().to_string();
        let words = words_from_bytes(&bytes, &name).unwrap();
        if reflect(&words, &name).is_err() {
            continue; // the two modules refused whole (see reflect_corpus)
        }
        let (n, k) = check_every_cut(&words, &name);
        modules += 1;
        cuts += n;
        for k in k {
            if !kinds.contains(&k) {
                kinds.push(k);
            }
        }
    }
    assert!(modules >= 340, "only {modules} modules");
    kinds.sort();
    assert_eq!(
        kinds,
        ["no entry point", "undefined id", "unended function"],
        "the errors cuts give"
    );
    eprintln!("{cuts} cuts of {modules} corpus modules, all refused");
}

const GLSLC_VS: &str = "#version 450
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
layout(location = 0) out vec3 world_normal;
layout(location = 1) out vec2 out_uv;
layout(set = 0, binding = 0) uniform Camera { mat4 view_proj; mat4 model; } camera;
vec3 transform(vec3 n) { return mat3(camera.model) * n; }
void main() {
    world_normal = transform(normal);
    out_uv = uv;
    gl_Position = camera.view_proj * camera.model * vec4(position, 1.0);
}";

#[test]
fn every_cut_of_a_glslc_and_a_naga_module_is_refused_as_spirv_val_refuses_it() {
    let glslc = lanterna_tests::glslc::glslc(GLSLC_VS, "vert");
    let (n, _) = check_every_cut(&glslc, "lit.vert");
    assert!(n > 50, "{n} instructions");
    // spirv-val (spirv-tools, installed by ci/setup) agrees on every cut.
    let dir = std::env::temp_dir().join(format!("lanterna-cuts-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for &cut in &boundaries(&glslc) {
        let path = dir.join(format!("cut-{cut}.spv"));
        let bytes: Vec<u8> = glslc[..cut].iter().flat_map(|w| w.to_le_bytes()).collect();
        std::fs::write(&path, bytes).unwrap();
        let out = Command::new("spirv-val")
            .arg("--target-env")
            .arg("vulkan1.3")
            .arg(&path)
            .output()
            .expect("spirv-val (apt-get install spirv-tools, in ci/setup)");
        assert!(
            !out.status.success(),
            "spirv-val accepts the cut at word {cut}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
    // The whole module passes both.
    assert!(reflect(&glslc, "lit.vert").is_ok());
    for (words, name) in [
        (lanterna_shaders::TRIANGLE_VERT, "triangle.vert"),
        (lanterna_shaders::TRIANGLE_FRAG, "triangle.frag"),
    ] {
        let (n, _) = check_every_cut(words, name);
        assert!(n > 10, "{name}: {n}");
    }
}
