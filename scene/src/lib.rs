//! `lanterna-scene`: what an application draws — scenes (camera, lights,
//! ambient model, materials, meshes, instances) from TOML scene files or
//! glTF 2.0 files ([`gltf_model`]), and [`SceneRenderer`], which draws one
//! with the lighting passes on the render graph.
//!
//! ```no_run
//! let scene = lanterna_scene::load(std::path::Path::new("samples/scenes/emission.toml"))?;
//! let ctx = lanterna::Context::new()?;
//! let image = lanterna_scene::render(&ctx, &scene)?;
//! image.save("emission.png")?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Scene files: a TOML description of camera, lights, ambient model,
//! environment, materials, meshes and instances, checked whole before
//! anything is rendered. Every error names the file, the line and the
//! column, and says what was expected.
//!
//! ```toml
//! [output]
//! width = 256
//! height = 192
//!
//! [camera]
//! eye = [0, 2, 5]
//! target = [0, 0.4, 0]
//!
//! [ambient]
//! model = "hemispheric"
//! up = [0.6, 0.7, 1.0]
//! down = [0.3, 0.2, 0.1]
//!
//! [materials.red]
//! diffuse = [0.8, 0.3, 0.2]
//!
//! [materials.gold]            # glTF's metallic–roughness instead of Phong
//! model = "pbr"
//! base_color = [0.9, 0.6, 0.2]
//! metallic = 1.0              # 0 to 1; default 0
//! roughness = 0.4             # 0 to 1; default 0.5
//!
//! [meshes.ball]
//! shape = "sphere"
//!
//! [[instances]]
//! mesh = "ball"
//! material = "red"
//! translation = [0, 0.5, 0]   # default 0
//! rotation = [0, 30, 0]       # degrees about X, then Y, then Z; default 0
//! scale = 1.5                 # uniform; default 1
//! ```

#![warn(missing_docs)]

mod budget;
mod check;
mod check_objects;
mod check_text;
mod check_view;
mod checker;
pub mod format;
pub mod gltf_model;
pub mod gpu_model;
pub mod model_acceleration;
pub mod packed_model;
mod render;
pub mod view;

use std::collections::BTreeMap;
use std::path::PathBuf;

use lanterna::glam::{Mat4, Vec3};
use lanterna_passes::ibl::Environment;
use lanterna_passes::lighting::{Ambient, Instance, Light, Material};

pub use budget::SceneBudget;
pub use check::{load, load_sized, parse};
pub use check_objects::POSITION_LIMIT;
pub use gpu_model::{GpuModel, GpuModelOptions, ModelFrame};
pub use packed_model::PackedModel;
pub use render::{
    render, render_frames, render_frames_with, render_shaded, FilteredEnvironment,
    RayTracedLighting, RenderStats, SceneRenderer, FRAMES_IN_FLIGHT, MAX_VARIANTS,
};

/// A scene file that cannot be used, with where and why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", self.describe())]
pub struct SceneError {
    /// The file.
    pub file: PathBuf,
    /// 1-based line (0 when the error has no position, e.g. a missing file).
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// What is wrong and what was expected.
    pub message: String,
}

impl SceneError {
    fn describe(&self) -> String {
        if self.line == 0 {
            format!("{}: {}", self.file.display(), self.message)
        } else {
            format!(
                "{}:{}:{}: {}",
                self.file.display(),
                self.line,
                self.column,
                self.message
            )
        }
    }
}

/// The ambient model with its environment work done.
#[derive(Debug, Clone)]
pub enum AmbientModel {
    /// Constant, hemispheric or SH1: the plain model.
    Plain(Ambient),
    /// SH order 2 from this environment (projected on the GPU at render).
    Sh2(Environment),
    /// The irradiance cubemap of this environment (filtered at render).
    Cubemap(Environment),
    /// The irradiance cubemap, prefiltered maps and sky of an environment
    /// filtered once ([`FilteredEnvironment`]) for any number of
    /// scenes on its context.
    Filtered(std::sync::Arc<render::FilteredEnvironment>),
}

/// A mesh to build.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MeshShape {
    /// `uv_sphere(radius, segments, rings)`.
    Sphere {
        /// Radius.
        radius: f32,
        /// Segments.
        segments: u32,
        /// Rings.
        rings: u32,
    },
    /// `plane(size, 0)`.
    Plane {
        /// Side.
        size: f32,
    },
    /// `cube(size)`.
    Cube {
        /// Side.
        size: f32,
    },
    /// `torus(major, minor, segments, sides)`.
    Torus {
        /// Ring radius.
        major: f32,
        /// Tube radius.
        minor: f32,
        /// Around the ring.
        segments: u32,
        /// Around the tube.
        sides: u32,
    },
}

/// A scene mesh: procedural, or a loaded glTF model.
#[derive(Debug, Clone)]
pub enum SceneMesh {
    /// Generated at render.
    Shape(MeshShape),
    /// Loaded (and checked) when the scene was read.
    Gltf(gltf_model::Model),
}

/// A checked scene, ready to render.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Width and height.
    pub size: (u32, u32),
    /// The camera the view comes from (a window's orbit camera starts here).
    pub camera: Camera,
    /// Eye position.
    pub eye: Vec3,
    /// World to clip.
    pub view_proj: Mat4,
    /// Lights.
    pub lights: Vec<Light>,
    /// Ambient model.
    pub ambient: AmbientModel,
    /// Phong and Blinn–Phong materials by name.
    pub materials: BTreeMap<String, Material>,
    /// Metallic–roughness materials (`model = "pbr"`) by name.
    pub pbr_materials: BTreeMap<String, lanterna_passes::lighting::PbrMaterial>,
    /// Meshes by name.
    pub meshes: BTreeMap<String, SceneMesh>,
    /// (mesh, material, transform) of every instance; no material: the
    /// glTF file's own.
    pub instances: Vec<(String, Option<String>, Instance)>,
    /// The image is sRGB-encoded, as a viewer shows glTF models (`true` for
    /// [`view::View::scene`]); `false`: the linear values as they are, as
    /// docs/lighting.md's tests compare them (scene files).
    pub srgb: bool,
    /// The environment (of the sh2 or cubemap ambient model) is drawn
    /// behind the scene.
    pub background: bool,
    /// Tone mapping and exposure of the radiance (none: the radiance
    /// clamped, drawn straight into the output).
    pub tone_mapping: lanterna_passes::tonemap::ToneMapping,
    /// Samples a pixel (MSAA): 1 (none), 2, 4 or 8; the renderer uses the
    /// most the device supports up to it.
    pub msaa: u32,
    /// Ray-traced shadows and ambient occlusion (none by default).
    pub ray_tracing: RayTracedLighting,
}

impl Scene {
    /// What the scene's glTF meshes use that is not rendered, one line each
    /// (their [`gltf_model::Model::warnings`]): what a program prints once.
    pub fn warnings(&self) -> Vec<String> {
        self.meshes
            .values()
            .filter_map(|m| match m {
                SceneMesh::Gltf(model) => Some(model.warnings.iter().cloned()),
                SceneMesh::Shape(_) => None,
            })
            .flatten()
            .collect()
    }
}

/// A right-handed perspective camera in Vulkan clip space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// Up vector.
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub fov_degrees: f32,
    /// Near plane distance.
    pub near: f32,
    /// Far plane distance.
    pub far: f32,
}

impl Camera {
    /// World to clip for an image of this width/height ratio.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        use lanterna::glam::camera::rh::{proj::vulkan, view};
        vulkan::perspective(self.fov_degrees.to_radians(), aspect, self.near, self.far)
            * view::look_at_mat4(self.eye, self.target, self.up)
    }
}
