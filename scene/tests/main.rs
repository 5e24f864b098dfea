//! lanterna-scene's tests: glTF import and rendering, and the in-tree fuzz
//! cases of scene and glTF files. `alloc_bounds` is a binary of its own
//! (it installs a counting global allocator).

mod conformance;
mod fuzz_inputs;
mod gltf;
mod gltf_bindless;
mod gltf_ext_textures;
mod gltf_features;
mod gltf_layer_combinations;
mod gltf_layers;
mod gltf_lights;
mod gltf_mutation;
mod gltf_primitives;
mod gltf_properties;
mod gltf_shading;
mod gltf_specular;
mod gltf_variants;
mod gpu_model;
mod hostile_data;
mod hostile_files;
mod hostile_gltf;
mod hostile_skins;
mod plan_mutations;
mod ray_traced_scene;
mod support;
