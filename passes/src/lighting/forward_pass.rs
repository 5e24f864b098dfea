//! The forward lighting pass in the passes' one shape: made once with
//! [`ForwardLighting::new`], declared into each frame's graph with
//! [`ForwardLighting::declare`] — handles in, the lit image out.

use lanterna::graph::{DepthLoad, Draw, ImageHandle, ImageInfo, LoadOp, RenderGraph};
use lanterna::Mesh;
use lanterna::{vk, Buffer, Image};

use super::forward::{ForwardLighting, ForwardVariant, MaterialTextures};

/// One thing the forward pass draws: a mesh (with an instance binding),
/// its material uniform, and how to shade it.
#[derive(Debug, Clone, Copy)]
pub struct ForwardObject<'a> {
    /// The mesh, with an [`Instance`](super::Instance) binding.
    pub mesh: &'a Mesh,
    /// Its [`MaterialUniform`](super::MaterialUniform) buffer.
    pub material: &'a Buffer,
    /// The variant specialized for it; `None`: the generic shaders.
    pub variant: Option<&'a ForwardVariant>,
    /// Its textures, for meshes of [`TangentVertex`](super::TangentVertex).
    pub textures: Option<MaterialTextures<'a>>,
}

impl<'a> ForwardObject<'a> {
    /// `mesh` with `material`, drawn with the generic shaders.
    pub fn new(mesh: &'a Mesh, material: &'a Buffer) -> Self {
        ForwardObject {
            mesh,
            material,
            variant: None,
            textures: None,
        }
    }

    /// Shaded by `variant`.
    pub fn variant(self, variant: &'a ForwardVariant) -> Self {
        ForwardObject {
            variant: Some(variant),
            ..self
        }
    }

    /// With these textures.
    pub fn textures(self, textures: MaterialTextures<'a>) -> Self {
        ForwardObject {
            textures: Some(textures),
            ..self
        }
    }
}

/// What one frame's forward pass takes.
#[derive(Debug, Clone)]
pub struct ForwardInputs<'a> {
    /// The image lit into (any 8-bit UNORM colour image, a swapchain
    /// image included); cleared to `clear` first.
    pub color: ImageHandle,
    /// The clear colour.
    pub clear: [f32; 4],
    /// The [`SceneUniform`](super::SceneUniform) buffer: camera, lights,
    /// ambient model.
    pub scene: &'a Buffer,
    /// The irradiance cubemap of the cubemap ambient model.
    pub irradiance: Option<&'a Image>,
    /// What is drawn, in order.
    pub objects: Vec<ForwardObject<'a>>,
}

impl ForwardLighting {
    /// The declared draw of one object (its variant, textures and the
    /// scene's irradiance cubemap, when given), back faces culled: what
    /// [`ForwardLighting::declare`] adds to its pass, for a pass of one's own.
    pub fn object_draw<'a>(
        &'a self,
        o: &ForwardObject<'a>,
        scene: &'a Buffer,
        irradiance: Option<&'a Image>,
    ) -> Draw<'a> {
        match (o.variant, o.textures, irradiance) {
            (Some(v), t, irradiance) => {
                self.draw_variant(v, o.mesh, scene, o.material, irradiance, t)
            }
            (None, Some(t), _) => self.draw_textured(o.mesh, scene, o.material, t),
            (None, None, Some(cube)) => self.draw_with_irradiance(o.mesh, scene, o.material, cube),
            (None, None, None) => self.draw(o.mesh, scene, o.material),
        }
    }

    /// Declares the forward pass into `graph`: a `D32_SFLOAT` depth buffer
    /// of `inputs.color`'s size (cleared to 1), every object drawn with
    /// back faces culled. Returns the lit image (`inputs.color`).
    pub fn declare<'a>(
        &'a self,
        graph: &mut RenderGraph<'a>,
        inputs: ForwardInputs<'a>,
    ) -> ImageHandle {
        let (w, h) = graph.image_extent(inputs.color);
        let depth = graph.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, w, h));
        let mut pass = graph
            .add_pass("forward")
            .write_color(inputs.color, LoadOp::Clear(inputs.clear))
            .depth(depth, DepthLoad::Clear(1.0));
        for o in &inputs.objects {
            pass = pass.draw(self.object_draw(o, inputs.scene, inputs.irradiance));
        }
        inputs.color
    }
}
