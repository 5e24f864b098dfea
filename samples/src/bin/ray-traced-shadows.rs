//! Lesson: ray-traced shadows. See samples/scenes/ray-traced-shadows.toml,
//! whose comments carry the lesson (a sun, a point light and a spot over
//! two balls and a ring, each light's shadow traced, the ambient term
//! occluded); this program only renders it. Change the file and run
//! again, or keep it open and watch each save (`-- --window --watch`):
//!
//! `cargo run -p lanterna-samples --bin ray-traced-shadows -- --out out/ray-traced-shadows.png`

fn main() -> std::process::ExitCode {
    lanterna_app::run_scene_sample(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/ray-traced-shadows.toml"
    ))
}
