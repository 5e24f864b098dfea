//! Declared draws: a graphics pass names shaders, a mesh and its bindings,
//! and the graph builds (and caches) the pipeline by reflection, with the
//! attachment formats of the pass.

use ash::vk;

use super::bind::Bound;
use super::declare::{BufferHandle, ImageHandle};
use crate::context::Context;
use crate::error::Result;
use crate::memory::{Buffer, Image, Sampler};
use crate::mesh::{Indices, Topology};
use crate::pipeline::{SpecKey, SpecValue, Specialization};
use crate::shader::ShaderModule;
use crate::vertex::{Vertex, VertexBinding};

/// Geometry on the device: vertex buffers with their Rust types, optional
/// indices, and the topology.
#[derive(Debug)]
pub struct Mesh {
    pub(crate) buffers: Vec<Buffer>,
    pub(crate) bindings: Vec<VertexBinding>,
    pub(crate) indices: Option<(Buffer, vk::IndexType, u32)>,
    pub(crate) vertex_count: u32,
    pub(crate) instance_count: u32,
    pub(crate) topology: Topology,
}

impl Mesh {
    /// Uploads `vertices` (binding 0) and `indices`.
    pub fn new<V: Vertex>(
        ctx: &Context,
        name: &str,
        vertices: &[V],
        indices: Option<&Indices>,
        topology: Topology,
    ) -> Result<Self> {
        let buffer = ctx.upload_vertices(&format!("{name} vertices"), vertices)?;
        let indices = match indices {
            Some(i) => Some((
                ctx.upload_buffer(
                    &format!("{name} indices"),
                    &i.as_bytes(),
                    vk::BufferUsageFlags::INDEX_BUFFER,
                )?,
                i.index_type(),
                i.len() as u32,
            )),
            None => None,
        };
        Ok(Mesh {
            buffers: vec![buffer],
            bindings: vec![VertexBinding::per_vertex::<V>(0)],
            indices,
            vertex_count: vertices.len() as u32,
            instance_count: 1,
            topology,
        })
    }

    /// Adds a per-instance binding fed from `instances` (the next binding
    /// number); draws then default to one instance per element.
    pub fn with_instances<I: Vertex>(
        mut self,
        ctx: &Context,
        name: &str,
        instances: &[I],
    ) -> Result<Self> {
        let binding = self.bindings.len() as u32;
        self.buffers
            .push(ctx.upload_vertices(&format!("{name} instances"), instances)?);
        self.bindings
            .push(VertexBinding::per_instance::<I>(binding));
        self.instance_count = instances.len() as u32;
        Ok(self)
    }

    /// A mesh without vertex buffers: the vertex shader makes `count`
    /// vertices from `gl_VertexIndex` (a fullscreen triangle, say).
    pub fn procedural(count: u32, topology: Topology) -> Self {
        Mesh {
            buffers: Vec::new(),
            bindings: Vec::new(),
            indices: None,
            vertex_count: count,
            instance_count: 1,
            topology,
        }
    }

    /// Bytes of vertex and index data on the device.
    pub fn bytes(&self) -> u64 {
        self.buffers.iter().map(|b| b.size()).sum::<u64>()
            + self.indices.as_ref().map_or(0, |i| i.0.size())
    }
}

/// One declared draw; see [`PassBuilder::draw`](super::PassBuilder::draw).
#[derive(Debug, Clone)]
pub struct Draw<'a> {
    pub(crate) vertex: &'a ShaderModule,
    pub(crate) fragment: &'a ShaderModule,
    pub(crate) mesh: &'a Mesh,
    pub(crate) bindings: Vec<(String, Bound<'a>)>,
    pub(crate) push: Vec<u8>,
    pub(crate) instances: u32,
    pub(crate) cull: vk::CullModeFlags,
    pub(crate) specialization: Specialization,
}

impl<'a> Draw<'a> {
    /// Draws `mesh` with these shaders, once.
    pub fn new(vertex: &'a ShaderModule, fragment: &'a ShaderModule, mesh: &'a Mesh) -> Self {
        Draw {
            vertex,
            fragment,
            mesh,
            bindings: Vec::new(),
            push: Vec::new(),
            instances: mesh.instance_count,
            cull: vk::CullModeFlags::NONE,
            specialization: Specialization::new(),
        }
    }

    /// Sets a specialization constant of its shaders, by name (`&str`) or
    /// constant_id (`u32`); the value is part of the pipeline's cache key.
    pub fn specialize(mut self, key: impl Into<SpecKey>, value: impl Into<SpecValue>) -> Self {
        self.specialization.insert(key, value);
        self
    }

    /// Samples graph image `image` as the texture named `name`.
    pub fn texture(mut self, name: &str, image: ImageHandle) -> Self {
        self.bindings
            .push((name.to_string(), Bound::GraphImage(image)));
        self
    }

    /// Reads graph buffer `buffer` as the storage buffer named `name`.
    pub fn storage(mut self, name: &str, buffer: BufferHandle) -> Self {
        self.bindings
            .push((name.to_string(), Bound::GraphBuffer(buffer)));
        self
    }

    /// Binds an application image (already in `SHADER_READ_ONLY_OPTIMAL`).
    pub fn external_image(mut self, name: &str, image: &'a Image) -> Self {
        self.bindings.push((name.to_string(), Bound::Image(image)));
        self
    }

    /// Binds an application buffer (uniform or storage) by name.
    pub fn buffer(mut self, name: &str, buffer: &'a Buffer) -> Self {
        self.bindings
            .push((name.to_string(), Bound::Buffer(buffer)));
        self
    }

    /// Binds a sampler by name.
    pub fn sampler(mut self, name: &str, sampler: &'a Sampler) -> Self {
        self.bindings
            .push((name.to_string(), Bound::Sampler(sampler)));
        self
    }

    /// Push-constant bytes, from offset 0.
    pub fn push_constants(mut self, data: &[u8]) -> Self {
        self.push = data.to_vec();
        self
    }

    /// Draws `count` instances.
    pub fn instances(mut self, count: u32) -> Self {
        self.instances = count;
        self
    }

    /// Face culling.
    pub fn cull(mut self, mode: vk::CullModeFlags) -> Self {
        self.cull = mode;
        self
    }
}
