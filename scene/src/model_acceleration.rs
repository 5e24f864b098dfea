//! A glTF model's primitives as acceleration structures: one bottom level
//! per triangle primitive (lists and strips; points and lines cast
//! nothing), placed by every instance, for the ray-traced shadows and
//! occlusion of a scene (issue 31).
//!
//! The bottom levels hold the vertices as loaded: an animated model is
//! traced in its first pose (the scene renderer says so once).

use lanterna::mesh::Primitive;
use lanterna::{AccelerationInstance, AccelerationStructure, Context, Indices, Result, Topology};
use lanterna_passes::lighting::{GltfVertex, Instance};

use crate::gltf_model::{GltfPrimitive, Model};

/// The bottom levels of a model's triangle primitives and their instances.
#[derive(Debug, Default)]
pub struct ModelAcceleration {
    instances: Vec<AccelerationInstance>,
}

/// One primitive's geometry: vertices, indices, topology.
pub type Geometry<'a> = (&'a [GltfVertex], Option<&'a Indices>, Topology);

/// The triangle-list indices of `p`, if it is made of triangles (a strip's
/// triangles unrolled, restarts honoured).
fn triangle_indices((vertices, indices, topology): Geometry<'_>) -> Option<Vec<u32>> {
    let n = vertices.len() as u32;
    let restart_u16 = matches!(indices, Some(Indices::U16(_)));
    let indices: Vec<u32> = match indices {
        Some(Indices::U16(i)) => i.iter().map(|&k| u32::from(k)).collect(),
        Some(Indices::U32(i)) => i.clone(),
        None => (0..n).collect(),
    };
    match topology.primitive {
        Primitive::TriangleList => Some(indices),
        Primitive::TriangleStrip => {
            let restart = if restart_u16 {
                u32::from(lanterna::mesh::RESTART_U16)
            } else {
                u32::MAX
            };
            let mut list = Vec::new();
            for run in indices.split(|&k| topology.restart && k == restart) {
                for (j, t) in run.windows(3).enumerate() {
                    // Every other triangle of a strip winds the other way.
                    let tri = if j % 2 == 0 {
                        [t[0], t[1], t[2]]
                    } else {
                        [t[1], t[0], t[2]]
                    };
                    list.extend_from_slice(&tri);
                }
            }
            Some(list)
        }
        _ => None,
    }
}

impl ModelAcceleration {
    /// Builds a bottom level (opaque) for each triangle primitive of
    /// `model` that has a triangle, and an instance of it for each of
    /// `instances`. `name` names them in errors.
    pub fn new(ctx: &Context, name: &str, model: &Model, instances: &[Instance]) -> Result<Self> {
        let parts = model
            .primitives
            .iter()
            .map(|p: &GltfPrimitive| (&p.vertices[..], p.indices.as_ref(), p.topology));
        Self::from_geometry(ctx, name, parts, instances)
    }

    /// [`ModelAcceleration::new`] of primitives given as their geometry (a
    /// scene's `model = "pbr"` shape, say).
    pub fn from_geometry<'a>(
        ctx: &Context,
        name: &str,
        parts: impl IntoIterator<Item = Geometry<'a>>,
        instances: &[Instance],
    ) -> Result<Self> {
        let mut out = ModelAcceleration::default();
        for (k, part) in parts.into_iter().enumerate() {
            let Some(indices) = triangle_indices(part) else {
                continue;
            };
            if indices.len() < 3 {
                continue;
            }
            let positions: Vec<[f32; 3]> = part.0.iter().map(|v| v.position).collect();
            let blas = AccelerationStructure::bottom_level(
                ctx,
                &format!("{name} primitive {k}"),
                &positions,
                &indices,
                true,
            )?;
            out.instances.extend(
                instances
                    .iter()
                    .map(|i| AccelerationInstance::new(&blas, i.matrix())),
            );
        }
        Ok(out)
    }

    /// Every primitive at every instance: a scene's top level takes them.
    pub fn instances(&self) -> &[AccelerationInstance] {
        &self.instances
    }
}
