//! Specialization constants on Lanterna's own GLSL path (naga, which cannot
//! write `OpSpecConstant`): `ShaderModule::from_glsl` keeps naga's module
//! and writes words for each pipeline's values. The same shaders compiled
//! by glslc (which keeps the constants in the SPIR-V) are the reference:
//! reflection must agree, and every picture must be byte-identical.

use lanterna::graph::{Draw, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::pipeline::{Specialization, SpecializeError};
use lanterna::reflect::reflect_entry;
use lanterna::Mesh;
use lanterna::{vk, ComputePipeline, Error, ShaderModule, Stage, Topology};
use lanterna_tests::compute::{run_on_buffer, words};
use lanterna_tests::glslc::glslc;
use lanterna_tests::{assert_pixels, save_for_inspection, with_context, Tolerance};

use crate::specialization::{draw_fullscreen, COLOR, FULLSCREEN};

/// Both compilers' modules of the two shaders.
fn modules(ctx: &lanterna::Context) -> lanterna::Result<[ShaderModule; 4]> {
    Ok([
        ShaderModule::from_glsl(ctx, FULLSCREEN, Stage::Vertex, "fullscreen.vert")?,
        ShaderModule::from_glsl(ctx, COLOR, Stage::Fragment, "color.frag")?,
        ShaderModule::new(ctx, "fullscreen.vert", &glslc(FULLSCREEN, "vert"))?,
        ShaderModule::new(ctx, "color.frag", &glslc(COLOR, "frag"))?,
    ])
}

#[test]
fn reflection_of_a_naga_module_lists_the_constants_glslc_keeps() {
    with_context(|ctx| {
        let [vs, fs, ..] = modules(ctx)?;
        let reference = reflect_entry(&glslc(COLOR, "frag"), "color.frag").unwrap();
        assert_eq!(fs.reflection().spec_constants, reference.spec_constants);
        let reference = reflect_entry(&glslc(FULLSCREEN, "vert"), "fullscreen.vert").unwrap();
        assert_eq!(vs.reflection().spec_constants, reference.spec_constants);
        Ok(())
    });
}

#[test]
fn values_by_name_and_by_id_give_glslcs_pictures() {
    let specs = [
        Specialization::new(),
        Specialization::new()
            .set("MODE", 1u32)
            .set("RED", 0.125f32)
            .set("GREEN", true)
            .set("BLUE_STEPS", 6i32)
            .set("DEPTH", 0.5f32),
        Specialization::new().set(1u32, 0.75f32).set(7u32, 3i32),
        // Behind the far plane: clipped, nothing drawn.
        Specialization::new().set("DEPTH", 1.5f32),
    ];
    let (naga, reference, variants) = with_context(|ctx| {
        let [vs, fs, vs_ref, fs_ref] = modules(ctx)?;
        let mut naga = Vec::new();
        let mut reference = Vec::new();
        for spec in &specs {
            naga.push(draw_fullscreen(ctx, &vs, &fs, spec.clone())?);
            reference.push(draw_fullscreen(ctx, &vs_ref, &fs_ref, spec.clone())?);
        }
        // The same values again reuse the words written the first time.
        draw_fullscreen(ctx, &vs, &fs, specs[1].clone())?;
        Ok((naga, reference, (vs.variant_count(), fs.variant_count())))
    });
    save_for_inspection("specialization-glsl-named", &naga[1]);
    for (i, (a, b)) in naga.iter().zip(&reference).enumerate() {
        assert_eq!(a.as_raw(), b.as_raw(), "specialization {i}");
    }
    let unorm = |v: f32| (v * 255.0).round() as u8;
    assert_pixels(
        &naga[1],
        |_, _| Some([unorm(0.875), 255, unorm(0.75), 255]),
        Tolerance::EXACT,
    );
    assert_pixels(&naga[3], |_, _| Some([0, 0, 0, 255]), Tolerance::EXACT);
    // Vertex: DEPTH 0.5 and 1.5 (specs 0 and 2 set none of its constants).
    // Fragment: specs 1 and 2, and the vertex-only ones share the defaults.
    assert_eq!(variants, (2, 2));
}

#[test]
fn mistakes_are_the_same_typed_errors_as_for_glslc_modules() {
    let errors = with_context(|ctx| {
        let [vs, fs, ..] = modules(ctx)?;
        let attempt = |spec: Specialization| match draw_fullscreen(ctx, &vs, &fs, spec) {
            Err(Error::Specialize(e)) => Ok(*e),
            Err(other) => Err(other),
            Ok(_) => panic!("a wrong specialization built a pipeline"),
        };
        Ok(vec![
            attempt(Specialization::new().set("MDOE", 1u32))?,
            attempt(Specialization::new().set("RED", 1u32))?,
            attempt(Specialization::new().set(3u32, 1u32))?,
        ])
    });
    assert!(
        matches!(&errors[0], SpecializeError::UnknownName { name, known, .. }
            if name == "MDOE" && known.len() == 5),
        "{:?}",
        errors[0]
    );
    assert!(
        matches!(&errors[1], SpecializeError::WrongType { shader, expected, given, .. }
            if shader == "color.frag" && expected == "float" && given == "uint"),
        "{:?}",
        errors[1]
    );
    assert!(matches!(
        errors[2],
        SpecializeError::UnknownId { id: 3, .. }
    ));
    // NaN and infinity: naga writes no word for them, so the pipeline is
    // refused with the file named (glslc's modules pass the bits on).
    let refused = with_context(|ctx| {
        let [vs, fs, ..] = modules(ctx)?;
        let mut out = Vec::new();
        for v in [f32::NAN, f32::INFINITY] {
            let spec = Specialization::new().set("RED", v);
            out.push(
                draw_fullscreen(ctx, &vs, &fs, spec)
                    .map(|_| ())
                    .unwrap_err(),
            );
        }
        Ok(out)
    });
    for e in refused {
        assert!(matches!(e, Error::Compile(_)), "{e}");
        assert!(e.to_string().contains("color.frag"), "{e}");
    }
}

#[test]
fn declared_draws_and_compute_pipelines_specialize_glsl_modules() {
    const SCALE: &str = "#version 450
layout(local_size_x = 32) in;
layout(constant_id = 0) const uint COUNT = 32u;
layout(constant_id = 1) const float SCALE = 1.0;
layout(set = 0, binding = 0) buffer Values { float values[]; };
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i < COUNT) { values[i] = float(i) * SCALE; }
}";
    let (left, right, misses, computed) = with_context(|ctx| {
        let [vs, fs, ..] = modules(ctx)?;
        let mesh = Mesh::procedural(3, Topology::TRIANGLE_LIST);
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let info = ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8);
        let left = g.image("left", info);
        let right = g.image("right", info);
        g.add_pass("left")
            .write_color(left, LoadOp::Clear([0.0; 4]))
            .draw(Draw::new(&vs, &fs, &mesh).specialize("RED", 0.5f32));
        g.add_pass("right")
            .write_color(right, LoadOp::Clear([0.0; 4]))
            .draw(Draw::new(&vs, &fs, &mesh).specialize(1u32, 1.0f32));
        g.output(left, Output::Readback);
        g.output(right, Output::Readback);
        let out = runner.run(g)?;
        let images = (out.rgba8(left)?, out.rgba8(right)?);
        let misses = runner.pipeline_cache().misses();

        let cs = ShaderModule::from_glsl(ctx, SCALE, Stage::Compute, "scale.comp")?;
        let pipeline = ComputePipeline::specialized(
            ctx,
            "scale",
            &cs,
            &Specialization::new()
                .set("COUNT", 8u32)
                .set("SCALE", 2.5f32),
        )?;
        let computed: Vec<f32> = words(&run_on_buffer(ctx, &pipeline, &[0u8; 32 * 4], 1)?);
        Ok((images.0, images.1, misses, computed))
    });
    assert_eq!(misses, 2);
    assert_pixels(&left, |_, _| Some([128, 0, 32, 255]), Tolerance::EXACT);
    assert_pixels(&right, |_, _| Some([255, 0, 32, 255]), Tolerance::EXACT);
    let expect: Vec<f32> = (0..32)
        .map(|i| if i < 8 { i as f32 * 2.5 } else { 0.0 })
        .collect();
    assert_eq!(computed, expect);
}

#[test]
fn a_plain_compile_of_a_shader_with_constants_says_what_to_use() {
    let e = lanterna::glsl::compile(
        COLOR,
        lanterna::glsl::ShaderStage::Fragment,
        "color.frag",
        &Default::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("GlslModule"), "{e}");
}
