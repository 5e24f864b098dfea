//! The glTF gallery: every model of the conformance folder rendered as the
//! viewer renders it (front view, sRGB), beside the reference screenshot
//! that came with it, and a metallic × roughness sphere grid, in one HTML
//! page a person can look through model by model. What a file uses that
//! is not rendered is listed under its picture. Then each model as the
//! Khronos glTF Sample Renderer drew it (`--references`, the repository's
//! tests/goldens/khronos: its camera, its sky, tone map none) beside
//! Lanterna's render of the same view, with the FLIP between them.
//!
//! `cargo run -p lanterna-samples --bin gltf-gallery -- --models ../shared/gltf-conformance --out out`

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::Parser;
use lanterna_scene::gltf_model::{base64, load};
use lanterna_scene::view::{builtin_sky, render, Orbit, View};

#[derive(Parser)]
#[command(
    about = "Renders every Khronos conformance model beside its reference screenshot, into an HTML gallery"
)]
struct Args {
    /// The folder of model folders (each with glTF*/ and screenshot/).
    #[arg(long, default_value = "../shared/gltf-conformance")]
    models: PathBuf,
    /// Where gltf-gallery.html and its gltf-gallery/ images go.
    #[arg(long, short = 'o', default_value = "out")]
    out: PathBuf,
    /// The Khronos reference folder (views.json, sky.hdr.gz, NAME.png);
    /// skipped when it does not exist.
    #[arg(long, default_value = "tests/goldens/khronos")]
    references: PathBuf,
    /// Side of each picture.
    #[arg(long, default_value_t = 320, value_parser = clap::value_parser!(u32).range(16..=4096))]
    size: u32,
    #[command(flatten)]
    cache: lanterna_app::CacheArgs,
}

fn main() -> std::process::ExitCode {
    lanterna_app::quiet_library_backtraces();
    let args = Args::parse();
    args.cache.apply();
    lanterna_app::init_logging();
    match run(&args) {
        Ok(page) => {
            println!("wrote {}", page.display());
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("gltf-gallery: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// The model file of a model folder: its .glb, else its .gltf.
fn model_file(dir: &Path) -> Option<PathBuf> {
    ["glTF-Binary", "glTF-Embedded", "glTF"]
        .iter()
        .find_map(|v| {
            let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join(v))
                .ok()?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "glb" || x == "gltf"))
                .collect();
            files.sort();
            files.into_iter().next()
        })
}

fn run(args: &Args) -> Result<PathBuf, String> {
    let images = args.out.join("gltf-gallery");
    std::fs::create_dir_all(&images).map_err(|e| format!("{}: {e}", images.display()))?;
    let mut folders: Vec<PathBuf> = std::fs::read_dir(&args.models)
        .map_err(|e| format!("{}: {e}", args.models.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    folders.sort();
    let ctx = lanterna::Context::with_desc(lanterna_app::program_context_desc())
        .map_err(|e| e.to_string())?;
    let front = Orbit {
        azimuth: 0.0,
        elevation: 0.0,
        distance: None,
    };
    let size = args.size;
    let mut rows = String::new();
    // The sphere grid first: metallic down, roughness across.
    let grid = images.join("sphere-grid.gltf");
    write_sphere_grid(&grid).map_err(|e| format!("{}: {e}", grid.display()))?;
    let model = load(&grid).map_err(|e| e.to_string())?;
    let sky = builtin_sky();
    let view = View::framing_from(&model, size, size, front).with_environment(sky.clone());
    let picture = render(&ctx, &model, &view, (size, size)).map_err(|e| e.to_string())?;
    save(&picture, &images.join("sphere-grid.png"))?;
    let _ = writeln!(
        rows,
        "<tr><td><h2>PBR sphere grid</h2><p>metallic 0 → 1 top to bottom, roughness 0 → 1 \
         left to right; base colour (0.9, 0.6, 0.2); in the built-in sky (irradiance, \
         prefiltered specular, background)</p></td><td><img src=\"gltf-gallery/sphere-grid.png\"></td><td></td></tr>"
    );
    for dir in &folders {
        let name = dir
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        let Some(file) = model_file(dir) else {
            continue;
        };
        eprintln!("gltf-gallery: {name}");
        let (cell, notes) = match load(&file) {
            Ok(model) => {
                let view =
                    View::framing_from(&model, size, size, front).with_environment(sky.clone());
                let picture =
                    render(&ctx, &model, &view, (size, size)).map_err(|e| e.to_string())?;
                save(&picture, &images.join(format!("{name}.png")))?;
                (
                    format!("<img src=\"gltf-gallery/{name}.png\">"),
                    model.warnings.join("<br>"),
                )
            }
            Err(e) => (
                format!("<pre>{}</pre>", escape(&e.to_string())),
                String::new(),
            ),
        };
        let reference = ["screenshot.png", "screenshot.jpg"]
            .iter()
            .map(|f| dir.join("screenshot").join(f))
            .find(|p| p.exists());
        let reference_cell = match reference {
            Some(r) => {
                let ext = r.extension().unwrap_or_default().to_string_lossy();
                let copy = images.join(format!("{name}-reference.{ext}"));
                std::fs::copy(&r, &copy).map_err(|e| format!("{}: {e}", r.display()))?;
                format!("<img src=\"gltf-gallery/{name}-reference.{ext}\">")
            }
            None => "(no screenshot)".to_string(),
        };
        let _ = writeln!(
            rows,
            "<tr><td><h2>{name}</h2><p>{}</p><p class=\"notes\">{notes}</p></td><td>{cell}</td>\
             <td>{reference_cell}</td></tr>",
            escape(&file.file_name().unwrap_or_default().to_string_lossy())
        );
    }
    let references = if args.references.join("views.json").exists() {
        reference_rows(&ctx, args, &images)?
    } else {
        format!(
            "<p>(no Khronos references: {} has no views.json)</p>",
            escape(&args.references.display().to_string())
        )
    };
    ctx.validation_log()
        .check_clean()
        .map_err(|e| e.to_string())?;
    let page = args.out.join("gltf-gallery.html");
    let wide = lanterna_app::reference::SIZE.0;
    let html = format!(
        "<!doctype html><meta charset=\"utf-8\"><title>Lanterna glTF gallery</title>\n\
         <style>body{{font-family:sans-serif;background:#222;color:#ddd}}td{{vertical-align:top;\
         padding:6px}}img{{width:{size}px}}img.wide{{width:{wide}px}}.notes{{color:#fb4}}</style>\n\
         <h1>Lanterna glTF gallery</h1><p>Left: Lanterna on this device (front view, sRGB, the built-in sky); \
         right: the reference screenshot that came with the model (another renderer, its own \
         camera and environment).</p>\n<table>\n{rows}</table>\n{references}\n"
    );
    std::fs::write(&page, html).map_err(|e| format!("{}: {e}", page.display()))?;
    Ok(page)
}

/// Each reference view: Lanterna's render beside the Khronos renderer's
/// image (re-encoded to the exact sRGB curve, as compared), and the FLIP
/// between them.
fn reference_rows(ctx: &lanterna::Context, args: &Args, images: &Path) -> Result<String, String> {
    use lanterna_app::reference::{flip, gamma22_to_srgb, read_environment, read_views};
    let views = read_views(&args.references).map_err(|e| e.to_string())?;
    let sky = lanterna_scene::FilteredEnvironment::new(ctx, &read_environment(&args.references)?)
        .map_err(|e| e.to_string())?;
    let mut rows = String::new();
    let mut flips = Vec::new();
    for v in &views {
        eprintln!("gltf-gallery: {} (the Khronos reference's view)", v.name);
        let ours = v.render(ctx, &args.models, &sky)?;
        let png = args.references.join(format!("{}.png", v.name));
        let theirs = gamma22_to_srgb(
            &image::open(&png)
                .map_err(|e| format!("{}: {e}", png.display()))?
                .to_rgba8(),
        );
        let f = flip(&theirs, &ours)?;
        flips.push(f);
        let name = &v.name;
        save(
            &ours,
            &images.join(format!("{name}-lanterna-khronos-view.png")),
        )?;
        save(&theirs, &images.join(format!("{name}-khronos.png")))?;
        let _ = writeln!(
            rows,
            "<tr><td><h2>{name}</h2><p>FLIP {f:.3}</p></td><td><img class=\"wide\" \
             src=\"gltf-gallery/{name}-lanterna-khronos-view.png\"></td><td><img class=\"wide\" \
             src=\"gltf-gallery/{name}-khronos.png\"></td></tr>"
        );
    }
    flips.sort_by(f32::total_cmp);
    let median = flips.get(flips.len() / 2).copied().unwrap_or(0.0);
    let largest = flips.last().copied().unwrap_or(0.0);
    Ok(format!(
        "<h1>Against the Khronos glTF Sample Renderer</h1><p>Left: Lanterna; right: the Khronos \
         glTF Sample Renderer (WebGL2), through the same camera, under the same sky, tone map \
         none, 640 x 400. FLIP (0 = the same; both sRGB): median {median:.3}, largest \
         {largest:.3}.</p>\n<table>\n{rows}</table>"
    ))
}

fn save(image: &image::RgbaImage, path: &Path) -> Result<(), String> {
    image
        .save(path)
        .map_err(|e| format!("{}: {e}", path.display()))
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Writes a 5 × 5 grid of spheres, metallic 0 → 1 down the rows and
/// roughness 0 → 1 across, one material each, in one self-contained .gltf.
fn write_sphere_grid(path: &Path) -> std::io::Result<()> {
    use serde_json::json;
    let (v, i) = lanterna_passes::shapes::uv_sphere(0.45, 32, 16);
    let mut bin: Vec<u8> = Vec::new();
    for q in &v {
        bin.extend(q.position.to_array().iter().flat_map(|f| f.to_le_bytes()));
    }
    let normals_at = bin.len();
    for q in &v {
        bin.extend(q.normal.to_array().iter().flat_map(|f| f.to_le_bytes()));
    }
    let indices_at = bin.len();
    bin.extend(i.iter().flat_map(|x| x.to_le_bytes()));
    let n = 5;
    let mut nodes = Vec::new();
    let mut materials = Vec::new();
    let mut meshes = Vec::new();
    for row in 0..n {
        for col in 0..n {
            let k = row * n + col;
            let metallic = row as f32 / (n - 1) as f32;
            let roughness = col as f32 / (n - 1) as f32;
            materials.push(json!({"pbrMetallicRoughness": {
                "baseColorFactor": [0.9, 0.6, 0.2, 1.0],
                "metallicFactor": metallic, "roughnessFactor": roughness}}));
            meshes.push(
                json!({"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1},
                "indices": 2, "material": k}]}),
            );
            nodes
                .push(json!({"mesh": k, "translation": [col as f32 - 2.0, 2.0 - row as f32, 0.0]}));
        }
    }
    let doc = json!({
        "asset": {"version": "2.0", "generator": "lanterna gltf-gallery"},
        "scene": 0,
        "scenes": [{"nodes": (0..n * n).collect::<Vec<_>>()}],
        "nodes": nodes,
        "materials": materials,
        "meshes": meshes,
        "buffers": [{"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64(&bin))}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": normals_at},
            {"buffer": 0, "byteOffset": normals_at, "byteLength": indices_at - normals_at},
            {"buffer": 0, "byteOffset": indices_at, "byteLength": bin.len() - indices_at}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": v.len(), "type": "VEC3", "min": [-0.45, -0.45, -0.45], "max": [0.45, 0.45, 0.45]},
            {"bufferView": 1, "componentType": 5126, "count": v.len(), "type": "VEC3"},
            {"bufferView": 2, "componentType": 5125, "count": i.len(), "type": "SCALAR"}
        ]
    });
    std::fs::write(
        path,
        serde_json::to_string(&doc).map_err(std::io::Error::other)?,
    )
}
