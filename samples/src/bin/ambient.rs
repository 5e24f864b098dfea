//! Lesson: see samples/scenes/ambient.toml, whose comments carry the lesson;
//! this program only renders it. Change the file and run again, or keep
//! it open and watch each save (`-- --window --watch`):
//!
//! `cargo run -p lanterna-samples --bin ambient -- --out out/ambient.png`

fn main() -> std::process::ExitCode {
    lanterna_app::run_scene_sample(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/ambient.toml"))
}
