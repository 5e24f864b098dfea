//! Every pipeline error a shader pair can make, returned validation-clean:
//! inputs no stage provides, type mismatches naming both types, pipelines
//! for other attachments refused at bind, fragment outputs that do not fit
//! the attachments, and one binding of two types across stages.

use lanterna::vk;
use lanterna::InterfaceError;
use lanterna::{GraphicsPipeline, GraphicsPipelineDesc, RenderTarget, COLOR_FORMAT};
use lanterna_shaders::ShaderStage;
use lanterna_tests::with_context;

use crate::pipelines::{module, SOLID_FS};

fn pipeline_error(vs: &str, fs: &str, formats: &[vk::Format]) -> InterfaceError {
    with_context(|ctx| {
        let vs = module(ctx, "a.vert", ShaderStage::Vertex, vs)?;
        let fs = module(ctx, "b.frag", ShaderStage::Fragment, fs)?;
        let mut desc = GraphicsPipelineDesc::new("broken", &vs, &fs);
        desc.color_formats = formats.to_vec();
        let e = GraphicsPipeline::new(ctx, &desc).unwrap_err();
        Ok(e.interface_error()
            .unwrap_or_else(|| panic!("not an interface error: {e}"))
            .clone())
    })
}

const VS_UV: &str = "layout(location = 0) in vec2 p;\nlayout(location = 0) out vec2 uv;\nvoid main() { gl_Position = vec4(p, 0.0, 1.0); uv = p; }";

#[test]
fn a_fragment_input_no_vertex_output_provides() {
    let err = pipeline_error(VS_UV, "layout(location = 1) in vec3 normal;\nlayout(location = 0) out vec4 c;\nvoid main() { c = vec4(normal, 1.0); }", &[COLOR_FORMAT]);
    assert_eq!(
        err,
        InterfaceError::MissingInput {
            pipeline: "broken".into(),
            location: 1,
            input: "'normal' (vec3)".into(),
            fragment: "b.frag".into(),
            vertex: "a.vert".into(),
            written: vec![0],
        }
    );
    let err = err.to_string();
    assert!(err.contains("Location[1] 'normal' (vec3) of the fragment shader 'b.frag' is not provided by the previous stage outputs"), "{err}");
}

#[test]
fn a_type_mismatch_at_a_location_names_both_types() {
    let err = pipeline_error(VS_UV, "layout(location = 0) in vec3 color;\nlayout(location = 0) out vec4 c;\nvoid main() { c = vec4(color, 1.0); }", &[COLOR_FORMAT]);
    assert!(
        matches!(&err, InterfaceError::TypeMismatch { location: 0, written_type, read_type, .. }
            if written_type == "vec2" && read_type == "vec3"),
        "{err:?}"
    );
    let err = err.to_string();
    assert!(err.contains("Location[0]: the vertex shader 'a.vert' writes vec2 'uv' (vec2) but the fragment shader 'b.frag' reads vec3 'color' (vec3)"), "{err}");
}

#[test]
fn a_pipeline_for_other_attachments_is_refused_at_bind() {
    with_context(|ctx| {
        let vs = module(ctx, "p2.vert", ShaderStage::Vertex, "layout(location = 0) in vec2 inPosition;\nvoid main() { gl_Position = vec4(inPosition, 0.0, 1.0); }")?;
        let fs = module(ctx, "solid.frag", ShaderStage::Fragment, SOLID_FS)?;
        // No depth format, but RenderTarget renders with depth.
        let p = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("no-depth", &vs, &fs).color(COLOR_FORMAT),
        )?;
        let mut target = RenderTarget::new(ctx, 8, 8)?;
        let err = target
            .render(ctx, [0.0; 4], |r| r.bind_pipeline(&p))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("pipeline 'no-depth'") && err.contains("depth None"),
            "{err}"
        );
        Ok(())
    });
}

#[test]
fn unused_vertex_outputs_are_fine() {
    with_context(|ctx| {
        let vs = module(ctx, "a.vert", ShaderStage::Vertex, VS_UV)?;
        let fs = module(ctx, "b.frag", ShaderStage::Fragment, SOLID_FS)?;
        GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("ok", &vs, &fs).color(COLOR_FORMAT),
        )?;
        Ok(())
    });
}

#[test]
fn fragment_outputs_must_fit_the_attachments() {
    let two = "layout(location = 0) out vec4 a;\nlayout(location = 1) out vec4 b;\nvoid main() { a = vec4(1.0); b = vec4(1.0); }";
    let err = pipeline_error(VS_UV, two, &[COLOR_FORMAT]);
    assert!(
        matches!(
            err,
            InterfaceError::NoAttachment {
                location: 1,
                attachments: 1,
                ..
            }
        ),
        "{err:?}"
    );
    let err = pipeline_error(VS_UV, SOLID_FS, &[vk::Format::R32_UINT]);
    assert!(
        matches!(
            err,
            InterfaceError::AttachmentKind {
                format: vk::Format::R32_UINT,
                holds: "unsigned integers",
                ..
            }
        ),
        "{err:?}"
    );
    assert!(
        err.to_string()
            .contains("color attachment 0 is R32_UINT, which holds unsigned integers"),
        "{err}"
    );
}

#[test]
fn one_binding_with_two_types_names_both_stages() {
    let vs = "layout(location = 0) in vec2 p;\nlayout(set = 0, binding = 0) uniform UBO { mat4 m; } ubo;\nvoid main() { gl_Position = ubo.m * vec4(p, 0.0, 1.0); }";
    let fs = "layout(set = 0, binding = 0) buffer Data { vec4 c; } data;\nlayout(location = 0) out vec4 c;\nvoid main() { c = data.c; }";
    let err = pipeline_error(vs, fs, &[COLOR_FORMAT]);
    assert!(
        matches!(&err, InterfaceError::BindingConflict { set: 0, binding: 0, first, second, first_stage: lanterna::Stage::Vertex, .. }
            if first == "uniform_buffer [1]" && second == "storage_buffer [1]"),
        "{err:?}"
    );
    let err = err.to_string();
    assert!(err.contains("set 0 binding 0 is a uniform_buffer [1] in the vertex shader 'a.vert' but a storage_buffer [1] in the fragment shader 'b.frag'"), "{err}");
}

#[test]
fn stages_sharing_a_binding_are_merged_and_found_by_name() {
    with_context(|ctx| {
        let vs = module(ctx, "a.vert", ShaderStage::Vertex, "layout(location = 0) in vec2 p;\nlayout(set = 0, binding = 0) uniform Scene { mat4 m; vec4 tint; } scene;\nvoid main() { gl_Position = scene.m * vec4(p, 0.0, 1.0); }")?;
        let fs = module(ctx, "b.frag", ShaderStage::Fragment, "layout(set = 0, binding = 0) uniform Scene { mat4 m; vec4 tint; } scene;\nlayout(set = 1, binding = 2) uniform texture2D albedo;\nlayout(set = 1, binding = 3) uniform sampler linear;\nlayout(location = 0) out vec4 c;\nvoid main() { c = scene.tint * texture(sampler2D(albedo, linear), vec2(0.5)); }")?;
        let p = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("merged", &vs, &fs).color(COLOR_FORMAT),
        )?;
        let r = p.resources();
        assert_eq!(r.sets.len(), 2);
        let (set, scene) = r.find("scene").expect("the uniform block by name");
        assert_eq!((set, scene.binding, scene.block_size), (0, 0, Some(80)));
        assert_eq!(
            scene.stages,
            vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT
        );
        let (set, albedo) = r.find("albedo").expect("the texture by name");
        assert_eq!(
            (set, albedo.binding, albedo.kind.to_vk()),
            (1, 2, vk::DescriptorType::SAMPLED_IMAGE)
        );
        assert_eq!(r.find("linear").map(|(s, b)| (s, b.binding)), Some((1, 3)));
        Ok(())
    });
}

/// A Location no device has (valid SPIR-V: glslang writes up to 4095; the
/// device's limits are far lower) is refused naming the variable, the
/// location and the limit (issue 34: Location 0xFFFFFFFF was accepted).
#[test]
fn a_location_past_the_devices_limits() {
    let far_input =
        "layout(location = 4000) in vec2 p;\nvoid main() { gl_Position = vec4(p, 0.0, 1.0); }";
    match pipeline_error(far_input, SOLID_FS, &[COLOR_FORMAT]) {
        InterfaceError::LocationPastLimit {
            what,
            location,
            limit_name,
            ..
        } => {
            assert_eq!((what, location), ("vertex input", 4000));
            assert_eq!(limit_name, "maxVertexInputAttributes");
        }
        other => panic!("{other}"),
    }
}
