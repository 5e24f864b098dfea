//! The embedded shaders are valid Vulkan 1.3 SPIR-V, keep their names, and
//! run-time compilation reports errors with the file and line.

use std::process::Command;

use lanterna_shaders::{compile_glsl, CompilePhase, ShaderStage, ALL};

fn spirv_val(words: &[u32], name: &str) {
    let dir = std::env::temp_dir().join(format!("lanterna-spirv-val-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.spv"));
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    std::fs::write(&path, bytes).unwrap();
    let out = Command::new("spirv-val")
        .args(["--target-env", "vulkan1.3"])
        .arg(&path)
        .output()
        .expect("spirv-val runs (ci/setup installs spirv-tools)");
    assert!(
        out.status.success(),
        "spirv-val rejects {name}:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn every_embedded_module_passes_spirv_val() {
    assert!(ALL.len() >= 2, "the triangle's two shaders at least");
    for shader in ALL {
        assert_eq!(shader.words[0], 0x0723_0203, "{}", shader.file);
        assert_eq!(
            shader.words[1], 0x0001_0300,
            "{} is SPIR-V 1.3",
            shader.file
        );
        spirv_val(shader.words, shader.file);
    }
}

#[test]
fn a_broken_module_fails_spirv_val() {
    // The check above can fail: a truncated module is rejected.
    let words = &ALL[0].words[..ALL[0].words.len() / 2];
    let result = std::panic::catch_unwind(|| spirv_val(words, "truncated"));
    assert!(result.is_err());
}

/// The string literal words of an `OpName` for `name` (opcode 5).
fn has_op_name(words: &[u32], name: &str) -> bool {
    let mut i = 5;
    while i < words.len() {
        let count = (words[i] >> 16) as usize;
        let opcode = words[i] & 0xffff;
        if count == 0 {
            return false;
        }
        if opcode == 5 && i + count <= words.len() {
            let bytes: Vec<u8> = words[i + 2..i + count]
                .iter()
                .flat_map(|w| w.to_le_bytes())
                .collect();
            let text = bytes.split(|&b| b == 0).next().unwrap_or_default();
            if text == name.as_bytes() {
                return true;
            }
        }
        i += count;
    }
    false
}

#[test]
fn modules_keep_their_variable_names_for_reflection() {
    let vert = ALL.iter().find(|s| s.file == "triangle.vert").unwrap();
    assert!(has_op_name(vert.words, "inPosition"));
    assert!(has_op_name(vert.words, "inColor"));
    assert!(!has_op_name(vert.words, "noSuchName"));
}

#[test]
fn compile_errors_name_the_file_and_line() {
    let source = "#version 450\nlayout(location = 0) out vec4 c;\nvoid main() {\n    c = vec4(undefined_thing);\n}\n";
    let err = compile_glsl(source, ShaderStage::Fragment, "shaders/glsl/broken.frag").unwrap_err();
    assert_eq!(err.line, Some(4), "{err}");
    assert_eq!(err.phase, CompilePhase::Parse);
    let text = err.to_string();
    assert!(text.starts_with("shaders/glsl/broken.frag:4:"), "{text}");
    assert!(text.contains("undefined_thing"), "{text}");
}

#[test]
fn what_naga_rejects_is_an_error_not_a_panic() {
    let cases = [
        ("combined sampler", "#version 450\nlayout(set=0,binding=0) uniform sampler2D t;\nlayout(location=0) out vec4 c;\nvoid main() { c = texture(t, vec2(0.0)); }\n", ShaderStage::Fragment),
        ("mat4 input", "#version 450\nlayout(location=0) in mat4 m;\nvoid main() { gl_Position = m[0]; }\n", ShaderStage::Vertex),
        ("include", "#version 450\n#include \"common.glsl\"\nvoid main() {}\n", ShaderStage::Vertex),
        ("gl_VertexID", "#version 450\nvoid main() { gl_Position = vec4(float(gl_VertexID)); }\n", ShaderStage::Vertex),
        ("empty", "", ShaderStage::Vertex),
    ];
    for (what, source, stage) in cases {
        let err = compile_glsl(source, stage, what).unwrap_err();
        assert!(err.to_string().starts_with(what), "{what}: {err}");
    }
}

#[test]
fn gl_vertex_index_compiles_as_uint() {
    let source = "#version 450\nvoid main() { uint i = gl_VertexIndex; gl_Position = vec4(float(i), 0.0, 0.0, 1.0); }\n";
    let words = compile_glsl(source, ShaderStage::Vertex, "index.vert").unwrap();
    spirv_val(&words, "index_vert");
}

/// `.spv` files and bytes: a real module from the outside corpus loads by
/// path; bytes of a compiled module load in either byte order; a FIFO or a
/// device is refused with its path, odd bytes with the module's name.
#[test]
fn shader_modules_come_from_spv_bytes_and_files_and_hostile_paths_are_refused() {
    let corpus = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/corpus/spirv-sascha-willems");
    let file = walk(&corpus)
        .into_iter()
        .find(|p| p.extension().is_some_and(|x| x == "spv"))
        .expect("a .spv file in the corpus");
    lanterna_tests::with_context(|ctx| {
        let module = lanterna::ShaderModule::from_spv_file(ctx, &file)?;
        assert_eq!(module.name(), file.display().to_string());
        let le: Vec<u8> = lanterna_shaders::TRIANGLE_FRAG
            .iter()
            .flat_map(|w| w.to_le_bytes())
            .collect();
        let be: Vec<u8> = lanterna_shaders::TRIANGLE_FRAG
            .iter()
            .flat_map(|w| w.to_be_bytes())
            .collect();
        for bytes in [&le, &be] {
            let m = lanterna::ShaderModule::from_spv(ctx, "triangle.frag.spv", bytes)?;
            assert_eq!(m.reflection().stage, lanterna::Stage::Fragment);
        }
        let odd =
            lanterna::ShaderModule::from_spv(ctx, "odd.spv", &le[..le.len() - 1]).unwrap_err();
        assert!(
            matches!(odd, lanterna::Error::Reflect(_)) && odd.to_string().contains("odd.spv"),
            "{odd}"
        );
        let dev = lanterna::ShaderModule::from_spv_file(ctx, "/dev/zero").unwrap_err();
        assert!(
            matches!(dev, lanterna::Error::File(_)) && dev.to_string().contains("/dev/zero"),
            "{dev}"
        );
        Ok(())
    });
}

fn walk(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out.sort();
    out
}
