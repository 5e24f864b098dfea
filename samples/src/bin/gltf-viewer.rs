//! Lesson: glTF models. A glTF 2.0 file's meshes, node transforms and
//! materials (mapped onto SPEC.md's: base color → m_D, emissive → m_E,
//! roughness → m_S and γ) rendered with the forward lighting pass; one
//! pipeline per vertex format, derived by reflection. Without `--model`, a
//! demo model (two spheres) is written next to the output and shown.
//!
//! `cargo run -p lanterna-samples --bin gltf-viewer -- --out out/gltf-viewer.png [--model FILE.gltf]`

use std::path::PathBuf;

use clap::Parser;
use lanterna_samples::gltf_model::{load, render, write_demo_model, View};

#[derive(Parser)]
struct Args {
    /// Where to write the PNG.
    #[arg(long, short = 'o')]
    out: PathBuf,
    /// The glTF (.gltf or .glb) to show.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Width.
    #[arg(long, default_value_t = 640)]
    width: u32,
    /// Height.
    #[arg(long, default_value_t = 400)]
    height: u32,
}

fn main() -> std::process::ExitCode {
    let args = Args::parse();
    let _ = env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn"))
        .try_init();
    let run = || -> Result<(), String> {
        let path = match &args.model {
            Some(p) => p.clone(),
            None => {
                let p = args.out.with_extension("gltf");
                write_demo_model(&p).map_err(|e| format!("{}: {e}", p.display()))?;
                p
            }
        };
        // Loading checks the whole file before anything touches the device.
        let model = load(&path).map_err(|e| e.to_string())?;
        let ctx = lanterna::Context::new().map_err(|e| e.to_string())?;
        let view = View::framing(&model, args.width, args.height);
        let image =
            render(&ctx, &model, &view, (args.width, args.height)).map_err(|e| e.to_string())?;
        lanterna_samples::finish(&ctx, &image, &args.out).map_err(|e| e.to_string())
    };
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gltf-viewer: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
