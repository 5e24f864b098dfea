//! `lanterna-cli`: the `lanterna` command — `lanterna render SCENE.toml`,
//! `lanterna reflect FILE.spv`, `lanterna bench graph|lit-spheres|many-draws` — and the
//! pieces it is made of, for tests and benchmarks to call.
//!
//! ```no_run
//! let text = lanterna_cli::reflect_cmd::run(std::path::Path::new("shader.spv"), false)?;
//! println!("{text}");
//! # Ok::<(), String>(())
//! ```

#![warn(missing_docs)]

pub mod bench_graph;
pub mod bench_graph_sync;
pub mod bench_lit;
pub mod bench_load;
pub mod bench_many;
pub mod bench_rt;
pub mod bench_spec;
pub mod reflect_cmd;
