//! The background: the environment's sky cube drawn behind everything, one
//! triangle covering the target just in front of the far plane, depth not
//! written, each pixel the environment along its view ray.

use lanterna::glam::{Mat4, Vec3};
use lanterna::graph::Draw;
use lanterna::{Context, Image, Mesh, Result, Sampler, SamplerDesc, ShaderModule, Topology};

/// The skybox's shaders, sampler and three-vertex procedural mesh.
#[derive(Debug)]
pub struct Skybox {
    vertex: ShaderModule,
    fragment: ShaderModule,
    linear: Sampler,
    triangle: Mesh,
}

impl Skybox {
    /// Loads the shaders.
    pub fn new(ctx: &Context) -> Result<Self> {
        Ok(Skybox {
            vertex: ShaderModule::new(ctx, "skybox.vert", lanterna_shaders::SKYBOX_VERT)?,
            fragment: ShaderModule::new(ctx, "skybox.frag", lanterna_shaders::SKYBOX_FRAG)?,
            linear: Sampler::new(ctx, SamplerDesc::LINEAR_CLAMP)?,
            triangle: Mesh::procedural(3, Topology::TRIANGLE_LIST),
        })
    }

    /// The draw of `sky` (a sampled cube) behind a camera with `view_proj`
    /// at `eye`; draw it first in a pass with a depth buffer cleared to 1.
    pub fn draw<'a>(&'a self, sky: &'a Image, view_proj: Mat4, eye: Vec3) -> Draw<'a> {
        let mut push: Vec<u8> = Vec::with_capacity(80);
        for f in view_proj.inverse().to_cols_array() {
            push.extend(f.to_le_bytes());
        }
        for f in [eye.x, eye.y, eye.z, 1.0] {
            push.extend(f.to_le_bytes());
        }
        Draw::new(&self.vertex, &self.fragment, &self.triangle)
            .external_image("environment", sky)
            .sampler("linear", &self.linear)
            .push_constants(&push)
            .depth_write(false)
    }
}
