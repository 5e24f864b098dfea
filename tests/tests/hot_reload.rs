//! Hot reload in a headless loop: a fragment shader file (with an
//! `#include` and a specialization constant) edited between frames. The
//! picture follows each good edit at the next frame; a broken edit and an
//! edit that changes the interface are reported once each, with the file
//! and line, while the old shader keeps drawing; fixing the file recovers.
//! All under synchronization validation.

use std::path::Path;

use lanterna::graph::{Draw, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::reload::{Reload, WatchedShader};
use lanterna::{vk, Error, Mesh, ShaderModule, Topology};
use lanterna_tests::{assert_pixels, with_context_sync, Tolerance};

/// The shader: its colour from the include, scaled by a specialization
/// constant the draw sets to 0.5.
fn shader(extra: &str) -> String {
    shader_with(extra, "")
}

/// [`shader`], with `more` added to the output.
fn shader_with(extra: &str, more: &str) -> String {
    format!(
        "#version 450\n#include \"color.glsl\"\nlayout(constant_id = 0) const float SCALE = 1.0;\n\
         layout(location = 0) out vec4 outColor;\n{extra}\
         void main() {{ outColor = vec4(tint() * SCALE, 1.0){more}; }}\n"
    )
}

fn color(rgb: &str) -> String {
    format!("vec3 tint() {{ return vec3({rgb}); }}\n")
}

fn write(dir: &Path, file: &str, text: &str) {
    std::fs::write(dir.join(file), text).unwrap();
}

#[test]
fn an_edited_fragment_shader_changes_the_picture_survives_broken_edits_and_recovers() {
    let dir = std::env::temp_dir().join(format!("lanterna-reload-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    write(&dir, "color.glsl", &color("1.0, 0.0, 0.0"));
    write(&dir, "tint.frag", &shader(""));
    let (pictures, reports, misses, generation) = with_context_sync(|ctx| {
        let vs = ShaderModule::new(ctx, "fullscreen.vert", lanterna_shaders::FULLSCREEN_VERT)?;
        let mut fs = WatchedShader::new(ctx, dir.join("tint.frag"), &Default::default())?;
        // This loop writes the files itself, whole, before it polls.
        fs.set_settle(std::time::Duration::ZERO);
        assert_eq!(fs.files().count(), 2, "the shader and its include");
        let mesh = Mesh::procedural(3, Topology::TRIANGLE_LIST);
        let mut runner = GraphRunner::new(ctx)?;
        let mut pictures = Vec::new();
        let mut reports = Vec::new();
        // Each step: an edit (file, text), then polls and a frame.
        let steps: [(&str, String); 6] = [
            ("", String::new()),
            // The include changes: green.
            ("color.glsl", color("0.0, 1.0, 0.0")),
            // A syntax error on line 5 of the shader itself.
            ("tint.frag", shader("float broken = ;\n")),
            // Compiles, but declares a uniform the draw does not bind.
            (
                "tint.frag",
                shader_with(
                    "layout(set = 0, binding = 0) uniform Extra { vec4 v; } extra;\n",
                    " + extra.v",
                ),
            ),
            // Fixed, and blue.
            ("tint.frag", shader("")),
            ("color.glsl", color("0.0, 0.0, 1.0")),
        ];
        for (file, text) in &steps {
            if !file.is_empty() {
                write(&dir, file, text);
            }
            // Polled twice: a broken edit is reported once.
            for _ in 0..2 {
                match fs.poll(ctx) {
                    Reload::Unchanged => {}
                    Reload::Reloaded => reports.push("reloaded".to_string()),
                    Reload::Failed(e) => reports.push(e.to_string()),
                }
            }
            let mut g = RenderGraph::new();
            let out = g.image("out", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8));
            g.add_pass("tint")
                .write_color(out, LoadOp::Clear([0.0; 4]))
                .draw(Draw::new(&vs, fs.module(), &mesh).specialize("SCALE", 0.5f32));
            g.output(out, Output::Readback);
            pictures.push(runner.run(g)?.rgba8(out)?);
        }
        Ok((
            pictures,
            reports,
            runner.pipeline_cache().misses(),
            fs.generation(),
        ))
    });
    let half = 128u8;
    let expect = [
        [half, 0, 0, 255],
        [0, half, 0, 255],
        [0, half, 0, 255], // the broken edit: the old shader draws on
        [0, half, 0, 255], // the changed interface: likewise
        [0, half, 0, 255], // fixed: the same source as the one in use
        [0, 0, half, 255],
    ];
    for (i, (p, want)) in pictures.iter().zip(expect).enumerate() {
        assert_pixels(p, |_, _| Some(want), Tolerance::channel(1));
        let _ = i;
    }
    assert_eq!(reports.len(), 4, "{reports:#?}");
    assert_eq!(reports[0], "reloaded");
    assert!(
        reports[1].contains("tint.frag:5:"),
        "the compile error names the file and line: {}",
        reports[1]
    );
    assert!(
        reports[2].starts_with("reloading '") && reports[2].contains("descriptors changed"),
        "{}",
        reports[2]
    );
    assert_eq!(reports[3], "reloaded");
    // Red, green, blue: one pipeline each, specialized each time.
    assert_eq!((misses, generation), (3, 2));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_watched_shader_must_compile_the_first_time() {
    let dir = std::env::temp_dir().join(format!("lanterna-reload-first-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write(&dir, "bad.frag", "#version 450\nvoid main() { nope }\n");
    let e = with_context_sync(|ctx| {
        Ok(WatchedShader::new(ctx, dir.join("bad.frag"), &Default::default()).unwrap_err())
    });
    assert!(matches!(e, Error::Compile(_)), "{e}");
    assert!(e.to_string().contains("bad.frag:2:"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// An editor's save truncates the file, then writes it: a frame may look
/// in between. With the default settle time, saves written back to back
/// (every 5 ms, as fast as a script) are never reported as broken, and the
/// last one is what draws.
#[test]
fn saves_caught_half_written_are_never_reported() {
    let dir = std::env::temp_dir().join(format!("lanterna-reload-race-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = |c: u32| {
        format!(
            "#version 450\nlayout(location = 0) out vec4 o;\nvoid main() {{ o = vec4({}.0 / 255.0); }}\n",
            c
        )
    };
    write(&dir, "a.frag", &good(1));
    let (failed, reloads, last) = with_context_sync(|ctx| {
        let mut fs = WatchedShader::new(ctx, dir.join("a.frag"), &Default::default())?;
        let path = dir.join("a.frag");
        let writer = std::thread::spawn(move || {
            for c in 2..=60u32 {
                std::fs::write(&path, good(c)).unwrap();
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
        });
        let (mut failed, mut reloads) = (Vec::new(), 0);
        let start = std::time::Instant::now();
        // Polls as fast as it can, while the writer writes and for a
        // while after.
        while !writer.is_finished() || start.elapsed().as_millis() < 1500 {
            match fs.poll(ctx) {
                Reload::Failed(e) => failed.push(e.to_string()),
                Reload::Reloaded => reloads += 1,
                Reload::Unchanged => {}
            }
            if start.elapsed().as_millis() > 1500 && writer.is_finished() {
                break;
            }
        }
        writer.join().unwrap();
        let vs = ShaderModule::new(ctx, "fullscreen.vert", lanterna_shaders::FULLSCREEN_VERT)?;
        let mesh = Mesh::procedural(3, Topology::TRIANGLE_LIST);
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let out = g.image("out", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 4, 4));
        g.add_pass("last")
            .write_color(out, LoadOp::Clear([0.0; 4]))
            .draw(Draw::new(&vs, fs.module(), &mesh));
        g.output(out, Output::Readback);
        let last = runner.run(g)?.rgba8(out)?.get_pixel(0, 0).0[0];
        Ok((failed, reloads, last))
    });
    assert!(failed.is_empty(), "{failed:#?}");
    assert!(reloads >= 1);
    assert_eq!(last, 60, "the last save draws");
    let _ = std::fs::remove_dir_all(&dir);
}
