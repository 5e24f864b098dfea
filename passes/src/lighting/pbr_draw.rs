//! Drawing a glTF material on the metallic–roughness pass: its uniform
//! buffer, and the declared draw with the pipeline state the material asks
//! for (culling unless double-sided, the winding a mirrored transform
//! flips, blending for BLEND).

use lanterna::graph::Draw;
use lanterna::{vk, Blend, Buffer, Context, Mesh, Result};

use super::forward::uniform;
use super::pbr::{EnvironmentLight, PbrLighting};
use super::pbr_material::{
    AlphaMode, Orientation, PbrMaterial, PbrMaterialBlock, PbrTextures, TextureSlot,
};

impl PbrLighting {
    /// A uniform buffer holding `material`'s block, for [`PbrLighting::draw`].
    pub fn material_buffer(&self, ctx: &Context, material: &PbrMaterial) -> Result<Buffer> {
        uniform(
            ctx,
            "gltf material",
            bytemuck::bytes_of(&PbrMaterialBlock::from(material)),
        )
    }

    /// The declared draw of `mesh` with `material` (whose block is in
    /// `material_buffer`). Add it to a graphics pass with a depth
    /// attachment.
    ///
    /// - **Vertex inputs** (`shaders/glsl/gltf.vert`): binding 0 per vertex,
    ///   [`GltfVertex`](super::GltfVertex): `vec3 inPosition` (location 0), `vec3 inNormal`
    ///   (1), `vec4 inTangent` (2), `vec2 inUV0` (3), `vec2 inUV1` (4),
    ///   `vec4 inColor` (5); binding 1 per instance,
    ///   [`Instance`](super::Instance): `vec3 inOffset` (6), `float
    ///   inScale` (7), `vec4 inRotation` (8).
    /// - **Culling and winding:** back faces culled, front faces
    ///   counter-clockwise (clockwise when `orientation.mirrored`); a
    ///   `double_sided` material culls nothing and lights back faces from
    ///   behind. The returned [`Draw`]'s `.cull(..)` / `.front_face(..)`
    ///   override either.
    /// - **Blending:** BLEND blends "over" and writes no depth; MASK
    ///   discards below the cutoff (alpha-to-coverage when the material
    ///   asks). Unused texture slots bind 1×1 white images.
    #[allow(clippy::too_many_arguments)]
    pub fn draw<'a>(
        &'a self,
        mesh: &'a Mesh,
        scene: &'a Buffer,
        material: &PbrMaterial,
        material_buffer: &'a Buffer,
        textures: &PbrTextures<'a>,
        light: EnvironmentLight<'a>,
        orientation: Orientation,
    ) -> Draw<'a> {
        // The extensions' shader only for the materials that use one: the
        // smaller shader compiles and runs faster.
        let extended = material.uses_extensions();
        // Traced light describes the nearest opaque surface of a pixel:
        // not a blended or transmissive one drawn over it.
        let see_through = material.alpha == AlphaMode::Blend || material.transmission > 0.0;
        let traced = light.traced.filter(|_| !see_through);
        let fragment = match (traced.is_some(), extended) {
            (true, e) => &self.gltf_traced[usize::from(e)],
            (false, true) => &self.gltf_fragment_extended,
            (false, false) => &self.gltf_fragment,
        };
        let mut draw = Draw::new(&self.gltf_vertex, fragment, mesh)
            .buffer("scene", scene)
            .buffer("material", material_buffer);
        if let Some(t) = traced {
            draw = match t.occlusion {
                Some(h) => draw.texture("tracedOcclusion", h),
                None => draw.external_image("tracedOcclusion", &self.white),
            };
            draw = match t.visibility {
                Some(v) => draw
                    .texture("tracedVisibility", v.low)
                    .texture("tracedVisibility2", v.high),
                // White: every light reaches every pixel.
                None => draw
                    .external_image("tracedVisibility", &self.white)
                    .external_image("tracedVisibility2", &self.white),
            };
        }
        let mut draw = self.environment_bindings(draw, material, light, extended);
        let slots = if extended {
            &TextureSlot::ALL[..]
        } else {
            &TextureSlot::ALL[..TextureSlot::CORE]
        };
        for &s in slots {
            let (image, sampler) = match textures.slots[s as usize] {
                Some((i, sm)) if material.textures[s as usize].is_some() => (i, sm),
                _ => (&self.white, &self.linear),
            };
            draw = draw
                .external_image(s.texture_name(), image)
                .sampler(s.sampler_name(), sampler);
        }
        if !material.double_sided {
            draw = draw.cull(vk::CullModeFlags::BACK);
        }
        if orientation.mirrored {
            draw = draw.front_face(vk::FrontFace::CLOCKWISE);
        }
        match material.alpha {
            AlphaMode::Blend => draw = draw.blend(Blend::Alpha),
            // Cut-out edges smoothed under MSAA.
            AlphaMode::Mask(_) if material.alpha_to_coverage => draw = draw.alpha_to_coverage(true),
            AlphaMode::Mask(_) => {}
            AlphaMode::Opaque => {}
        }
        draw
    }

    /// The draw of `mesh`'s surfaces for the ray-traced passes
    /// (`gltf_surface.frag`): world positions (w = 1) into colour
    /// attachment 0 and normals turned toward the eye into 1, culled and
    /// wound as [`PbrLighting::draw`] culls and winds `material`. Add it to
    /// a pass with two float colour attachments and a depth attachment.
    pub fn surface_draw<'a>(
        &'a self,
        mesh: &'a Mesh,
        scene: &'a Buffer,
        material: &PbrMaterial,
        orientation: Orientation,
    ) -> Draw<'a> {
        let mut draw =
            Draw::new(&self.gltf_vertex, &self.gltf_surface, mesh).buffer("scene", scene);
        if !material.double_sided {
            draw = draw.cull(vk::CullModeFlags::BACK);
        }
        if orientation.mirrored {
            draw = draw.front_face(vk::FrontFace::CLOCKWISE);
        }
        draw
    }

    /// The bindings every glTF draw shares besides its material: the
    /// environment's images, the split-sum table and the linear sampler;
    /// with the extensions' shader, the scene behind transmissive
    /// surfaces and the sheen table.
    pub(super) fn environment_bindings<'a>(
        &'a self,
        draw: Draw<'a>,
        material: &PbrMaterial,
        light: EnvironmentLight<'a>,
        extended: bool,
    ) -> Draw<'a> {
        let mut draw = draw
            .external_image("irradiance", light.irradiance.unwrap_or(&self.black_cube))
            .external_image("prefiltered", light.prefiltered.unwrap_or(&self.black_cube))
            .external_image("splitSum", &self.table)
            .sampler("linear", &self.linear);
        if extended {
            // What a transmissive surface sees through itself: the scene
            // drawn before it (white where there is none: nothing samples
            // it then).
            draw = match light.transmitted {
                Some(scene) if material.transmission > 0.0 => draw.texture("transmitted", scene),
                _ => draw.external_image("transmitted", &self.white),
            };
            draw = draw
                .external_image("sheenAlbedo", &self.sheen_table)
                .external_image(
                    "sheenEnvironment",
                    // Without a Charlie-filtered cube (maps made without
                    // one), the GGX-prefiltered environment stands in:
                    // the sheen's light approximated, never black.
                    light
                        .sheen
                        .or(light.prefiltered)
                        .unwrap_or(&self.black_cube),
                );
        }
        draw
    }
}
