//! Lanterna's passes, built on the safe API of the `lanterna` crate: the
//! lighting passes ([`lighting`]: docs/lighting.md's equation forward and deferred,
//! generic or specialized for the scene), image-based lighting
//! ([`ibl`]: environments, SH projection, irradiance cubemaps), shapes,
//! the deferred sample frame, docs/scenes.md's lit-spheres, the draw-heavy
//! many-draws scene, and the debug triangle.
//!
//! ```
//! use lanterna::glam::{Mat4, Vec3};
//! use lanterna::prelude::*;
//! use lanterna::vk;
//! use lanterna_passes::lighting::{Ambient, ForwardLighting, Instance, Light, Material, SceneUniform};
//! use lanterna_passes::shapes::uv_sphere;
//!
//! # fn main() -> lanterna::Result<()> {
//! let ctx = Context::new()?;
//! let forward = ForwardLighting::new(&ctx)?;
//! let (vertices, indices) = uv_sphere(0.8, 32, 16);
//! let sphere = Mesh::new(&ctx, "sphere", &vertices, Some(&Indices::U32(indices)), Topology::TRIANGLE_LIST)?
//!     .with_instances(&ctx, "one", &[Instance::at(Vec3::ZERO)])?;
//! let lights = [Light::Directional { toward: Vec3::new(0.3, 0.8, 0.5), color: Vec3::ONE }];
//! let ambient = Ambient::Constant(Vec3::splat(0.1));
//! let material = Material::diffuse(Vec3::new(0.8, 0.3, 0.2));
//! let eye = Vec3::new(0.0, 0.0, 3.0);
//! let view_proj = lanterna::glam::camera::rh::proj::vulkan::perspective(1.0, 1.0, 0.1, 10.0)
//!     * lanterna::glam::camera::rh::view::look_at_mat4(eye, Vec3::ZERO, Vec3::Y);
//! let scene = forward.scene_buffer(&ctx, &SceneUniform::new(view_proj, eye, &lights, &ambient)?)?;
//! let material_buffer = forward.material_buffer(&ctx, &material)?;
//! // The variant compiled for this scene and material (the generic
//! // `forward.draw` takes any).
//! let variant = forward.specialize(&ctx, &lights, &ambient, &material, None)?;
//!
//! let mut runner = GraphRunner::new(&ctx)?;
//! let mut g = RenderGraph::new();
//! let color = g.image("color", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 64, 64));
//! let depth = g.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, 64, 64));
//! g.add_pass("forward")
//!     .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
//!     .depth(depth, DepthLoad::Clear(1.0))
//!     .draw(forward.draw_variant(&variant, &sphere, &scene, &material_buffer, None, None));
//! g.output(color, Output::Readback);
//! let image = runner.run(g)?.rgba8(color)?;
//! assert_ne!(image.get_pixel(32, 32).0, [0, 0, 0, 255]); // the lit sphere
//! assert_eq!(image.get_pixel(1, 1).0, [0, 0, 0, 255]); // the clear colour
//! # let _ = Mat4::IDENTITY;
//! # Ok(())
//! # }
//! ```

#![warn(missing_docs)]

pub mod ambient_occlusion;
pub mod culling;
pub mod deferred;
pub mod draw_set;
pub mod ibl;
pub mod lighting;
pub mod lit_spheres;
pub mod many_draws;
pub mod mip_chain;
pub mod occlusion;
pub mod prefilter;
mod radiance_clamp;
mod ray_query;
pub mod shadows;
pub mod shapes;
pub mod skybox;
pub mod temporal;
pub mod tonemap;
pub mod traced_meshes;
pub mod triangle;

pub use deferred::Deferred;
pub use triangle::{ColorVertex, TrianglePass, TRIANGLE_VERTICES};
