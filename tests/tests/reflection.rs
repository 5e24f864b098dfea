//! Reflection details: block members and offsets, push constants,
//! specialization constants, components, built-ins. (Mutated modules are
//! in fuzz_cases.rs.)

use std::path::Path;

use lanterna::reflect::{reflect_bytes, reflect_entry, DescriptorKind, ShaderType};
use lanterna::Stage;
use lanterna_shaders::{compile_glsl, ShaderStage};

#[test]
fn blocks_push_constants_outputs_and_builtins() {
    let source = "#version 450
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec2 inUV;
layout(location = 0) out vec2 uv;
layout(location = 1) out flat uint id;
layout(set = 0, binding = 0) uniform Camera { mat4 view; mat4 proj; vec3 eye; float time; } camera;
layout(set = 2, binding = 5) buffer Lights { vec4 positions[]; } lights;
layout(push_constant) uniform Push { mat4 model; uint index; } pc;
void main() {
    gl_Position = camera.proj * camera.view * pc.model * vec4(inPosition, 1.0) + lights.positions[0];
    uv = inUV;
    id = pc.index + gl_VertexIndex;
}";
    let words = compile_glsl(source, ShaderStage::Vertex, "details.vert").unwrap();
    let r = reflect_entry(&words, "details.vert").unwrap();
    assert_eq!(
        (r.stage, r.entry_point.as_str(), r.module.as_str()),
        (Stage::Vertex, "main", "details.vert")
    );
    // gl_VertexIndex and gl_Position are built-ins, not interface variables.
    let inputs: Vec<_> = r
        .inputs
        .iter()
        .map(|v| (v.location, v.name.clone().unwrap(), v.ty.glsl_name()))
        .collect();
    assert_eq!(
        inputs,
        vec![
            (0, "inPosition".into(), "vec3".into()),
            (1, "inUV".into(), "vec2".into())
        ]
    );
    let outputs: Vec<_> = r
        .outputs
        .iter()
        .map(|v| (v.location, v.ty.glsl_name()))
        .collect();
    assert_eq!(outputs, vec![(0, "vec2".into()), (1, "uint".into())]);

    let camera = r.descriptor("camera").expect("camera by name");
    assert_eq!(
        (camera.set, camera.binding, camera.kind, camera.count),
        (0, 0, DescriptorKind::UniformBuffer, 1)
    );
    assert_eq!(camera.block_size, Some(144));
    let members: Vec<_> = camera
        .members
        .iter()
        .map(|m| (m.name.clone().unwrap(), m.offset.unwrap(), m.ty.glsl_name()))
        .collect();
    assert_eq!(
        members,
        vec![
            ("view".into(), 0, "mat4".into()),
            ("proj".into(), 64, "mat4".into()),
            ("eye".into(), 128, "vec3".into()),
            ("time".into(), 140, "float".into()),
        ]
    );
    let lights = r.descriptor("lights").expect("lights by name");
    assert_eq!(
        (lights.set, lights.binding, lights.kind),
        (2, 5, DescriptorKind::StorageBuffer)
    );
    assert!(
        matches!(&lights.members[0].ty, ShaderType::Array { count: None, .. }),
        "{:?}",
        lights.members
    );

    assert_eq!(r.push_constants.len(), 1);
    let pc = &r.push_constants[0];
    assert_eq!((pc.offset, pc.size), (0, 68));
    assert_eq!(pc.members[1].name.as_deref(), Some("index"));
}

fn corpus(rel: &str) -> Vec<u8> {
    let root = std::env::var_os("LANTERNA_CORPUS")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/corpus/spirv-sascha-willems")
        });
    std::fs::read(root.join(rel)).unwrap()
}

#[test]
fn specialization_constants_from_glslang() {
    let r = reflect_bytes(
        &corpus("computeheadless/headless.comp.spv"),
        "headless.comp",
    )
    .unwrap();
    assert_eq!(r[0].stage, Stage::Compute);
    let spec: Vec<_> = r[0]
        .spec_constants
        .iter()
        .map(|s| (s.id, s.name.clone().unwrap(), s.ty.glsl_name()))
        .collect();
    assert_eq!(spec, vec![(0, "BUFFER_ELEMENTS".into(), "uint".into())]);
    let frag = reflect_bytes(&corpus("bloom/gaussblur.frag.spv"), "gaussblur.frag").unwrap();
    assert_eq!(frag[0].spec_constants[0].ty.glsl_name(), "int");
    assert_eq!(
        frag[0].descriptor("samplerColor").map(|d| d.kind),
        Some(DescriptorKind::CombinedImageSampler)
    );
}

/// An anonymous GLSL block (`uniform Tint { ... };`, no instance name) is
/// known by its block name on both compilers: glslang names the block
/// struct, naga wraps the named struct in an unnamed one.
#[test]
fn an_anonymous_block_is_known_by_its_block_name_on_both_compilers() {
    let source = "#version 450
layout(set = 0, binding = 0) uniform Tint { vec4 rgba; };
layout(push_constant) uniform Push { float scale; };
layout(location = 0) out vec4 color;
void main() { color = rgba * scale; }";
    let naga = lanterna::glsl::compile(
        source,
        lanterna::glsl::ShaderStage::Fragment,
        "anon.frag",
        &Default::default(),
    )
    .unwrap();
    let glslc = lanterna_tests::glslc::glslc(source, "frag");
    for (who, words) in [("naga", naga), ("glslc", glslc)] {
        let r = lanterna::reflect::reflect_entry(&words, "anon.frag").unwrap();
        assert_eq!(
            r.descriptor("Tint").map(|d| (d.set, d.binding)),
            Some((0, 0)),
            "{who}: {:?}",
            r.descriptors
        );
        assert_eq!(
            r.push_constants[0].name.as_deref(),
            Some("Push"),
            "{who}: {:?}",
            r.push_constants
        );
    }
}
