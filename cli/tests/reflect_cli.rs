//! `lanterna reflect`: its JSON for a known shader, every corpus module, and
//! the exit status and single line of error for bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use lanterna_shaders::{compile_glsl, ShaderStage};

fn lanterna(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lanterna"))
        .args(args)
        .output()
        .expect("lanterna runs")
}

fn temp_file(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lanterna-reflect-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn spv(words: &[u32]) -> Vec<u8> {
    words.iter().flat_map(|w| w.to_le_bytes()).collect()
}

#[test]
fn json_of_a_vertex_shader() {
    let source = "#version 450\n\
        layout(location = 0) in vec3 inPosition;\n\
        layout(location = 0) out vec3 fragColor;\n\
        layout(set = 0, binding = 0) uniform UBO { mat4 model; mat4 view; mat4 proj; } ubo;\n\
        layout(push_constant) uniform Push { mat4 m; } pc;\n\
        void main() { gl_Position = ubo.proj * ubo.view * ubo.model * pc.m * vec4(inPosition, 1.0); fragColor = inPosition; }\n";
    let words = compile_glsl(source, ShaderStage::Vertex, "issue.vert").unwrap();
    let path = temp_file("issue.vert.spv", &spv(&words));
    let out = lanterna(&["reflect", path.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let expected = r#"{"stage":"vertex","entry_point":"main","inputs":[{"location":0,"name":"inPosition","type":"vec3","format":"R32G32B32_SFLOAT"}],"vertex_input":{"bindings":[{"binding":0,"stride":12,"input_rate":"vertex"}],"attributes":[{"location":0,"binding":0,"format":"R32G32B32_SFLOAT","offset":0}]},"descriptors":[{"set":0,"binding":0,"name":"ubo","type":"uniform_buffer","count":1,"runtime_array":false,"non_uniform":false,"size":192}],"push_constants":[{"offset":0,"size":64}],"outputs":[{"location":0,"name":"fragColor","type":"vec3"}]}"#;
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), expected);
}

#[test]
fn text_output_names_everything() {
    let words = compile_glsl(
        "#version 450\nlayout(location = 0) in vec2 uv;\nlayout(set = 1, binding = 2) uniform texture2D albedo;\nlayout(set = 1, binding = 3) uniform sampler s;\nlayout(location = 0) out vec4 c;\nvoid main() { c = texture(sampler2D(albedo, s), uv); }\n",
        ShaderStage::Fragment,
        "tex.frag",
    )
    .unwrap();
    let path = temp_file("tex.frag.spv", &spv(&words));
    let out = lanterna(&["reflect", path.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    assert!(
        text.starts_with("fragment shader, entry point 'main'"),
        "{text}"
    );
    assert!(
        text.contains("set 1 binding 2 sampled_image [1] albedo"),
        "{text}"
    );
    assert!(text.contains("set 1 binding 3 sampler [1] s"), "{text}");
    assert!(!text.contains("vertex input"), "{text}");
}

/// Output into a closed pipe (`lanterna reflect x.spv | head -1`) ends
/// quietly, never a panic.
#[test]
fn a_closed_stdout_is_no_panic() {
    let words = compile_glsl(
        "#version 450\nlayout(location = 0) in vec3 p;\nvoid main() { gl_Position = vec4(p, 1.0); }\n",
        ShaderStage::Vertex,
        "pipe.vert",
    )
    .unwrap();
    let path = temp_file("pipe.vert.spv", &spv(&words));
    let mut child = Command::new(env!("CARGO_BIN_EXE_lanterna"))
        .args(["reflect", path.to_str().unwrap()])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away at once
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.status.success(), "{stderr}");
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let good = compile_glsl(
        "#version 450\nvoid main() { gl_Position = vec4(0.0); }\n",
        ShaderStage::Vertex,
        "v",
    )
    .unwrap();
    let bytes = spv(&good);
    let cases = [
        ("truncated.spv", bytes[..bytes.len() / 2].to_vec()),
        ("odd-length.spv", bytes[..bytes.len() - 1].to_vec()),
        ("text.spv", b"this is not SPIR-V at all".to_vec()),
        ("empty.spv", Vec::new()),
    ];
    for (name, data) in cases {
        let path = temp_file(name, &data);
        let out = lanterna(&["reflect", path.to_str().unwrap(), "--json"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{name}: {stderr}");
        assert!(stderr.contains(name), "{name}: {stderr}");
        assert!(out.stdout.is_empty(), "{name}");
    }
    let out = lanterna(&["reflect", "/nonexistent/shader.spv"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/shader.spv"));
    // A device, a FIFO and a directory: refused at once, nothing read.
    let fifo = std::env::temp_dir().join(format!("lanterna-reflect-{}.spv", std::process::id()));
    let _ = std::fs::remove_file(&fifo);
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let tmp = std::env::temp_dir();
    for (path, what) in [
        (Path::new("/dev/zero"), "character device"),
        (fifo.as_path(), "FIFO"),
        (tmp.as_path(), "directory"),
    ] {
        let out = lanterna(&["reflect", path.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(
            stderr.contains(what) && stderr.contains(&path.display().to_string()),
            "{stderr}"
        );
    }
    let _ = std::fs::remove_file(&fifo);
}

fn corpus() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out)
            } else if p.extension().is_some_and(|x| x == "spv") {
                out.push(p)
            }
        }
    }
    let root = std::env::var_os("LANTERNA_CORPUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/corpus/spirv-sascha-willems")
        });
    let mut out = Vec::new();
    walk(&root, &mut out);
    out.sort();
    out
}

#[test]
fn works_on_every_corpus_module() {
    let files = corpus();
    assert_eq!(files.len(), 348);
    let stage_of = |p: &Path| {
        let name = p.file_name().unwrap().to_string_lossy();
        let ext = name
            .trim_end_matches(".spv")
            .rsplit('.')
            .next()
            .unwrap_or("")
            .to_string();
        match ext.as_str() {
            "vert" => "vertex",
            "frag" => "fragment",
            "comp" => "compute",
            "geom" => "geometry",
            "tesc" => "tessellation_control",
            "tese" => "tessellation_evaluation",
            "mesh" => "mesh",
            "task" => "task",
            "rgen" => "ray_generation",
            "rmiss" => "miss",
            "rchit" => "closest_hit",
            "rahit" => "any_hit",
            "rint" => "intersection",
            "rcall" => "callable",
            _ => "?",
        }
    };
    let mut refused = Vec::new();
    for path in &files {
        let out = lanterna(&["reflect", path.to_str().unwrap(), "--json"]);
        if out.status.code() == Some(2) && path.to_string_lossy().contains("descriptorheapuntyped")
        {
            // SPV_EXT_descriptor_heap's untyped pointers: refused with one line.
            assert_eq!(
                String::from_utf8_lossy(&out.stderr)
                    .trim_end()
                    .lines()
                    .count(),
                1
            );
            refused.push(path.clone());
            continue;
        }
        assert!(
            out.status.success(),
            "{}: {}",
            path.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("valid JSON");
        let stage = stage_of(path);
        let got = json["stage"]
            .as_str()
            .or_else(|| json[0]["stage"].as_str())
            .unwrap_or("");
        if stage != "?" {
            assert_eq!(got, stage, "{}", path.display());
        }
        if stage == "vertex" {
            assert!(json["vertex_input"].is_object(), "{}", path.display());
        }
    }
    assert!(refused.len() <= 2, "{refused:?}");
}
