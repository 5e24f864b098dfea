//! Bindless metallic–roughness materials (issue 30): every material of the
//! glTF models drawn together in one storage buffer, their textures and
//! samplers in one [`BindlessHeap`], and their primitives' vertices and
//! indices packed in [`MeshPool`]s (one a topology). A draw then names only
//! its mesh slice and a row (instance and material number, read by
//! `gltf_bindless.vert` at `gl_InstanceIndex`); its bindings are the same
//! as every other draw's, so the graph batches the opaque draws of one
//! pipeline into one `vkCmdDrawIndexedIndirect`.
//!
//! - The pictures equal the per-material path's ([`PbrLighting::draw`]):
//!   the same `gltf_material.glsl`, with `BINDLESS` defined.
//! - A device without descriptor indexing gets [`Error::MissingFeatures`]
//!   from [`BindlessMaterials::new`]; `lanterna_scene` then keeps the
//!   per-material sets.
//! - A pass that draws them binds the heap once:
//!   [`BindlessMaterials::bind`].

use std::sync::Arc;

use lanterna::graph::{Draw, PassBuilder};
use lanterna::{
    vk, BindlessHeap, Blend, Buffer, Context, Error, GraphicsPipeline, GraphicsPipelineDesc, Image,
    MeshPool, MeshSlice, Result, Sampler, SamplerDesc, ShaderModule, Topology,
};

use super::forward::Instance;
use super::pbr::{EnvironmentLight, PbrLighting};
use super::pbr_material::{AlphaMode, Orientation, PbrMaterial, PbrMaterialBlock, TextureSlot};
use super::GltfVertex;

/// The heap's set in the bindless shaders (`textures[]` and `samplers[]`).
const HEAP_SET: u32 = 1;

/// One material's row of the `Materials` buffer: its block, then each
/// slot's texture and sampler number in the heap (std430).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct MaterialRow {
    block: PbrMaterialBlock,
    texture_index: [[u32; 4]; 5],
    sampler_index: [[u32; 4]; 5],
}

/// One draw's row of the `Objects` buffer: where its instance is, and
/// its material's number.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ObjectRow {
    /// xyz: the instance's offset; w: its scale.
    pub offset_scale: [f32; 4],
    /// The instance's rotation (a unit quaternion, xyzw).
    pub rotation: [f32; 4],
    /// x: the material's number ([`BindlessMaterials::add_material`]).
    pub material: [u32; 4],
}

impl ObjectRow {
    /// The row of `instance` with material `material`.
    pub fn new(instance: &Instance, material: u32) -> Self {
        ObjectRow {
            offset_scale: instance.offset.extend(instance.scale).to_array(),
            rotation: instance.rotation.to_array(),
            material: [material, 0, 0, 0],
        }
    }
}

/// A material's number and the state its draws need.
#[derive(Debug, Clone, Copy)]
pub struct BindlessMaterial {
    /// Its row in the `Materials` buffer.
    pub index: u32,
    /// Its values (pipeline state: culling, blending, the shader).
    pub material: PbrMaterial,
}

/// Materials, textures and meshes shared by every glTF draw of a scene;
/// see the module documentation.
pub struct BindlessMaterials {
    vertex: ShaderModule,
    fragment: ShaderModule,
    fragment_extended: ShaderModule,
    heap: BindlessHeap<'static>,
    /// The pipeline the heap's layout was taken from (kept for its set
    /// layout).
    _layout: GraphicsPipeline,
    rows: Vec<MaterialRow>,
    materials: Buffer,
    pools: Vec<(Topology, MeshPool)>,
}

impl std::fmt::Debug for BindlessMaterials {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BindlessMaterials")
            .field("materials", &self.rows.len())
            .field("pools", &self.pools.len())
            .finish_non_exhaustive()
    }
}

/// The most materials one [`BindlessMaterials`] holds.
pub const MAX_BINDLESS_MATERIALS: usize = 1 << 16;

impl BindlessMaterials {
    /// Empty: the bindless shaders, a heap whose element 0 is a 1×1 white
    /// image and a linear sampler (what an absent texture slot reads).
    /// [`Error::MissingFeatures`] without descriptor indexing.
    pub fn new(ctx: &Context) -> Result<Self> {
        // Before any shader: the fallback is chosen on this error.
        if !ctx
            .features()
            .contains(lanterna::Feature::DescriptorIndexing)
        {
            return Err(Error::MissingFeatures {
                device: ctx.device_info().name.clone(),
                missing: lanterna::Feature::DescriptorIndexing.into(),
            });
        }
        let vertex = ShaderModule::new(
            ctx,
            "gltf_bindless.vert",
            lanterna_shaders::GLTF_BINDLESS_VERT,
        )?;
        let fragment = ShaderModule::new(
            ctx,
            "gltf_bindless.frag",
            lanterna_shaders::GLTF_BINDLESS_FRAG,
        )?;
        let fragment_extended = ShaderModule::new(
            ctx,
            "gltf_bindless_extended.frag",
            lanterna_shaders::GLTF_BINDLESS_EXTENDED_FRAG,
        )?;
        let layout = GraphicsPipeline::new(
            ctx,
            &GraphicsPipelineDesc::new("gltf bindless (heap layout)", &vertex, &fragment)
                .vertex::<GltfVertex>()
                .color(vk::Format::R8G8B8A8_UNORM),
        )?;
        let mut heap = BindlessHeap::new(ctx, &layout, HEAP_SET)?;
        let white = Arc::new(ctx.upload_texture(
            "bindless white",
            vk::Format::R8G8B8A8_UNORM,
            (1, 1),
            &[255; 4],
            false,
        )?);
        let linear = Arc::new(Sampler::new(ctx, SamplerDesc::LINEAR_CLAMP)?);
        heap.add_image_shared("textures", &white)?;
        heap.add_sampler_shared("samplers", &linear)?;
        let rows = Vec::new();
        let materials = materials_buffer(ctx, &rows)?;
        Ok(BindlessMaterials {
            vertex,
            fragment,
            fragment_extended,
            heap,
            _layout: layout,
            rows,
            materials,
            pools: Vec::new(),
        })
    }

    /// Adds an image to the heap: its number for [`BindlessMaterials::add_material`].
    pub fn add_image(&mut self, image: &Arc<Image>) -> Result<u32> {
        Ok(self.heap.add_image_shared("textures", image)?.get())
    }

    /// Adds a sampler to the heap: its number for [`BindlessMaterials::add_material`].
    pub fn add_sampler(&mut self, sampler: &Arc<Sampler>) -> Result<u32> {
        Ok(self.heap.add_sampler_shared("samplers", sampler)?.get())
    }

    /// Adds `material`, its slots' textures given as (image, sampler)
    /// numbers of this heap (absent: the white image, which the shader
    /// does not read where the material has no texture). The materials
    /// buffer is rewritten (made when models load, not per frame).
    pub fn add_material(
        &mut self,
        ctx: &Context,
        material: &PbrMaterial,
        textures: &[Option<(u32, u32)>; TextureSlot::COUNT],
    ) -> Result<BindlessMaterial> {
        if self.rows.len() >= MAX_BINDLESS_MATERIALS {
            return Err(Error::InvalidInput {
                what: "bindless materials".into(),
                why: format!(
                    "they hold {MAX_BINDLESS_MATERIALS} materials already \
                     (MAX_BINDLESS_MATERIALS)"
                ),
            });
        }
        let mut row = MaterialRow {
            block: PbrMaterialBlock::from(material),
            texture_index: [[0; 4]; 5],
            sampler_index: [[0; 4]; 5],
        };
        for (k, t) in textures.iter().enumerate() {
            if let Some((image, sampler)) = t.filter(|_| material.textures[k].is_some()) {
                row.texture_index[k / 4][k % 4] = image;
                row.sampler_index[k / 4][k % 4] = sampler;
            }
        }
        self.rows.push(row);
        self.materials = materials_buffer(ctx, &self.rows)?;
        Ok(BindlessMaterial {
            index: self.rows.len() as u32 - 1,
            material: *material,
        })
    }

    /// Packs a primitive into the pool of its topology: its slice.
    pub fn add_mesh(
        &mut self,
        ctx: &Context,
        vertices: &[GltfVertex],
        indices: &[u32],
        topology: Topology,
    ) -> Result<(Topology, MeshSlice)> {
        let at = match self.pools.iter().position(|(t, _)| *t == topology) {
            Some(at) => at,
            None => {
                let pool = MeshPool::new::<GltfVertex>(ctx, "gltf primitives", topology)?;
                self.pools.push((topology, pool));
                self.pools.len() - 1
            }
        };
        Ok((topology, self.pools[at].1.add(ctx, vertices, indices)?))
    }

    /// Binds the heap on `pass`, for the bindless draws added to it.
    pub fn bind<'g, 'a>(&'a self, pass: PassBuilder<'g, 'a>) -> PassBuilder<'g, 'a> {
        pass.bind_set(&self.heap)
    }

    /// How many materials it holds.
    pub fn material_count(&self) -> usize {
        self.rows.len()
    }

    /// The declared draw of one instance of a packed primitive (`mesh`,
    /// from [`BindlessMaterials::add_mesh`]) with `material`: the same
    /// pipeline state as [`PbrLighting::draw`]'s, and only shared
    /// bindings, so that draws of one state batch into one indirect call.
    /// The pass must [`bind`](BindlessMaterials::bind) the heap.
    #[allow(clippy::too_many_arguments)]
    pub fn draw<'a>(
        &'a self,
        pbr: &'a PbrLighting,
        (topology, slice): (Topology, MeshSlice),
        material: &BindlessMaterial,
        instance: &Instance,
        scene: &'a Buffer,
        light: EnvironmentLight<'a>,
        orientation: Orientation,
    ) -> Result<Draw<'a>> {
        let Some((_, pool)) = self.pools.iter().find(|(t, _)| *t == topology) else {
            return Err(Error::InvalidInput {
                what: "a bindless draw".into(),
                why: "its slice's topology has no pool here: add the mesh with add_mesh".into(),
            });
        };
        let m = &material.material;
        let extended = m.uses_extensions();
        let fragment = if extended {
            &self.fragment_extended
        } else {
            &self.fragment
        };
        let row = ObjectRow::new(instance, material.index);
        let mut draw = Draw::new(&self.vertex, fragment, pool.mesh())
            .slice(&slice)
            .row("Objects", bytemuck::bytes_of(&row))
            .buffer("scene", scene)
            .buffer("Materials", &self.materials);
        draw = pbr.environment_bindings(draw, m, light, extended);
        if !m.double_sided {
            draw = draw.cull(vk::CullModeFlags::BACK);
        }
        if orientation.mirrored {
            draw = draw.front_face(vk::FrontFace::CLOCKWISE);
        }
        Ok(match m.alpha {
            AlphaMode::Blend => draw.blend(Blend::Alpha),
            AlphaMode::Mask(_) if m.alpha_to_coverage => draw.alpha_to_coverage(true),
            AlphaMode::Mask(_) | AlphaMode::Opaque => draw,
        })
    }
}

/// The `Materials` storage buffer of `rows` (one zeroed row when empty: a
/// buffer is never empty).
fn materials_buffer(ctx: &Context, rows: &[MaterialRow]) -> Result<Buffer> {
    let zero = [bytemuck::Zeroable::zeroed()];
    let rows: &[MaterialRow] = if rows.is_empty() { &zero } else { rows };
    ctx.upload_buffer(
        "gltf materials",
        bytemuck::cast_slice(rows),
        vk::BufferUsageFlags::STORAGE_BUFFER,
    )
}
