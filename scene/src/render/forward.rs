//! The scene's forward drawing: one pass that clears and draws everything
//! or, when a glTF primitive is transmissive (KHR_materials_transmission),
//! the Khronos renderer's two steps. First what a transmissive surface
//! sees through: the sky, the scene-file meshes and the opaque and masked
//! primitives that are not transmissive. Then a mipmapped copy of that
//! picture. Then, over the same colour and depth, the transmissive and
//! blended primitives, sampling the copy.

use lanterna::graph::{
    Access, DepthLoad, Draw, ImageHandle, ImageInfo, ImageRange, LoadOp, PassBuilder, RenderGraph,
};
use lanterna::vk;
use lanterna_passes::lighting::{EnvironmentLight, ForwardObject, MaterialTextures};
use lanterna_passes::mip_chain;

use super::SceneRenderer;
use crate::gpu_model::DrawSet;

/// A forward pass named `name` drawing into `color` (through the
/// multisampled `msaa`, resolved into `color`, when given) and `depth`.
fn forward_pass<'g, 'a>(
    g: &'g mut RenderGraph<'a>,
    name: &str,
    (color, msaa, depth): (ImageHandle, Option<ImageHandle>, ImageHandle),
    load: LoadOp,
    depth_load: DepthLoad,
) -> PassBuilder<'g, 'a> {
    match msaa {
        Some(ms) => g.add_pass(name).write_color_resolved(ms, load, color),
        None => g.add_pass(name).write_color(color, load),
    }
    .depth(depth, depth_load)
}

impl SceneRenderer {
    /// The forward pass of [`SceneRenderer::declare`], into `color` (with
    /// MSAA: into a multisampled transient resolved into `color`), in two
    /// steps when something is transmissive.
    pub(super) fn declare_forward<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        slot: usize,
        color: ImageHandle,
    ) -> ImageHandle {
        let scene = &self.uniforms[slot % self.uniforms.len()];
        let (w, h) = g.image_extent(color);
        let n = self.msaa;
        let depth_info = ImageInfo::new_2d(vk::Format::D32_SFLOAT, w, h).with_samples(n);
        let depth = g.image("depth", depth_info);
        let format = g.image_info(color).map(|info| info.format);
        let msaa = match format {
            Some(f) if n > 1 => {
                Some(g.image("color msaa", ImageInfo::new_2d(f, w, h).with_samples(n)))
            }
            _ => None,
        };
        let targets = (color, msaa, depth);
        // Ray-traced light first: surfaces, shadows, occlusion.
        let eye = self.eye.get();
        let traced = match (&self.traced, &self.gltf) {
            (Some(t), Some(gl)) => match t.declare(g, gl, (slot, scene, eye), (w, h), self.still())
            {
                Ok(light) => Some(light),
                Err(e) => {
                    // Unreachable: the settings were checked with the scene.
                    log::error!("ray-traced light: {e}");
                    None
                }
            },
            _ => None,
        };
        let clear = LoadOp::Clear([0.0, 0.0, 0.0, 1.0]);
        let mut pass = forward_pass(g, "forward", targets, clear, DepthLoad::Clear(1.0));
        for draw in self.forward_draws(slot) {
            pass = pass.draw(draw);
        }
        let Some(gl) = &self.gltf else { return depth };
        let light = EnvironmentLight {
            irradiance: self.irradiance.as_deref(),
            prefiltered: self.maps.as_ref().map(|m| &m.prefiltered),
            sheen: self.maps.as_ref().and_then(|m| m.sheen.as_ref()),
            transmitted: None,
            traced,
        };
        let (Some(format), true) = (format, gl.has_transmission()) else {
            pass = gl.bind(pass);
            for draw in gl.draws(slot, scene, light, eye, DrawSet::All) {
                pass = pass.draw(draw);
            }
            return depth;
        };
        pass = gl.bind(pass);
        for draw in gl.draws(slot, scene, light, eye, DrawSet::BeforeTransmission) {
            pass = pass.draw(draw);
        }
        // The picture so far, with every mip level (a rough surface sees
        // it blurred).
        let info = ImageInfo::new_2d(format, w, h).mips(mip_chain::full_levels(w, h));
        let behind = g.image("behind transmission", info);
        g.add_transfer_pass("behind transmission")
            .copy_src(color)
            .access(behind, Access::TransferDst, Some(ImageRange::mip(0, &info)))
            .record(move |cx| {
                let (from, to) = (cx.image(color)?, cx.image(behind)?);
                cx.commands()?.blit_image(from, to)
            });
        mip_chain::declare(g, behind);
        let mut pass = forward_pass(
            g,
            "forward transmission",
            targets,
            LoadOp::Load,
            DepthLoad::Load,
        );
        let light = EnvironmentLight {
            transmitted: Some(behind),
            ..light
        };
        pass = gl.bind(pass);
        for draw in gl.draws(slot, scene, light, eye, DrawSet::Transmission) {
            pass = pass.draw(draw);
        }
        depth
    }

    /// This frame's number among the frames in a row with its camera (0
    /// when it moved, or the scene is animated), counting this one.
    fn still(&self) -> u32 {
        let (camera, frames) = self.still.get();
        let view_proj = self.view_proj.get();
        let frame = if camera == view_proj && !self.is_animated() {
            frames
        } else {
            0
        };
        self.still.set((view_proj, frame.saturating_add(1)));
        frame
    }

    /// The sky's and the scene-file meshes' draws of frame slot `slot`
    /// (the forward pass's, before the glTF primitives).
    fn forward_draws(&self, slot: usize) -> Vec<Draw<'_>> {
        let scene = &self.uniforms[slot % self.uniforms.len()];
        let mut draws = Vec::new();
        if let (Some(sky), Some(maps)) = (&self.skybox, &self.maps) {
            draws.push(sky.draw(&maps.sky, self.view_proj.get(), self.eye.get()));
        }
        for p in &self.prepared {
            let mut o = ForwardObject::new(&p.mesh, &p.material);
            if let Some(v) = &p.variant {
                o = o.variant(v);
            }
            if let Some((d, e)) = &p.textures {
                o = o.textures(MaterialTextures {
                    diffuse: d.as_ref(),
                    emission: e.as_ref(),
                    normal: None,
                    sampler: &self.sampler,
                });
            }
            draws.push(
                self.forward
                    .object_draw(&o, scene, self.irradiance.as_deref()),
            );
        }
        draws
    }

    /// Adds the whole scene's draws of frame slot `slot` to `pass`, a pass
    /// the application declared with its own colour and depth attachments
    /// (and sample count): the sky, the scene-file meshes, the glTF
    /// primitives, the blended ones last, farthest first. Within one pass
    /// a transmissive primitive sees nothing behind it (black), and no
    /// tone map is applied: [`SceneRenderer::declare`] does both.
    pub fn declare_into<'g, 'a>(
        &'a self,
        mut pass: PassBuilder<'g, 'a>,
        slot: usize,
    ) -> PassBuilder<'g, 'a> {
        for draw in self.forward_draws(slot) {
            pass = pass.draw(draw);
        }
        if let Some(gl) = &self.gltf {
            // Ray-traced light needs passes of its own before: not in
            // the application's pass.
            let light = EnvironmentLight {
                irradiance: self.irradiance.as_deref(),
                prefiltered: self.maps.as_ref().map(|m| &m.prefiltered),
                sheen: self.maps.as_ref().and_then(|m| m.sheen.as_ref()),
                transmitted: None,
                traced: None,
            };
            let scene = &self.uniforms[slot % self.uniforms.len()];
            pass = gl.bind(pass);
            for draw in gl.draws(slot, scene, light, self.eye.get(), DrawSet::All) {
                pass = pass.draw(draw);
            }
        }
        pass
    }
}
