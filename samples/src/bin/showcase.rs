//! The showcase: the course's equation under each ambient model, side by
//! side, and the metallic–roughness sphere grid. The top row is one scene
//! (a floor and three spheres with a directional light, Phong specular and
//! a little emission) under the constant, hemispheric, order-2 spherical
//! harmonics and irradiance-cubemap ambient models (the last two from the
//! same sunny sky, shown behind the scene); the middle row, a 5 × 5 grid of
//! `model = "pbr"` spheres — metallic 0 → 1 downwards, roughness 0 → 1
//! across — under the same four ambient models, column by column;
//! the third row, metallic–roughness balls and a ring on a floor without
//! ray tracing, with ray-traced shadows, with ray-traced ambient occlusion,
//! and with both (on a device without ray queries, all four alike).
//!
//! `cargo run -p lanterna-samples --bin showcase -- --out out/showcase.png`

use std::fmt::Write as _;
use std::path::Path;

use clap::Parser;

#[derive(Parser)]
#[command(
    about = "Renders the showcase: the ambient models, the metallic × roughness grid and the ray-traced rows, in one PNG"
)]
struct Args {
    /// Where to write the PNG.
    #[arg(long, short = 'o', default_value = "out/showcase.png")]
    out: std::path::PathBuf,
    /// Width of one panel (height: three quarters of it).
    #[arg(long, default_value_t = 320, value_parser = clap::value_parser!(u32).range(16..=4096))]
    panel: u32,
    #[command(flatten)]
    cache: lanterna_app::CacheArgs,
}

const SKY: &str = r#"environment = { kind = "sunny_sky", sun = [-0.5, 0.7, 0.4], radiance = [30.0, 28.0, 24.0], radius = 6.0 }"#;

/// The four ambient models' `[ambient]` tables.
fn ambients() -> [(&'static str, String); 4] {
    [
        (
            "constant",
            "model = \"constant\"\ncolor = [0.25, 0.25, 0.3]".to_string(),
        ),
        (
            "hemispheric",
            "model = \"hemispheric\"\nup = [0.3, 0.35, 0.5]\ndown = [0.15, 0.1, 0.05]".to_string(),
        ),
        ("sh2", format!("model = \"sh2\"\n{SKY}\nbackground = true")),
        (
            "cubemap",
            format!("model = \"cubemap\"\n{SKY}\nbackground = true"),
        ),
    ]
}

fn spheres_scene(w: u32, h: u32, ambient: &str) -> String {
    format!(
        r#"[output]
width = {w}
height = {h}

[camera]
eye = [0.0, 2.0, 5.0]
target = [0.0, 0.4, 0.0]

[[lights]]
type = "directional"
toward = [0.3, 0.8, 0.5]
color = [1.0, 0.95, 0.9]

[ambient]
{ambient}

[materials.red]
diffuse = [0.8, 0.3, 0.2]
specular = [0.5, 0.5, 0.5]
exponent = 32
emission = [0.02, 0.02, 0.05]

[materials.glow]
diffuse = [0.2, 0.3, 0.6]
specular = [0.3, 0.3, 0.3]
emission = [0.1, 0.25, 0.5]

[materials.grey]
diffuse = [0.6, 0.6, 0.6]

[meshes.ball]
shape = "sphere"
radius = 0.5

[meshes.floor]
shape = "plane"
size = 6.0

[[instances]]
mesh = "floor"
material = "grey"

[[instances]]
mesh = "ball"
material = "red"
translation = [-1.2, 0.5, 0.0]

[[instances]]
mesh = "ball"
material = "glow"
translation = [0.0, 0.5, 0.0]

[[instances]]
mesh = "ball"
material = "red"
translation = [1.2, 0.5, 0.0]
"#
    )
}

fn grid_scene(w: u32, h: u32, ambient: &str) -> String {
    let mut s = format!(
        "[output]\nwidth = {w}\nheight = {h}\n\n[camera]\neye = [0.0, 0.0, 7.0]\ntarget = [0.0, 0.0, 0.0]\n\n\
         [[lights]]\ntype = \"directional\"\ntoward = [0.4, 0.6, 0.7]\ncolor = [0.8, 0.8, 0.8]\n\n\
         [ambient]\n{ambient}\n\n[meshes.ball]\nshape = \"sphere\"\nradius = 0.42\nsegments = 48\nrings = 24\n\n"
    );
    for row in 0..5 {
        for col in 0..5 {
            let (m, r) = (row as f32 / 4.0, col as f32 / 4.0);
            let _ = write!(
                s,
                "[materials.m{row}{col}]\nmodel = \"pbr\"\nbase_color = [0.9, 0.6, 0.2]\n\
                 metallic = {m}\nroughness = {r}\n\n[[instances]]\nmesh = \"ball\"\n\
                 material = \"m{row}{col}\"\ntranslation = [{}, {}, 0.0]\n\n",
                (col as f32 - 2.0) * 1.0,
                (2.0 - row as f32) * 1.0
            );
        }
    }
    s
}

/// The third row's scene: `model = "pbr"` balls and a ring on a floor
/// under hemispheric ambient and a sun, with the `[ray_tracing]` table's
/// lines `traced`.
fn traced_scene(w: u32, h: u32, traced: &str) -> String {
    format!(
        r#"[output]
width = {w}
height = {h}

[camera]
eye = [0.0, 2.6, 4.6]
target = [0.0, 0.3, 0.0]

[[lights]]
type = "directional"
toward = [-0.5, 1.0, 0.4]
color = [0.6, 0.57, 0.54]

[ambient]
model = "hemispheric"
up = [0.3, 0.33, 0.4]
down = [0.1, 0.08, 0.06]

[materials.floor]
model = "pbr"
base_color = [0.7, 0.7, 0.68]
roughness = 0.9

[materials.red]
model = "pbr"
base_color = [0.85, 0.25, 0.2]
roughness = 0.4

[materials.gold]
model = "pbr"
base_color = [0.95, 0.7, 0.3]
metallic = 1.0
roughness = 0.35

[meshes.ball]
shape = "sphere"
radius = 0.5

[meshes.ring]
shape = "torus"
major = 0.45
minor = 0.15

[meshes.floor]
shape = "plane"
size = 6.0

[[instances]]
mesh = "floor"
material = "floor"

[[instances]]
mesh = "ball"
material = "red"
translation = [-1.0, 0.5, 0.0]

[[instances]]
mesh = "ball"
material = "gold"
translation = [0.6, 0.5, -0.5]

[[instances]]
mesh = "ring"
material = "red"
translation = [0.5, 0.15, 0.8]

[ray_tracing]
{traced}
"#
    )
}

/// The third row's `[ray_tracing]` tables.
const TRACED: [(&str, &str); 4] = [
    ("no ray tracing", ""),
    ("shadows", "shadows = true"),
    (
        "occlusion",
        "ambient_occlusion = true\nocclusion_radius = 1.0",
    ),
    (
        "shadows and occlusion",
        "shadows = true\nambient_occlusion = true\nocclusion_radius = 1.0",
    ),
];

fn main() -> std::process::ExitCode {
    lanterna_app::quiet_library_backtraces();
    let args = Args::parse();
    args.cache.apply();
    lanterna_app::init_logging();
    let run = || -> Result<(), String> {
        lanterna_app::check_output_path(&args.out).map_err(|e| e.to_string())?;
        let (w, h) = (args.panel, args.panel * 3 / 4);
        let ctx = lanterna::Context::with_desc(lanterna_app::program_context_desc())
            .map_err(|e| e.to_string())?;
        let render = |name: &str, text: &str| -> Result<image::RgbaImage, String> {
            let scene = lanterna_scene::parse(Path::new(name), text).map_err(|e| e.to_string())?;
            lanterna_scene::render(&ctx, &scene).map_err(|e| e.to_string())
        };
        let mut panels = Vec::new();
        for (name, ambient) in ambients() {
            println!("top row: {name}");
            panels.push(render(
                &format!("{name}.toml"),
                &spheres_scene(w, h, &ambient),
            )?);
        }
        for (name, ambient) in ambients() {
            println!("middle row: the PBR grid under {name}");
            panels.push(render(
                &format!("pbr-{name}.toml"),
                &grid_scene(w, h, &ambient),
            )?);
        }
        for (name, traced) in TRACED {
            println!("third row: {name}");
            panels.push(render("traced.toml", &traced_scene(w, h, traced))?);
        }
        let mut out = image::RgbaImage::from_pixel(4 * w, 3 * h, image::Rgba([16, 16, 16, 255]));
        for (k, p) in panels.iter().enumerate() {
            // Four panels a row: the ambient models, their grids, the
            // ray-traced light.
            let (x, y) = ((k % 4) as u32 * w, (k / 4) as u32 * h);
            image::imageops::replace(&mut out, p, x as i64, y as i64);
        }
        lanterna_app::finish(&ctx, &out, &args.out).map_err(|e| e.to_string())
    };
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("showcase: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
