//! Lesson: glTF models. A glTF 2.0 file's meshes, node transforms,
//! cameras and metallic–roughness materials (textures, alpha modes,
//! double-sided surfaces, vertex colours, the common extensions) drawn with
//! the PBR pass into an sRGB image, as viewers show them. Without a model,
//! a demo model (two spheres) is written next to the output and shown.
//! Lit by an environment (the built-in sky, or `--environment FILE.hdr`):
//! its irradiance for the diffuse light, its prefiltered maps for the
//! specular, and itself as the background.
//! What the file uses that is not rendered is named on stderr.
//!
//! `cargo run -p lanterna-samples --bin gltf-viewer -- --out out/gltf-viewer.png [FILE.gltf] [--scene N] [--camera N] [--variant NAME]`

use std::path::PathBuf;

use clap::Parser;
use lanterna_app::window::{self, WindowArgs};
use lanterna_scene::gltf_model::{load_with, write_demo_model, LoadOptions};
use lanterna_scene::view::{render, Orbit, View};

#[derive(Parser)]
#[command(
    about = "Shows a glTF 2.0 model lit as the Khronos glTF Sample Renderer lights it, headless to a PNG or in a window"
)]
struct Args {
    /// Where to write the PNG (required without --window).
    #[arg(long, short = 'o', required_unless_present = "window")]
    out: Option<PathBuf>,
    /// The glTF (.gltf or .glb) to show.
    #[arg(long)]
    model: Option<PathBuf>,
    /// The glTF to show, given without --model.
    #[arg(conflicts_with = "model")]
    file: Option<PathBuf>,
    /// Width.
    #[arg(long, default_value_t = 640, value_parser = clap::value_parser!(u32).range(1..=16384))]
    width: u32,
    /// Height.
    #[arg(long, default_value_t = 400, value_parser = clap::value_parser!(u32).range(1..=16384))]
    height: u32,
    /// Degrees around the vertical axis the model is seen from (0: from +z,
    /// the front; the default 35 is a three-quarter view).
    #[arg(long, default_value_t = 35.0, allow_negative_numbers = true)]
    azimuth: f32,
    /// Degrees above the horizontal the model is seen from.
    #[arg(long, default_value_t = 25.0, allow_negative_numbers = true)]
    elevation: f32,
    /// Distance of the eye from the model's centre (default: as near as the
    /// model fits, filling 90 % of the image along the tighter side).
    #[arg(long)]
    distance: Option<f32>,
    /// Pose the model at this time, in seconds (its animations and skins;
    /// default: the rest pose).
    #[arg(long)]
    time: Option<f32>,
    /// The file's scene to show (default: the file's scene, else the first).
    #[arg(long)]
    scene: Option<usize>,
    /// View through the file's camera N (in node order) instead of framing
    /// the model.
    #[arg(long)]
    camera: Option<usize>,
    /// Draw the file's KHR_materials_variants variant NAME (default: its
    /// default materials; the variants are named on stderr).
    #[arg(long, value_name = "NAME")]
    variant: Option<String>,
    /// An equirectangular environment (.hdr) to light the model with and
    /// show behind it (default: the built-in sky).
    #[arg(long, conflicts_with = "no_environment")]
    environment: Option<PathBuf>,
    /// Light with a key light and hemispheric ambient instead of an
    /// environment, on black.
    #[arg(long)]
    no_environment: bool,
    /// Turn the environment about +Y by this many degrees, as the Khronos
    /// glTF Sample Renderer's environment rotation (its default, 90, maps
    /// a panorama as it does).
    #[arg(long, default_value_t = lanterna_passes::ibl::DEFAULT_ENVIRONMENT_ROTATION,
          allow_negative_numbers = true, value_name = "DEG")]
    environment_rotation: f32,
    /// The tone map: none (the radiance clamped), neutral (Khronos PBR
    /// Neutral), aces (ACES filmic, Hill's fit) or aces-boost (the same of
    /// the radiance / 0.6), as the Khronos glTF Sample Renderer has them.
    #[arg(long, default_value = "neutral", value_name = "OPERATOR")]
    tonemap: lanterna_passes::tonemap::ToneMap,
    /// Samples a pixel (MSAA): 1, 2, 4 or 8; the most the device supports
    /// up to it.
    #[arg(long, default_value_t = 4, value_parser = msaa_samples)]
    msaa: u32,
    /// A factor on the radiance before the tone map.
    #[arg(long, default_value_t = 1.0, value_name = "FACTOR")]
    exposure: f32,
    /// Ray-traced (hard) shadows of every light (the file's KHR_lights_punctual
    /// lights or the key light); a device without ray queries draws
    /// without, after a warning.
    #[arg(long)]
    shadows: bool,
    /// Ray-traced ambient occlusion of the image-based and ambient light.
    #[arg(long)]
    ao: bool,
    /// How far an occluder counts for --ao, in the model's units (default:
    /// a quarter of its bounding radius).
    #[arg(long, requires = "ao", value_name = "DISTANCE")]
    ao_radius: Option<f32>,
    /// Rays a pixel for --ao: STRATA² (1 to 64; default 4: 16 rays).
    #[arg(long, requires = "ao", default_value_t = 4,
          value_parser = clap::value_parser!(u32).range(1..=64), value_name = "STRATA")]
    ao_strata: u32,
    /// Let the model's buffer and image URIs name files outside its folder
    /// (absolute paths, file://, .. that climbs out); refused otherwise.
    #[arg(long)]
    allow_outside_uris: bool,
    #[command(flatten)]
    limits: lanterna_app::ModelLimitArgs,
    #[command(flatten)]
    window: WindowArgs,
    #[command(flatten)]
    cache: lanterna_app::CacheArgs,
}

/// `--msaa`: 1, 2, 4 or 8.
fn msaa_samples(s: &str) -> Result<u32, String> {
    match s.parse::<u32>() {
        Ok(n @ (1 | 2 | 4 | 8)) => Ok(n),
        _ => Err(format!("'{s}': give 1, 2, 4 or 8 samples a pixel")),
    }
}

fn main() -> std::process::ExitCode {
    lanterna_app::quiet_library_backtraces();
    let args = Args::parse();
    args.cache.apply();
    lanterna_app::init_logging();
    // Exit 2 for bad input (everything up to a view of the model), 1 for
    // what fails after it (the device, the window, writing the image).
    let code = std::cell::Cell::new(2u8);
    let run = || -> Result<(), String> {
        if let Some(out) = &args.out {
            lanterna_app::check_output_path(out).map_err(|e| e.to_string())?;
        }
        let path = match args.model.as_ref().or(args.file.as_ref()) {
            Some(p) => p.clone(),
            None => {
                let out = args.out.clone().unwrap_or("out/gltf-viewer.png".into());
                let p = out.with_extension("gltf");
                write_demo_model(&p).map_err(|e| format!("{}: {e}", p.display()))?;
                p
            }
        };
        // Loading checks the whole file before anything touches the device.
        let model = load_with(
            &path,
            args.limits.apply(LoadOptions {
                scene: args.scene,
                time: args.time,
                variant: args.variant.clone(),
                allow_outside_uris: args.allow_outside_uris,
                ..LoadOptions::default()
            }),
        )
        .map_err(|e| e.to_string())?;
        for w in &model.warnings {
            eprintln!("{w}");
        }
        let environment = match (&args.environment, args.no_environment) {
            (_, true) => None,
            (Some(p), false) => {
                let rotation = args.environment_rotation;
                if !(rotation.is_finite() && rotation.abs() <= 3600.0) {
                    return Err(format!(
                        "--environment-rotation {rotation}: give -3600 to 3600 degrees"
                    ));
                }
                let env = lanterna_passes::ibl::Environment::load(p).map_err(|e| e.to_string())?;
                Some(env.rotated(rotation - lanterna_passes::ibl::DEFAULT_ENVIRONMENT_ROTATION))
            }
            (None, false) => Some(lanterna_scene::view::builtin_sky()),
        };
        let view = match args.camera {
            Some(k) => View::from_camera(&model, k, args.width, args.height)
                .map_err(|e| format!("{}: {e}", path.display()))?,
            None => {
                let orbit = Orbit {
                    azimuth: args.azimuth,
                    elevation: args.elevation,
                    distance: args.distance,
                };
                View::framing_from(&model, args.width, args.height, orbit)
            }
        };
        let view = match environment {
            Some(env) => view.with_environment(env),
            None => view,
        };
        if !(args.exposure.is_finite() && (1e-4..=1e4).contains(&args.exposure)) {
            return Err(format!(
                "--exposure {}: give a factor from 0.0001 to 10000",
                args.exposure
            ));
        }
        let radius = {
            let (lo, hi) = model.bounds();
            ((hi - lo).length() / 2.0).max(1e-3)
        };
        let ao_radius = args.ao_radius.unwrap_or(radius / 4.0);
        if !(ao_radius.is_finite() && ao_radius > 0.0) {
            return Err(format!("--ao-radius {ao_radius}: give a positive distance"));
        }
        let ray_tracing = lanterna_scene::RayTracedLighting {
            // KHR_lights_punctual lights are points: hard shadows.
            shadows: args
                .shadows
                .then(lanterna_passes::shadows::ShadowSettings::default),
            ambient_occlusion: args.ao.then_some(
                lanterna_passes::ambient_occlusion::OcclusionSettings {
                    strata: args.ao_strata,
                    radius: ao_radius,
                    offset: [0.0, 0.0],
                },
            ),
        };
        let view = view
            .with_ray_tracing(ray_tracing)
            .with_tone_mapping(lanterna_passes::tonemap::ToneMapping {
                operator: args.tonemap,
                exposure: args.exposure,
            })
            .with_msaa(args.msaa);
        code.set(1);
        if args.window.window {
            // The model as a one-instance scene, orbited in a window.
            let scene = view.scene(&model, (args.width, args.height));
            let options = args.window.options("gltf-viewer", args.width, args.height);
            window::show_scene(&scene, &options).map_err(|e| e.to_string())?;
            return Ok(());
        }
        let ctx = lanterna::Context::with_desc(lanterna_app::program_context_desc())
            .map_err(|e| e.to_string())?;
        let image =
            render(&ctx, &model, &view, (args.width, args.height)).map_err(|e| e.to_string())?;
        let out = args.out.clone().unwrap_or_default();
        lanterna_app::finish(&ctx, &image, &out).map_err(|e| e.to_string())
    };
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gltf-viewer: {e}");
            std::process::ExitCode::from(code.get())
        }
    }
}
