//! The glTF side of the scene renderer: its models sharing one
//! metallic–roughness pass, and the frame's draws of all of them in the
//! order blending needs. Where the device has descriptor indexing the
//! models are [`PackedModel`]s in one [`BindlessMaterials`] (the opaque
//! draws of a pipeline batch into one indirect call); animated models, and
//! every model on a device without it, are [`GpuModel`]s drawn per
//! material, as are all models of a scene with ray-traced light (whose
//! bottom levels it keeps, [`ModelAcceleration`]).

use std::sync::Arc;

use lanterna::glam::Vec3;
use lanterna::graph::Draw;
use lanterna::{Buffer, Context, Indices, Result, Topology};
use lanterna_passes::lighting::{
    BindlessMaterials, EnvironmentLight, GltfVertex, Instance, PbrLighting, PbrMaterial,
};
use lanterna_passes::shapes::{cube, plane, torus, uv_sphere, LitVertex};

use crate::gltf_model::Model;
use crate::gpu_model::{sort_for_blending, DrawSet, GpuModel, GpuModelOptions, ModelFrame};
use crate::model_acceleration::ModelAcceleration;
use crate::packed_model::PackedModel;
use crate::{MeshShape, SceneMesh};

/// The glTF side of a scene: the PBR pass and the models.
pub(super) struct GltfObjects {
    pbr: Arc<PbrLighting>,
    /// Per material (animated, or no descriptor indexing).
    pub(super) models: Vec<GpuModel>,
    /// Packed into `bindless`.
    packed: Vec<PackedModel>,
    bindless: Option<BindlessMaterials>,
    options: GpuModelOptions,
    /// Each model's bottom levels, when the scene traces its light.
    accelerations: Option<Vec<ModelAcceleration>>,
}

impl GltfObjects {
    pub(super) fn new(
        ctx: &Context,
        slots: usize,
        alpha_to_coverage: bool,
        traced: bool,
    ) -> Result<Self> {
        // Without descriptor indexing: per material, the documented
        // fallback; with traced light, per material too (the traced
        // shader has no bindless variant).
        let bindless = match BindlessMaterials::new(ctx) {
            Ok(_) if traced => None,
            Ok(b) => Some(b),
            Err(lanterna::Error::MissingFeatures { .. }) => None,
            Err(e) => return Err(e),
        };
        Ok(GltfObjects {
            pbr: Arc::new(PbrLighting::new(ctx)?),
            models: Vec::new(),
            packed: Vec::new(),
            bindless,
            options: GpuModelOptions {
                frame_slots: slots.max(1),
                alpha_to_coverage,
            },
            accelerations: traced.then(Vec::new),
        })
    }

    /// Poses every animated model at `time` in frame slot `slot` (whose
    /// last frame must have finished).
    pub(super) fn set_time(&self, slot: usize, time: f32) -> Result<()> {
        self.models.iter().try_for_each(|m| m.set_time(slot, time))
    }

    /// Whether a model is animated.
    pub(super) fn is_animated(&self) -> bool {
        self.models.iter().any(GpuModel::is_animated)
    }

    /// Uploads one untextured mesh with `material`, drawn at `instances`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn add_mesh(
        &mut self,
        ctx: &Context,
        name: &str,
        vertices: &[GltfVertex],
        indices: Option<&Indices>,
        topology: Topology,
        material: PbrMaterial,
        instances: &[Instance],
    ) -> Result<()> {
        if let Some(a) = self.accelerations.as_mut() {
            let part = (vertices, indices, topology);
            a.push(ModelAcceleration::from_geometry(
                ctx,
                name,
                [part],
                instances,
            )?);
        }
        if let Some(b) = self.bindless.as_mut() {
            self.packed.push(PackedModel::from_mesh(
                ctx,
                b,
                vertices,
                indices,
                topology,
                material,
                instances,
                self.options,
            )?);
            return Ok(());
        }
        self.models.push(GpuModel::from_mesh(
            ctx,
            &self.pbr,
            name,
            vertices,
            indices,
            topology,
            material,
            instances,
            self.options,
        )?);
        Ok(())
    }

    /// Uploads `model` (named `name`), drawn at `instances`.
    pub(super) fn add(
        &mut self,
        ctx: &Context,
        name: &str,
        model: &Model,
        instances: &[Instance],
    ) -> Result<()> {
        if let Some(a) = self.accelerations.as_mut() {
            a.push(ModelAcceleration::new(ctx, name, model, instances)?);
        }
        if let (Some(b), None) = (self.bindless.as_mut(), &model.animation) {
            let packed = PackedModel::new(ctx, b, name, model, instances, self.options)?;
            self.packed.push(packed);
            return Ok(());
        }
        self.models.push(GpuModel::with_options(
            ctx,
            &self.pbr,
            name,
            model,
            instances,
            self.options,
        )?);
        Ok(())
    }

    /// Whether a primitive is KHR_materials_transmission's (its scene
    /// renderer then draws in two passes).
    pub(super) fn has_transmission(&self) -> bool {
        self.models.iter().any(GpuModel::has_transmission)
            || self.packed.iter().any(PackedModel::has_transmission)
    }

    /// Whether a primitive's material has a KHR_materials_sheen (the
    /// environment's Charlie-filtered cube is made only then).
    pub(super) fn has_sheen(&self) -> bool {
        self.models.iter().any(GpuModel::has_sheen)
            || self.packed.iter().any(PackedModel::has_sheen)
    }

    /// Binds the heap of the packed models' materials on `pass` (what
    /// their draws read), when there are any.
    pub(super) fn bind<'g, 'a>(
        &'a self,
        pass: lanterna::graph::PassBuilder<'g, 'a>,
    ) -> lanterna::graph::PassBuilder<'g, 'a> {
        match (&self.bindless, self.packed.is_empty()) {
            (Some(b), false) => b.bind(pass),
            _ => pass,
        }
    }

    /// Every model's primitives at every instance, for the scene's top
    /// level (empty unless the scene traces its light).
    pub(super) fn acceleration_instances(&self) -> Vec<lanterna::AccelerationInstance> {
        let all = self.accelerations.iter().flatten();
        all.flat_map(|a| a.instances().iter().cloned()).collect()
    }

    /// The surface draws of frame slot `slot` of every model's opaque and
    /// masked primitives (what ray-traced light is traced from).
    pub(super) fn surface_draws<'a>(
        &'a self,
        slot: usize,
        scene: &'a Buffer,
        eye: Vec3,
    ) -> Vec<Draw<'a>> {
        let frame = ModelFrame {
            slot,
            scene,
            light: EnvironmentLight::default(),
            eye,
        };
        self.models
            .iter()
            .flat_map(|m| m.surface_draws(&frame))
            .collect()
    }

    /// The draws of frame slot `slot` in `set` of every model: the opaque
    /// and masked primitives in file order, then the blended ones from the
    /// farthest centre (seen from `eye`) to the nearest.
    pub(super) fn draws<'a>(
        &'a self,
        slot: usize,
        scene: &'a Buffer,
        light: EnvironmentLight<'a>,
        eye: Vec3,
        set: DrawSet,
    ) -> Vec<Draw<'a>> {
        let frame = ModelFrame {
            slot,
            scene,
            light,
            eye,
        };
        let mut draws: Vec<_> = self
            .models
            .iter()
            .flat_map(|m| m.draws(&frame, set))
            .collect();
        if let Some(b) = &self.bindless {
            for m in &self.packed {
                match m.draws(&self.pbr, b, &frame, set) {
                    Ok(d) => draws.extend(d),
                    // Unreachable: every packed model was packed into `b`.
                    Err(e) => log::error!("a packed model's draws: {e}"),
                }
            }
        }
        sort_for_blending(&mut draws);
        draws.into_iter().map(|d| d.draw).collect()
    }
}

/// A scene mesh's geometry as glTF vertices: a shape's triangles (white,
/// no tangents), or a model's primitives.
pub(super) fn scene_mesh_geometry(
    mesh: &SceneMesh,
) -> Vec<(Vec<GltfVertex>, Option<Indices>, Topology)> {
    match mesh {
        SceneMesh::Shape(shape) => {
            let (v, i) = shape_geometry(*shape);
            let vertices = v.iter().map(GltfVertex::from).collect();
            vec![(vertices, Some(Indices::U32(i)), Topology::TRIANGLE_LIST)]
        }
        SceneMesh::Gltf(model) => model
            .primitives
            .iter()
            .map(|p| (p.vertices.clone(), p.indices.clone(), p.topology))
            .collect(),
    }
}

/// The vertices and triangle-list indices of a procedural shape.
pub(super) fn shape_geometry(shape: MeshShape) -> (Vec<LitVertex>, Vec<u32>) {
    match shape {
        MeshShape::Sphere {
            radius,
            segments,
            rings,
        } => uv_sphere(radius, segments, rings),
        MeshShape::Plane { size } => plane(size, 0.0),
        MeshShape::Cube { size } => cube(size),
        MeshShape::Torus {
            major,
            minor,
            segments,
            sides,
        } => torus(major, minor, segments, sides),
    }
}
