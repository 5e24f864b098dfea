//! Meshes that are drawn and traced alike (issue 31): each part's
//! vertices and indices uploaded as a [`Mesh`] with its instances (what
//! the forward and deferred passes draw) and built into a bottom-level
//! acceleration structure, and one top level placing every instance (what
//! [`AmbientOcclusion`](crate::ambient_occlusion::AmbientOcclusion) and
//! [`RayTracedShadows`](crate::shadows::RayTracedShadows) trace). The
//! picture and the rays then see the same triangles.

use std::sync::Arc;

use lanterna::{
    AccelerationInstance, AccelerationStructure, Context, Indices, Mesh, Result, Topology,
};

use crate::lighting::Instance;
use crate::shapes::LitVertex;

/// One part: a name, its triangles and where its instances stand.
pub type TracedPart<'a> = (&'a str, &'a [LitVertex], &'a [u32], &'a [Instance]);

/// Meshes and the acceleration structures of the same triangles.
#[derive(Debug)]
pub struct TracedMeshes {
    meshes: Vec<Mesh>,
    _bottom: Vec<Arc<AccelerationStructure>>,
    tlas: Arc<AccelerationStructure>,
}

impl TracedMeshes {
    /// Uploads and builds `parts` (triangle lists, opaque). Errors: a
    /// device without acceleration structures, hostile geometry (as
    /// [`AccelerationStructure::bottom_level`] says), no instance at all.
    pub fn new(ctx: &Context, parts: &[TracedPart<'_>]) -> Result<Self> {
        let mut meshes = Vec::with_capacity(parts.len());
        let mut bottom = Vec::with_capacity(parts.len());
        let mut instances = Vec::new();
        for &(name, vertices, indices, placed) in parts {
            let positions: Vec<[f32; 3]> = vertices.iter().map(|v| v.position.to_array()).collect();
            let blas = AccelerationStructure::bottom_level(ctx, name, &positions, indices, true)?;
            instances.extend(
                placed
                    .iter()
                    .map(|i| AccelerationInstance::new(&blas, i.matrix())),
            );
            let mesh = Mesh::new(
                ctx,
                name,
                vertices,
                Some(&Indices::U32(indices.to_vec())),
                Topology::TRIANGLE_LIST,
            )?
            .with_instances(ctx, name, placed)?;
            meshes.push(mesh);
            bottom.push(blas);
        }
        let tlas = AccelerationStructure::top_level(ctx, "traced meshes", &instances)?;
        Ok(TracedMeshes {
            meshes,
            _bottom: bottom,
            tlas,
        })
    }

    /// The meshes, one a part, with their instances.
    pub fn meshes(&self) -> &[Mesh] {
        &self.meshes
    }

    /// The top level of every instance.
    pub fn tlas(&self) -> &AccelerationStructure {
        &self.tlas
    }
}
