//! The samples' and the lanterna command's tests: one binary, one module a
//! subject. Two stay binaries of their own: `alloc_bounds` (it installs a
//! counting global allocator) and `present_api` (winit allows one event
//! loop per process).

mod baseline;
mod common;
mod fuzz_inputs;
mod gltf;
mod reflect_cli;
mod scene_files;
mod window;
