//! The lanterna command's tests, one binary: scene files through `lanterna
//! render`, `lanterna reflect`, the raw-ash baseline against Lanterna's
//! lit-spheres, and windows under Xvfb.

mod baseline;
mod exit_codes;
mod pbr_scenes;
mod reflect_cli;
mod scene_files;
mod window;
