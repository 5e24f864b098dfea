//! The lighting passes: docs/lighting.md's direct light (Lambert + Phong or
//! Blinn–Phong) + ambient (constant, hemispheric, spherical harmonics of
//! order 1 and 2, irradiance cubemap) + emission, on the GPU ([`forward`],
//! [`deferred`]) and on the CPU ([`equations`]) for tests.

pub mod deferred;
pub mod equations;
pub mod forward;
mod forward_pass;
pub mod pbr;
pub mod pbr_bindless;
mod pbr_draw;
pub mod pbr_equations;
pub mod pbr_material;
mod texture_slot;
pub mod variant;

pub use deferred::{DeferredLighting, DeferredVariant, Lit, PointLight, Traced, MAX_POINT_LIGHTS};
pub use forward::{
    ForwardLighting, ForwardVariant, Instance, MaterialTextures, MaterialUniform, SceneUniform,
    TangentVertex, MAX_LIGHTS,
};
pub use forward_pass::{ForwardInputs, ForwardObject};
pub use pbr::{EnvironmentLight, PbrLighting, TracedLight};
pub use pbr_bindless::{BindlessMaterial, BindlessMaterials, ObjectRow};
pub use pbr_equations::PbrSurface;
pub use pbr_material::{
    AlphaMode, GltfVertex, Orientation, PbrMaterial, PbrTextures, TextureSlot, TextureUse,
};
pub use variant::TextureSet;

/// Which shaders a lighting pass draws with: both compute docs/lighting.md's
/// equation (tests hold them within 1/255 of each other).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shading {
    /// One shader for every scene: lights, ambient model and material read
    /// from uniform buffers, so they may change every frame.
    Generic,
    /// Shaders compiled for the scene's lights, ambient model and (forward)
    /// material, which they hold as constants; several times cheaper per
    /// pixel. A change of lights or material needs another variant.
    #[default]
    Specialized,
}
pub use equations::{Ambient, Light, Material, PackedLight, Specular};

/// A 1×1 black cubemap in `SHADER_READ_ONLY_OPTIMAL`: what the lighting
/// shaders sample when the scene's ambient model is not the cubemap (their
/// cubemap binding is statically used, so something must be bound).
pub(crate) fn black_cube(ctx: &lanterna::Context) -> lanterna::Result<lanterna::Image> {
    use lanterna::{vk, Image, ImageDesc, ResourceState};
    let cube = Image::new(
        ctx,
        &ImageDesc::new_cube(
            "black cube",
            vk::Format::R8G8B8A8_UNORM,
            1,
            vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
        ),
    )?;
    ctx.submit(|rec| {
        let dst = ResourceState {
            layout: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            stage: vk::PipelineStageFlags2::CLEAR,
            access: vk::AccessFlags2::TRANSFER_WRITE,
        };
        rec.transition(&cube, ResourceState::UNDEFINED, dst);
        rec.clear_color_image(&cube, [0.0, 0.0, 0.0, 1.0]);
        rec.transition(&cube, dst, ResourceState::SHADER_READ);
        Ok(())
    })?;
    Ok(cube)
}
