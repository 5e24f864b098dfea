//! The metallic–roughness pass (docs/lighting.md, glTF 2.0 Appendix B and
//! the KHR_materials extensions): made once with [`PbrLighting::new`],
//! which computes the split-sum table on the GPU (a compute pass on the
//! graph). One material type, [`PbrMaterial`](super::PbrMaterial), in a
//! buffer from [`PbrLighting::material_buffer`], and one declared draw,
//! [`PbrLighting::draw`], added to a pass the caller declares; a glTF
//! model's draws come from `lanterna_scene::GpuModel`. The environment
//! term takes `E` and `S` from the scene's ambient model and the
//! prefiltered environment ([`EnvironmentLight`]).

use lanterna::graph::{Dispatch, GraphRunner, Output, RenderGraph};
use lanterna::{
    vk, Buffer, ComputePipeline, Context, Image, ImageDesc, ResourceState, Result, Sampler,
    SamplerDesc, ShaderModule,
};

use super::forward::{uniform, SceneUniform};
use super::pbr_equations::SPLIT_SUM_SAMPLES;

/// The environment's images a metallic–roughness draw samples: the
/// irradiance cubemap of the cubemap ambient model (`E`), and the
/// prefiltered environment (`S`; the scene uniform's
/// [`SceneUniform::with_prefiltered`](SceneUniform::with_prefiltered)
/// says how many levels it has). Absent ones bind a black cube.
#[derive(Debug, Clone, Copy, Default)]
pub struct EnvironmentLight<'a> {
    /// `E(n)` for the cubemap ambient model.
    pub irradiance: Option<&'a Image>,
    /// `S(r, ρ)`, from [`Prefilter`](crate::prefilter::Prefilter).
    pub prefiltered: Option<&'a Image>,
    /// The environment filtered with the Charlie distribution, the light
    /// a KHR_materials_sheen reflects ([`EnvironmentMaps::sheen`](crate::prefilter::EnvironmentMaps::sheen)).
    /// `None` with a `prefiltered` environment: that one stands in (the
    /// sheen's light approximated by the GGX lobe's).
    pub sheen: Option<&'a Image>,
    /// The scene drawn before the transmissive surfaces, mipmapped, the
    /// size of the target: what KHR_materials_transmission sees through
    /// (`None`: nothing is transmissive, or this is that first drawing).
    pub transmitted: Option<lanterna::graph::ImageHandle>,
    /// Ray-traced light at each pixel of the target, when the frame
    /// traces it: the opaque and masked surfaces then draw with the traced
    /// shader (blended and transmissive ones, whose pixel the images do not
    /// describe, without).
    pub traced: Option<TracedLight>,
}

/// What ray-traced passes found at each pixel of the target, read by the
/// glTF draws ([`EnvironmentLight::traced`]): an image absent is all light.
#[derive(Debug, Clone, Copy, Default)]
pub struct TracedLight {
    /// What of the ambient light reaches the surface, in r
    /// ([`AmbientOcclusion`](crate::ambient_occlusion::AmbientOcclusion)):
    /// it scales every image-based term, with the material's occlusion.
    pub occlusion: Option<lanterna::graph::ImageHandle>,
    /// What of each light reaches the surface
    /// ([`RayTracedShadows`](crate::shadows::RayTracedShadows)): a hidden
    /// light sends nothing.
    pub visibility: Option<crate::shadows::Visibility>,
}

/// The metallic–roughness forward pass and its split-sum table.
#[derive(Debug)]
pub struct PbrLighting {
    pub(super) gltf_vertex: ShaderModule,
    pub(super) gltf_fragment: ShaderModule,
    /// `gltf_extended.frag`: the KHR_materials extensions' shader.
    pub(super) gltf_fragment_extended: ShaderModule,
    /// `gltf_traced.frag` and `gltf_extended_traced.frag`: the two with
    /// ray-traced shadows and occlusion.
    pub(super) gltf_traced: [ShaderModule; 2],
    /// `gltf_surface.frag`: world positions and normals for the traced
    /// passes.
    pub(super) gltf_surface: ShaderModule,
    pub(super) table: Image,
    /// KHR_materials_sheen's lobe albedo ([`super::pbr_equations::sheen_albedo_table`]).
    pub(super) sheen_table: Image,
    pub(super) black_cube: Image,
    pub(super) white: Image,
    pub(super) linear: Sampler,
}

impl PbrLighting {
    /// The split-sum table's size (texels along `n·v` and along roughness).
    pub const TABLE_SIZE: u32 = 32;

    /// Loads the shaders and computes the split-sum table on the GPU
    /// ([`SPLIT_SUM_SAMPLES`] samples a texel), waiting for it.
    pub fn new(ctx: &Context) -> Result<Self> {
        let n = Self::TABLE_SIZE;
        let table = Image::new(
            ctx,
            &ImageDesc::new_2d(
                "split-sum table",
                vk::Format::R32G32B32A32_SFLOAT,
                n,
                n,
                vk::ImageUsageFlags::STORAGE
                    | vk::ImageUsageFlags::SAMPLED
                    | vk::ImageUsageFlags::TRANSFER_SRC,
            ),
        )?;
        let module = ShaderModule::new(ctx, "brdf_lut.comp", lanterna_shaders::BRDF_LUT_COMP)?;
        let pipeline = ComputePipeline::new(ctx, "split-sum table", &module)?;
        {
            let mut runner = GraphRunner::new(ctx)?;
            let mut g = RenderGraph::new();
            let h = g.import_image("split-sum table", &table, ResourceState::UNDEFINED);
            let push: Vec<u8> = [n, SPLIT_SUM_SAMPLES]
                .iter()
                .flat_map(|v| v.to_le_bytes())
                .collect();
            g.add_compute_pass("split-sum table").dispatch(
                Dispatch::new(&pipeline)
                    .storage_image("table", h)
                    .push_constants(&push)
                    .groups_for(n, n),
            );
            g.output(h, Output::Export(Some(ResourceState::SHADER_READ)));
            runner.run(g)?;
            runner.wait_idle()?;
        }
        Ok(PbrLighting {
            gltf_vertex: ShaderModule::new(ctx, "gltf.vert", lanterna_shaders::GLTF_VERT)?,
            gltf_fragment: ShaderModule::new(ctx, "gltf.frag", lanterna_shaders::GLTF_FRAG)?,
            gltf_fragment_extended: ShaderModule::new(
                ctx,
                "gltf_extended.frag",
                lanterna_shaders::GLTF_EXTENDED_FRAG,
            )?,
            gltf_traced: [
                ShaderModule::new(ctx, "gltf_traced.frag", lanterna_shaders::GLTF_TRACED_FRAG)?,
                ShaderModule::new(
                    ctx,
                    "gltf_extended_traced.frag",
                    lanterna_shaders::GLTF_EXTENDED_TRACED_FRAG,
                )?,
            ],
            gltf_surface: ShaderModule::new(
                ctx,
                "gltf_surface.frag",
                lanterna_shaders::GLTF_SURFACE_FRAG,
            )?,
            table,
            sheen_table: {
                let n = super::pbr_equations::SHEEN_TABLE_SIZE as u32;
                // r: the lobe's albedo; g: the Khronos renderer's table for
                // the light of the Charlie-filtered environment.
                let texels: Vec<[f32; 4]> = super::pbr_equations::sheen_albedo_table()
                    .iter()
                    .zip(super::pbr_equations::sheen_ibl_table())
                    .map(|(&e, &b)| [e, b, 0.0, 1.0])
                    .collect();
                ctx.upload_texels(
                    "sheen albedo table",
                    vk::Format::R32G32B32A32_SFLOAT,
                    n,
                    n,
                    bytemuck::cast_slice(&texels),
                )?
            },
            black_cube: super::black_cube(ctx)?,
            white: ctx.upload_texture(
                "white",
                vk::Format::R8G8B8A8_UNORM,
                (1, 1),
                &[255; 4],
                false,
            )?,
            linear: Sampler::new(ctx, SamplerDesc::LINEAR_CLAMP)?,
        })
    }

    /// The split-sum table (`R32G32B32A32_SFLOAT`, (A, B) in r and g), in
    /// `SHADER_READ_ONLY_OPTIMAL`.
    pub fn split_sum_table(&self) -> &Image {
        &self.table
    }

    /// A uniform buffer holding `scene` (the camera, the lights, the
    /// ambient model: the same block the forward pass reads), for this
    /// pass's draws.
    pub fn scene_buffer(&self, ctx: &Context, scene: &SceneUniform) -> Result<Buffer> {
        uniform(ctx, "scene", bytemuck::bytes_of(scene))
    }
}
