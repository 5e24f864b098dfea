//! A glTF model packed for GPU-driven drawing (issue 30): its primitives'
//! vertices and indices in the mesh pools of a [`BindlessMaterials`], its
//! materials in that one's storage buffer and its textures in its heap.
//! Every draw then shares its bindings with every other draw of the same
//! pipeline state, of this model and of any other packed into the same
//! [`BindlessMaterials`], and the graph batches them: a model's opaque
//! primitives draw in one indirect call a pipeline. [`SceneRenderer`]
//! draws its glTF models so where the device has descriptor indexing.
//!
//! An animated model rewrites its vertices each frame: it stays a
//! [`GpuModel`](crate::GpuModel), drawn per material.
//!
//! [`SceneRenderer`]: crate::SceneRenderer

use lanterna::{Context, Error, Indices, MeshSlice, Result, Topology};
use lanterna_passes::lighting::{
    AlphaMode, BindlessMaterial, BindlessMaterials, GltfVertex, Instance, Orientation, PbrLighting,
    PbrMaterial, TextureSlot,
};

use crate::gltf_model::Model;
use crate::gpu_model::{DrawSet, GpuModelOptions, ModelDraw, ModelFrame, ModelTextures};

/// One primitive in the pools.
struct PackedPrimitive {
    mesh: (Topology, MeshSlice),
    material: BindlessMaterial,
    mirrored: bool,
    /// Its centre in model space (each instance's, for back-to-front order).
    center: lanterna::glam::Vec3,
}

/// A model (or a mesh) packed into a [`BindlessMaterials`]; see the module
/// documentation.
pub struct PackedModel {
    primitives: Vec<PackedPrimitive>,
    instances: Vec<Instance>,
    /// The heap holds shares of these; kept for what they say in reports.
    textures: ModelTextures,
}

impl std::fmt::Debug for PackedModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PackedModel")
            .field("primitives", &self.primitives.len())
            .field("instances", &self.instances.len())
            .field("images", &self.textures.images.len())
            .finish()
    }
}

/// The indices of a primitive as `u32` (0, 1, 2, … where it has none).
fn indices_of(vertices: usize, indices: Option<&Indices>) -> Vec<u32> {
    match indices {
        Some(Indices::U16(v)) => v.iter().map(|&i| u32::from(i)).collect(),
        Some(Indices::U32(v)) => v.clone(),
        None => (0..vertices as u32).collect(),
    }
}

impl PackedModel {
    /// Packs `model` (named `name` in errors and labels), drawn at
    /// `instances`, into `bindless`. An animated model is an error that
    /// says to draw it as a [`GpuModel`](crate::GpuModel).
    pub fn new(
        ctx: &Context,
        bindless: &mut BindlessMaterials,
        name: &str,
        model: &Model,
        instances: &[Instance],
        options: GpuModelOptions,
    ) -> Result<Self> {
        if model.animation.is_some() {
            return Err(Error::InvalidInput {
                what: format!("model '{name}'"),
                why: "it is animated: its vertices change each frame, so it cannot be packed; \
                      draw it as a GpuModel"
                    .into(),
            });
        }
        let mut textures = ModelTextures::default();
        // Heap numbers of the model's images and samplers, as uploaded.
        let (mut image_at, mut sampler_at) = (Vec::new(), Vec::new());
        let mut primitives = Vec::new();
        for p in &model.primitives {
            let (mut material, slots) = textures.of(ctx, name, model, p)?;
            for image in &textures.images[image_at.len()..] {
                image_at.push(bindless.add_image(image)?);
            }
            for sampler in &textures.samplers[sampler_at.len()..] {
                sampler_at.push(bindless.add_sampler(sampler)?);
            }
            let mut heap = [None; TextureSlot::COUNT];
            for (k, t) in slots.iter().enumerate() {
                heap[k] = t.map(|(i, s)| (image_at[i], sampler_at[s]));
            }
            material.alpha_to_coverage = options.alpha_to_coverage;
            let indices = indices_of(p.vertices.len(), p.indices.as_ref());
            primitives.push(PackedPrimitive {
                mesh: bindless.add_mesh(ctx, &p.vertices, &indices, p.topology)?,
                material: bindless.add_material(ctx, &material, &heap)?,
                mirrored: p.mirrored,
                center: p.center,
            });
        }
        Ok(PackedModel {
            primitives,
            instances: instances.to_vec(),
            textures,
        })
    }

    /// One untextured mesh with `material`, drawn at `instances` (a scene
    /// file's `model = "pbr"` material on a shape).
    #[allow(clippy::too_many_arguments)]
    pub fn from_mesh(
        ctx: &Context,
        bindless: &mut BindlessMaterials,
        vertices: &[GltfVertex],
        indices: Option<&Indices>,
        topology: Topology,
        mut material: PbrMaterial,
        instances: &[Instance],
        options: GpuModelOptions,
    ) -> Result<Self> {
        material.textures = [None; TextureSlot::COUNT];
        material.alpha_to_coverage = options.alpha_to_coverage;

        let indices = indices_of(vertices.len(), indices);
        Ok(PackedModel {
            primitives: vec![PackedPrimitive {
                mesh: bindless.add_mesh(ctx, vertices, &indices, topology)?,
                material: bindless.add_material(ctx, &material, &[None; TextureSlot::COUNT])?,
                mirrored: false,
                center: crate::gpu_model::bounds_centre(vertices),
            }],
            instances: instances.to_vec(),
            textures: ModelTextures::default(),
        })
    }

    /// How many primitives it draws.
    pub fn primitive_count(&self) -> usize {
        self.primitives.len()
    }

    /// Whether a primitive is KHR_materials_transmission's.
    pub fn has_transmission(&self) -> bool {
        self.primitives
            .iter()
            .any(|p| p.material.material.transmission > 0.0)
    }

    /// Whether a primitive's material has a KHR_materials_sheen.
    pub fn has_sheen(&self) -> bool {
        self.primitives
            .iter()
            .any(|p| p.material.material.sheen_color.max_element() > 0.0)
    }

    /// The draws of `set` for `frame`: one per (primitive, instance), each
    /// with its place in the blending order
    /// ([`sort_for_blending`](crate::gpu_model::sort_for_blending)). `bindless` must
    /// be the one the model was packed into, and the pass must bind its
    /// heap ([`BindlessMaterials::bind`]).
    pub fn draws<'a>(
        &'a self,
        pbr: &'a PbrLighting,
        bindless: &'a BindlessMaterials,
        frame: &ModelFrame<'a>,
        set: DrawSet,
    ) -> Result<Vec<ModelDraw<'a>>> {
        let first = |m: &PbrMaterial| m.alpha != AlphaMode::Blend && m.transmission == 0.0;
        let mut draws = Vec::new();
        for p in &self.primitives {
            let m = &p.material.material;
            let wanted = match set {
                DrawSet::All => true,
                DrawSet::BeforeTransmission => first(m),
                DrawSet::Transmission => !first(m),
            };
            if !wanted {
                continue;
            }
            for instance in &self.instances {
                let draw = bindless.draw(
                    pbr,
                    p.mesh,
                    &p.material,
                    instance,
                    frame.scene,
                    frame.light,
                    Orientation {
                        mirrored: p.mirrored,
                    },
                )?;
                let center = instance.matrix().transform_point3(p.center);
                draws.push(ModelDraw {
                    draw,
                    blended: m.alpha == AlphaMode::Blend,
                    distance: center.distance_squared(frame.eye),
                });
            }
        }
        Ok(draws)
    }
}
