//! Lanterna's end-to-end tests: one binary (linking thirty took most of
//! ci/test's time), one module per subject. The release-mode soak test is a
//! binary of its own (`--test soak`).

mod caches;
mod context;
mod descriptors;
mod dispatch;
mod environment;
mod faults;
mod features;
mod fuzz_cases;
mod glsl;
mod graph_async;
mod graph_gpu;
mod graph_memory;
mod graph_plan;
mod graph_random;
mod graph_rules;
mod graph_verify;
mod history;
mod hot_reload;
mod ibl;
mod indirect;
mod lighting;
mod lighting_goldens;
mod lit_spheres;
mod many_draws;
mod mesh_formats;
mod msaa;
mod pbr;
mod pipeline_cache_file;
mod pipeline_errors;
mod pipelines;
mod profiling;
mod reflect_corpus;
mod reflection;
mod runner_lifetime;
mod shaders;
mod specialization;
mod specialization_glsl;
mod spirv_rules;
mod textures;
mod tonemap;
mod triangle;
mod truncation;
mod validation;
mod vertex_layout;
