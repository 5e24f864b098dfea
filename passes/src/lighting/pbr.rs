//! The forward pass with the metallic–roughness material (docs/lighting.md, glTF
//! 2.0 Appendix B): made once with [`PbrLighting::new`], which computes the
//! split-sum table on the GPU (a compute pass on the graph), and declared
//! into each frame's graph with [`PbrLighting::declare`]. Direct light as
//! docs/lighting.md writes it; the environment term with `E` and `S` from the
//! scene's ambient model (at `n` and at the reflection `r`) until a
//! prefiltered environment cubemap exists.

use lanterna::graph::{
    DepthLoad, Dispatch, Draw, GraphRunner, ImageHandle, ImageInfo, LoadOp, Output, RenderGraph,
};
use lanterna::{
    vk, Buffer, ComputePipeline, Context, Image, ImageDesc, Mesh, ResourceState, Result, Sampler,
    SamplerDesc, ShaderModule,
};

use super::forward::{uniform, SceneUniform};
use super::pbr_equations::{MetallicRoughness, SPLIT_SUM_SAMPLES};

/// The material block of `forward_pbr.frag`.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PbrMaterialUniform {
    /// Base colour `b`; a unused.
    pub base_color: [f32; 4],
    /// x metallic, y roughness, z occlusion.
    pub params: [f32; 4],
    /// `m_E`.
    pub emission: [f32; 4],
    /// Reserved.
    pub flags: [u32; 4],
}

impl From<&MetallicRoughness> for PbrMaterialUniform {
    fn from(m: &MetallicRoughness) -> Self {
        let b = m.base_color;
        let e = m.emission;
        PbrMaterialUniform {
            base_color: [b.x, b.y, b.z, 1.0],
            params: [m.metallic, m.roughness, m.occlusion, 0.0],
            emission: [e.x, e.y, e.z, 1.0],
            flags: [0; 4],
        }
    }
}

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
    /// The scene drawn before the transmissive surfaces, mipmapped, the
    /// size of the target: what KHR_materials_transmission sees through
    /// (`None`: nothing is transmissive, or this is that first drawing).
    pub transmitted: Option<lanterna::graph::ImageHandle>,
}

/// What one frame's metallic–roughness pass takes.
#[derive(Debug, Clone)]
pub struct PbrInputs<'a> {
    /// The image lit into (8-bit UNORM colour); cleared to `clear` first.
    pub color: ImageHandle,
    /// The clear colour.
    pub clear: [f32; 4],
    /// The [`SceneUniform`] buffer.
    pub scene: &'a Buffer,
    /// The irradiance cubemap of the cubemap ambient model.
    pub irradiance: Option<&'a Image>,
    /// The prefiltered environment (with the scene uniform's
    /// [`with_prefiltered`](SceneUniform::with_prefiltered)).
    pub prefiltered: Option<&'a Image>,
    /// Meshes (with an [`Instance`](super::Instance) binding) and their
    /// [`PbrMaterialUniform`] buffers, drawn in order.
    pub objects: Vec<(&'a Mesh, &'a Buffer)>,
}

/// The metallic–roughness forward pass and its split-sum table.
#[derive(Debug)]
pub struct PbrLighting {
    vertex: ShaderModule,
    fragment: ShaderModule,
    pub(super) gltf_vertex: ShaderModule,
    pub(super) gltf_fragment: ShaderModule,
    /// `gltf_extended.frag`: the KHR_materials extensions' shader.
    pub(super) gltf_fragment_extended: ShaderModule,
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
            vertex: ShaderModule::new(ctx, "forward.vert", lanterna_shaders::FORWARD_VERT)?,
            fragment: ShaderModule::new(
                ctx,
                "forward_pbr.frag",
                lanterna_shaders::FORWARD_PBR_FRAG,
            )?,
            gltf_vertex: ShaderModule::new(ctx, "gltf.vert", lanterna_shaders::GLTF_VERT)?,
            gltf_fragment: ShaderModule::new(ctx, "gltf.frag", lanterna_shaders::GLTF_FRAG)?,
            gltf_fragment_extended: ShaderModule::new(
                ctx,
                "gltf_extended.frag",
                lanterna_shaders::GLTF_EXTENDED_FRAG,
            )?,
            table,
            sheen_table: {
                let n = super::pbr_equations::SHEEN_TABLE_SIZE as u32;
                let texels: Vec<[f32; 4]> = super::pbr_equations::sheen_albedo_table()
                    .iter()
                    .map(|&e| [e, 0.0, 0.0, 1.0])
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

    /// A uniform buffer holding `material`.
    pub fn material_buffer(&self, ctx: &Context, material: &MetallicRoughness) -> Result<Buffer> {
        uniform(
            ctx,
            "pbr material",
            bytemuck::bytes_of(&PbrMaterialUniform::from(material)),
        )
    }

    /// The declared draw of `mesh` lit by `scene` with `material`. Vertex
    /// inputs, culling (back faces) and winding are the forward pass's
    /// (`shaders/glsl/forward.vert`; see
    /// [`ForwardLighting::draw`](super::ForwardLighting::draw)).
    pub fn draw<'a>(
        &'a self,
        mesh: &'a Mesh,
        scene: &'a Buffer,
        material: &'a Buffer,
        irradiance: Option<&'a Image>,
    ) -> Draw<'a> {
        self.draw_lit(
            mesh,
            scene,
            material,
            EnvironmentLight {
                irradiance,
                prefiltered: None,
                transmitted: None,
            },
        )
    }

    /// [`PbrLighting::draw`] with the environment's images.
    pub fn draw_lit<'a>(
        &'a self,
        mesh: &'a Mesh,
        scene: &'a Buffer,
        material: &'a Buffer,
        light: EnvironmentLight<'a>,
    ) -> Draw<'a> {
        Draw::new(&self.vertex, &self.fragment, mesh)
            .buffer("scene", scene)
            .buffer("material", material)
            .external_image("irradiance", light.irradiance.unwrap_or(&self.black_cube))
            .external_image("prefiltered", light.prefiltered.unwrap_or(&self.black_cube))
            .external_image("splitSum", &self.table)
            .sampler("linear", &self.linear)
            .cull(vk::CullModeFlags::BACK)
    }

    /// Declares the pass into `graph`: a `D32_SFLOAT` depth buffer of
    /// `inputs.color`'s size, every object drawn with back faces culled.
    /// Returns the lit image.
    pub fn declare<'a>(
        &'a self,
        graph: &mut RenderGraph<'a>,
        inputs: PbrInputs<'a>,
    ) -> ImageHandle {
        let (w, h) = graph.image_extent(inputs.color);
        let depth = graph.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, w, h));
        let mut pass = graph
            .add_pass("forward pbr")
            .write_color(inputs.color, LoadOp::Clear(inputs.clear))
            .depth(depth, DepthLoad::Clear(1.0));
        for (mesh, material) in &inputs.objects {
            pass = pass.draw(self.draw_lit(
                mesh,
                inputs.scene,
                material,
                EnvironmentLight {
                    irradiance: inputs.irradiance,
                    prefiltered: inputs.prefiltered,
                    transmitted: None,
                },
            ));
        }
        inputs.color
    }
}
