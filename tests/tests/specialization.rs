//! Specialization constants on modules glslc built (`layout(constant_id =
//! N)`, which naga cannot write) and on the outside corpus: defaults from
//! reflection, values by name and by id in graphics pipelines, declared
//! draws and compute pipelines, the cache key, and every error.

use lanterna::graph::{Draw, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::pipeline::{SpecValue, Specialization, SpecializeError};
use lanterna::reflect::reflect_entry;
use lanterna::Mesh;
use lanterna::{
    vk, ComputePipeline, Error, GraphicsPipeline, GraphicsPipelineDesc, RenderTarget, ShaderModule,
    Topology, COLOR_FORMAT, DEPTH_FORMAT,
};
use lanterna_tests::compute::{run_on_buffer, words};
use lanterna_tests::glslc::glslc;
use lanterna_tests::{assert_pixels, save_for_inspection, with_context, Tolerance};

pub(crate) const FULLSCREEN: &str = "#version 450
layout(constant_id = 4) const float DEPTH = 0.0;
void main() {
    vec2 p = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);
    gl_Position = vec4(p * 2.0 - 1.0, DEPTH, 1.0);
}";

/// The colour is made from four constants of four types.
pub(crate) const COLOR: &str = "#version 450
layout(constant_id = 0) const uint MODE = 0u;
layout(constant_id = 1) const float RED = 0.25;
layout(constant_id = 2) const bool GREEN = false;
layout(constant_id = 7) const int BLUE_STEPS = 1;
layout(location = 0) out vec4 color;
void main() {
    float blue = float(BLUE_STEPS) * 0.125;
    if (MODE == 1u) {
        color = vec4(1.0 - RED, GREEN ? 1.0 : 0.0, blue, 1.0);
    } else {
        color = vec4(RED, GREEN ? 1.0 : 0.0, blue, 1.0);
    }
}";

fn corpus(path: &str) -> Vec<u32> {
    let file = format!(
        "{}/../../shared/corpus/spirv-sascha-willems/{path}",
        env!("CARGO_MANIFEST_DIR")
    );
    let bytes = std::fs::read(&file).unwrap_or_else(|e| panic!("{file}: {e}"));
    lanterna::reflect::words_from_bytes(&bytes, path).unwrap()
}

fn unorm(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

#[test]
fn reflection_gives_names_ids_types_and_defaults() {
    let r = reflect_entry(&glslc(COLOR, "frag"), "color.frag").unwrap();
    let got: Vec<_> = r
        .spec_constants
        .iter()
        .map(|c| (c.id, c.name.clone().unwrap(), c.ty.glsl_name(), c.default))
        .collect();
    assert_eq!(
        got,
        vec![
            (0, "MODE".into(), "uint".into(), Some(SpecValue::U32(0))),
            (1, "RED".into(), "float".into(), Some(SpecValue::F32(0.25))),
            (
                2,
                "GREEN".into(),
                "bool".into(),
                Some(SpecValue::Bool(false))
            ),
            (
                7,
                "BLUE_STEPS".into(),
                "int".into(),
                Some(SpecValue::I32(1))
            ),
        ]
    );
    // Modules of an outside project, compiled by glslang.
    let brdf = reflect_entry(&corpus("pbribl/genbrdflut.frag.spv"), "genbrdflut").unwrap();
    assert_eq!(brdf.spec_constants[0].name.as_deref(), Some("NUM_SAMPLES"));
    assert_eq!(brdf.spec_constants[0].default, Some(SpecValue::U32(1024)));
    let uber = reflect_entry(&corpus("specializationconstants/uber.frag.spv"), "uber").unwrap();
    let defaults: Vec<_> = uber.spec_constants.iter().map(|c| c.default).collect();
    assert_eq!(
        defaults,
        vec![Some(SpecValue::I32(0)), Some(SpecValue::F32(0.0))]
    );
}

pub(crate) fn draw_fullscreen(
    ctx: &lanterna::Context,
    vs: &ShaderModule,
    fs: &ShaderModule,
    spec: Specialization,
) -> lanterna::Result<image::RgbaImage> {
    let mut desc = GraphicsPipelineDesc::new("color", vs, fs)
        .color(COLOR_FORMAT)
        .depth(DEPTH_FORMAT);
    desc.specialization = spec;
    let pipeline = GraphicsPipeline::new(ctx, &desc)?;
    let mut target = RenderTarget::new(ctx, 16, 16)?;
    target.render(ctx, [0.0, 0.0, 0.0, 1.0], |r| {
        r.bind_pipeline(&pipeline)?;
        r.draw(3, 1)
    })?;
    target.read_color(ctx)
}

#[test]
fn graphics_pipelines_take_values_by_name_and_by_id() {
    let (defaults, named, by_id) = with_context(|ctx| {
        let vs = ShaderModule::new(ctx, "fullscreen.vert", &glslc(FULLSCREEN, "vert"))?;
        let fs = ShaderModule::new(ctx, "color.frag", &glslc(COLOR, "frag"))?;
        let defaults = draw_fullscreen(ctx, &vs, &fs, Specialization::new())?;
        let named = draw_fullscreen(
            ctx,
            &vs,
            &fs,
            Specialization::new()
                .set("MODE", 1u32)
                .set("RED", 0.125f32)
                .set("GREEN", true)
                .set("BLUE_STEPS", 6i32)
                // a vertex-stage constant, in the same set of values
                .set("DEPTH", 0.5f32),
        )?;
        let by_id = draw_fullscreen(
            ctx,
            &vs,
            &fs,
            Specialization::new().set(1u32, 0.75f32).set(7u32, 3i32),
        )?;
        // The vertex stage's constant moves the triangle behind the far
        // plane: clipped, nothing drawn.
        let clipped = draw_fullscreen(ctx, &vs, &fs, Specialization::new().set("DEPTH", 1.5f32))?;
        assert_pixels(&clipped, |_, _| Some([0, 0, 0, 255]), Tolerance::EXACT);
        Ok((defaults, named, by_id))
    });
    save_for_inspection("specialization-named", &named);
    let all = |c: [u8; 4]| move |_, _| Some(c);
    assert_pixels(
        &defaults,
        all([unorm(0.25), 0, unorm(0.125), 255]),
        Tolerance::EXACT,
    );
    assert_pixels(
        &named,
        all([unorm(0.875), 255, unorm(0.75), 255]),
        Tolerance::EXACT,
    );
    assert_pixels(
        &by_id,
        all([unorm(0.75), 0, unorm(0.375), 255]),
        Tolerance::EXACT,
    );
}

#[test]
fn every_mistake_is_a_typed_error_naming_what_to_do() {
    let errors = with_context(|ctx| {
        let vs = ShaderModule::new(ctx, "fullscreen.vert", &glslc(FULLSCREEN, "vert"))?;
        let fs = ShaderModule::new(ctx, "color.frag", &glslc(COLOR, "frag"))?;
        let attempt = |spec: Specialization| match draw_fullscreen(ctx, &vs, &fs, spec) {
            Err(Error::Specialize(e)) => Ok(*e),
            Err(other) => Err(other),
            Ok(_) => panic!("a wrong specialization built a pipeline"),
        };
        Ok(vec![
            attempt(Specialization::new().set("MDOE", 1u32))?,
            attempt(Specialization::new().set("RED", 1u32))?,
            attempt(Specialization::new().set(3u32, 1u32))?,
            attempt(Specialization::new().set("GREEN", 1.0f64))?,
        ])
    });
    match &errors[0] {
        SpecializeError::UnknownName {
            pipeline,
            name,
            known,
        } => {
            assert_eq!((pipeline.as_str(), name.as_str()), ("color", "MDOE"));
            assert_eq!(known.len(), 5, "{known:?}");
        }
        other => panic!("{other:?}"),
    }
    let text = errors[0].to_string();
    assert!(
        text.contains("MODE (id 0, uint)") && text.contains("DEPTH (id 4, float)"),
        "{text}"
    );
    assert!(
        matches!(&errors[1], SpecializeError::WrongType { shader, expected, given, .. }
            if shader == "color.frag" && expected == "float" && given == "uint"),
        "{:?}",
        errors[1]
    );
    assert!(
        errors[1].to_string().contains("pass a float"),
        "{}",
        errors[1]
    );
    assert!(matches!(
        errors[2],
        SpecializeError::UnknownId { id: 3, .. }
    ));
    assert!(
        matches!(&errors[3], SpecializeError::WrongType { expected, given, .. }
            if expected == "bool" && given == "double")
    );
    // A shader without constants refuses any value.
    let e = with_context(|ctx| {
        let vs = ShaderModule::new(ctx, "triangle.vert", lanterna_shaders::TRIANGLE_VERT)?;
        let fs = ShaderModule::new(ctx, "triangle.frag", lanterna_shaders::TRIANGLE_FRAG)?;
        let desc = GraphicsPipelineDesc::new("triangle", &vs, &fs)
            .color(COLOR_FORMAT)
            .specialize("LIGHT_COUNT", 1u32);
        Ok(GraphicsPipeline::new(ctx, &desc).map(|_| ()))
    });
    let e = e.unwrap_err();
    assert!(e.to_string().ends_with("they declare none"), "{e}");
}

#[test]
fn declared_draws_specialize_and_the_values_are_part_of_the_cache_key() {
    let (image, misses, hits) = with_context(|ctx| {
        let vs = ShaderModule::new(ctx, "fullscreen.vert", &glslc(FULLSCREEN, "vert"))?;
        let fs = ShaderModule::new(ctx, "color.frag", &glslc(COLOR, "frag"))?;
        let mesh = Mesh::procedural(3, Topology::TRIANGLE_LIST);
        let mut runner = GraphRunner::new(ctx)?;
        let mut last = None;
        for _ in 0..2 {
            let mut g = RenderGraph::new();
            let left = g.image("left", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8));
            let right = g.image("right", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8));
            g.add_pass("left")
                .write_color(left, LoadOp::Clear([0.0; 4]))
                .draw(Draw::new(&vs, &fs, &mesh).specialize("RED", 0.5f32));
            g.add_pass("right")
                .write_color(right, LoadOp::Clear([0.0; 4]))
                .draw(Draw::new(&vs, &fs, &mesh).specialize(1u32, 1.0f32));
            g.output(left, Output::Readback);
            g.output(right, Output::Readback);
            let out = runner.run(g)?;
            last = Some((out.rgba8(left)?, out.rgba8(right)?));
        }
        let cache = runner.pipeline_cache();
        Ok((last.unwrap(), cache.misses(), cache.hits()))
    });
    // Two values, two pipelines, built together before the first frame;
    // each draw of both frames finds its own.
    assert_eq!((misses, hits), (2, 4));
    assert_pixels(&image.0, |_, _| Some([128, 0, 32, 255]), Tolerance::EXACT);
    assert_pixels(&image.1, |_, _| Some([255, 0, 32, 255]), Tolerance::EXACT);
}

#[test]
fn compute_pipelines_of_the_corpus_take_values() {
    // Sascha Willems' headless compute example: values[i] = fibonacci(values[i])
    // for i < BUFFER_ELEMENTS (a constant, 32 by default).
    let (defaults, eight) = with_context(|ctx| {
        let cs = ShaderModule::new(
            ctx,
            "headless.comp",
            &corpus("computeheadless/headless.comp.spv"),
        )?;
        let run = |spec: Specialization| -> lanterna::Result<Vec<u32>> {
            let pipeline = ComputePipeline::specialized(ctx, "fibonacci", &cs, &spec)?;
            let input: Vec<u8> = (0..32u32).flat_map(|v| v.to_ne_bytes()).collect();
            Ok(words(&run_on_buffer(ctx, &pipeline, &input, 32)?))
        };
        Ok((
            run(Specialization::new())?,
            run(Specialization::new().set("BUFFER_ELEMENTS", 8u32))?,
        ))
    });
    let fib = |n: u32| -> u32 {
        // The example's own definition (fib(2) = 1, then 2, 3, 5, ...).
        if n <= 1 {
            return n;
        }
        let (mut curr, mut prev) = (1u32, 1u32);
        for _ in 2..n {
            let t = curr;
            curr = curr.wrapping_add(prev);
            prev = t;
        }
        curr
    };
    let expect_all: Vec<u32> = (0..32).map(fib).collect();
    assert_eq!(defaults, expect_all);
    let expect_eight: Vec<u32> = (0..32).map(|i| if i < 8 { fib(i) } else { i }).collect();
    assert_eq!(eight, expect_eight);
}
