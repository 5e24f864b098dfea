//! GLSL in the framework: `ShaderModule::from_glsl` and friends, `#include`
//! along a search path, errors as `lanterna::Error::Compile` naming the file
//! (the included one, where the error is there) with line and column, and
//! the build-script helper on a directory of shaders.

use std::path::PathBuf;

use lanterna::glsl::{build::Shaders, CompilePhase, GlslOptions};
use lanterna::graph::{Draw, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::Mesh;
use lanterna::{vk, Error, ShaderModule, Stage};
use lanterna_tests::with_context;

/// A fresh directory with `files` (path, text) written in it.
fn tree(tag: &str, files: &[(&str, &str)]) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lanterna-glsl-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    for (path, text) in files {
        let p = d.join(path);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    d
}

const FULLSCREEN_VS: &str = include_str!("../../shaders/glsl/fullscreen.vert");

#[test]
fn from_glsl_with_includes_draws_what_the_included_function_says() {
    let d = tree(
        "draw",
        &[
            ("include/colors.glsl", "#include \"more/base.glsl\"\nvec4 tint() { return vec4(base(), 1.0); }\n"),
            ("include/more/base.glsl", "vec3 base() { return vec3(0.25, 0.5, 1.0); }\n"),
            (
                "shaders/paint.frag",
                "#version 450\n#include <colors.glsl>\nlayout(location = 0) out vec4 c;\nvoid main() { c = tint(); }\n",
            ),
        ],
    );
    let options = GlslOptions::default().include_dir(d.join("include"));
    let image = with_context(|ctx| {
        let vs = ShaderModule::from_glsl(ctx, FULLSCREEN_VS, Stage::Vertex, "fullscreen.vert")?;
        let fs = ShaderModule::from_glsl_file(ctx, &d.join("shaders/paint.frag"), &options)?;
        assert_eq!(fs.stage(), Stage::Fragment);
        let mesh = Mesh::procedural(3, lanterna::Topology::TRIANGLE_LIST);
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let out = g.image("out", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8));
        g.add_pass("paint")
            .write_color(out, LoadOp::DontCare)
            .draw(Draw::new(&vs, &fs, &mesh));
        g.output(out, Output::Readback);
        runner.run(g)?.rgba8(out)
    });
    for p in image.pixels() {
        assert_eq!(p.0, [64, 128, 255, 255]);
    }
}

#[test]
fn a_compile_error_is_a_lanterna_error_naming_the_included_file_and_line() {
    let d = tree(
        "error",
        &[
            ("inc/helpers.glsl", "// helpers\nfloat half_of(float x) {\n    return x * undefined_thing;\n}\n"),
            ("main.frag", "#version 450\n#include \"inc/helpers.glsl\"\nlayout(location = 0) out vec4 c;\nvoid main() { c = vec4(half_of(1.0)); }\n"),
        ],
    );
    let err = with_context(|ctx| {
        Ok(
            ShaderModule::from_glsl_file(ctx, &d.join("main.frag"), &GlslOptions::default())
                .unwrap_err(),
        )
    });
    let Error::Compile(e) = &err else {
        panic!("expected Error::Compile, got {err:?}");
    };
    assert!(e.name.ends_with("inc/helpers.glsl"), "{e}");
    assert_eq!(e.line, Some(3), "{e}");
    assert!(e.column.is_some(), "{e}");
    assert_eq!(e.phase, CompilePhase::Parse);
    assert!(err.to_string().contains("helpers.glsl:3:"), "{err}");

    // A missing include names the including line and where it looked.
    let err = with_context(|ctx| {
        Ok(ShaderModule::from_glsl_with(
            ctx,
            "#version 450\n\n#include <nowhere.glsl>\nvoid main() {}\n",
            Stage::Compute,
            "lost.comp",
            &GlslOptions::default().include_dir(d.join("inc")),
        )
        .unwrap_err())
    });
    let Error::Compile(e) = &err else {
        panic!("expected Error::Compile, got {err:?}");
    };
    assert_eq!(
        (e.name.as_str(), e.line, e.phase),
        ("lost.comp", Some(3), CompilePhase::Include)
    );
    assert!(
        e.message.contains("nowhere.glsl") && e.message.contains("inc"),
        "{e}"
    );

    // A stage naga does not compile.
    let err = with_context(|ctx| {
        Ok(ShaderModule::from_glsl(
            ctx,
            "#version 450\nvoid main() {}",
            Stage::Geometry,
            "g.geom",
        )
        .unwrap_err())
    });
    assert!(matches!(err, Error::InvalidInput { .. }), "{err}");
    assert!(err.to_string().contains("glslc"), "{err}");
}

#[test]
fn the_build_helper_compiles_a_directory_and_reports_every_error() {
    let d = tree(
        "build",
        &[
            ("common/lib.glsl", "vec4 white() { return vec4(1.0); }\n"),
            ("shaders/a.frag", "#version 450\n#include <lib.glsl>\nlayout(location = 0) out vec4 c;\nvoid main() { c = white(); }\n"),
            ("shaders/b-c.comp", "#version 450\nlayout(local_size_x = 4) in;\nvoid main() {}\n"),
            ("shaders/notes.txt", "not a shader"),
        ],
    );
    let shaders = Shaders::new(d.join("shaders")).include_dir(d.join("common"));
    let compiled = shaders.compile().unwrap();
    let names: Vec<(&str, &str)> = compiled
        .iter()
        .map(|c| (c.file.as_str(), c.ident.as_str()))
        .collect();
    assert_eq!(names, [("a.frag", "A_FRAG"), ("b-c.comp", "B_C_COMP")]);
    assert!(
        compiled[0].files.iter().any(|f| f.ends_with("lib.glsl")),
        "includes are watched"
    );
    let r = lanterna::reflect::reflect_entry(&compiled[1].words, "b-c.comp").unwrap();
    assert_eq!(r.workgroup_size.map(|w| w.size), Some([4, 1, 1]));
    let rust = shaders.rust_source(&compiled);
    assert!(rust.contains("pub static A_FRAG: &[u32] = &["), "{rust}");
    assert!(rust.contains("pub static B_C_COMP: &[u32]"), "{rust}");

    // Two broken shaders: both reported, each with its file:line:column.
    std::fs::write(
        d.join("shaders/x.vert"),
        "#version 450\nvoid main() { gl_Position = nope; }\n",
    )
    .unwrap();
    std::fs::write(
        d.join("shaders/y.frag"),
        "#version 450\n\nvoid main() { int a = ; }\n",
    )
    .unwrap();
    let errors = shaders.compile().unwrap_err();
    let shown: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
    assert_eq!(errors.len(), 2, "{shown:?}");
    assert!(shown[0].contains("x.vert:2:"), "{shown:?}");
    assert!(shown[1].contains("y.frag:3:"), "{shown:?}");
}

/// The build helper's per-file options (a file left out, a file of another
/// extension given its stage, a define for one file) and its errors: every
/// error of every file (as many as naga reports for each), each at its own
/// line and column, one line apiece.
#[test]
fn the_build_helper_takes_per_file_options_and_reports_every_error() {
    let good = "#version 450\nlayout(location = 0) out vec4 c;\nvoid main() { c = vec4(1.0); }\n";
    let needs_define =
        "#version 450\nlayout(location = 0) out vec4 c;\nvoid main() { c = vec4(TINT); }\n";
    let broken = "#version 450\nlayout(location = 0) out vec4 c;\nvoid main() {\n    c = undefined_one;\n}\n";
    let broken_too = "#version 450\nlayout(location = 0) out vec4 c;\nvoid main() {\n\n    c = vec4(1.0) +;\n}\n";
    let dir = tree(
        "build-options",
        &[
            ("a.frag", broken),
            ("b.frag", broken_too),
            ("c.frag", needs_define),
            ("sky.glsl", good),
            ("other.frag", "not glsl at all"),
        ],
    );
    let shaders = Shaders::new(&dir)
        .exclude("other.frag")
        .stage_of("sky.glsl", lanterna::glsl::ShaderStage::Fragment)
        .define_for("c.frag", "TINT", "0.5");
    let errors = shaders.compile().unwrap_err();
    let lines = lanterna::glsl::build::report(&errors);
    // Both files' errors, at their lines; nothing of the excluded file.
    assert_eq!(lines.len(), 2, "{lines:#?}");
    assert!(lines[0].contains("a.frag:4:"), "{lines:#?}");
    assert!(lines[1].contains("b.frag:5:"), "{lines:#?}");
    assert!(lines.iter().all(|l| !l.contains('\n')));
    // Fixed, everything else compiles: sky.glsl as a fragment shader,
    // c.frag with its own define.
    std::fs::write(dir.join("a.frag"), good).unwrap();
    std::fs::write(dir.join("b.frag"), good).unwrap();
    let compiled = shaders.compile().unwrap_or_else(|e| panic!("{e:?}"));
    let files: Vec<&str> = compiled.iter().map(|c| c.file.as_str()).collect();
    assert_eq!(files, ["a.frag", "b.frag", "c.frag", "sky.glsl"]);
    assert_eq!(compiled[3].ident, "SKY_GLSL");
}

/// A shader with specialization constants keeps them through the build: it
/// is written as a `GlslSource` (with its includes expanded and its own
/// defines), which the run time parses again and specializes. The others
/// stay SPIR-V words.
#[test]
fn the_build_helper_keeps_specialization_constants_as_sources() {
    let dir = tree(
        "build-constants",
        &[
            (
                "inc/scale.glsl",
                "float scaled(float v) { return v * SCALE; }\n",
            ),
            (
                "fill.comp",
                "#version 450\nlayout(constant_id = 2) const float SCALE = 1.0;\n\
                 #include \"inc/scale.glsl\"\nlayout(local_size_x = 4) in;\n\
                 layout(set = 0, binding = 0) buffer Out { float v[]; } out_;\n\
                 void main() { out_.v[gl_GlobalInvocationID.x] = scaled(BASE); }\n",
            ),
            (
                "plain.frag",
                "#version 450\nlayout(location = 0) out vec4 c;\nvoid main() { c = vec4(1.0); }\n",
            ),
        ],
    );
    let shaders = Shaders::new(&dir).define_for("fill.comp", "BASE", "3.0");
    let compiled = shaders.compile().unwrap_or_else(|e| panic!("{e:?}"));
    assert_eq!(compiled[0].file, "fill.comp");
    let c = &compiled[0].constants;
    assert_eq!(
        (c.len(), c[0].name.as_deref(), c[0].id),
        (1, Some("SCALE"), 2)
    );
    assert!(compiled[1].constants.is_empty());
    let rust = shaders.rust_source(&compiled);
    assert!(
        rust.contains("pub static FILL_COMP: lanterna::glsl::GlslSource"),
        "{rust}"
    );
    assert!(rust.contains("defines: &[(\"BASE\", \"3.0\")]"), "{rust}");
    assert!(rust.contains("pub static PLAIN_FRAG: &[u32]"), "{rust}");
    // What the generated static holds, parsed again and specialized.
    let text: &'static str = Box::leak(compiled[0].source.clone().into_boxed_str());
    let source = lanterna::glsl::GlslSource {
        name: "fill.comp",
        stage: lanterna::glsl::ShaderStage::Compute,
        text,
        defines: &[("BASE", "3.0")],
    };
    let values = with_context(|ctx| {
        let module = ShaderModule::from_glsl_source(ctx, &source)?;
        let spec = lanterna::pipeline::Specialization::new().set("SCALE", 0.5f32);
        let pipeline = lanterna::ComputePipeline::specialized(ctx, "fill", &module, &spec)?;
        let out = lanterna_tests::compute::run_on_buffer(ctx, &pipeline, &[0; 16], 1)?;
        Ok(lanterna_tests::compute::words::<f32>(&out))
    });
    assert_eq!(values, [1.5; 4]);
}
