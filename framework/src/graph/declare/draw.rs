//! Declared draws: a graphics pass names shaders, a mesh and its bindings,
//! and the graph builds (and caches) the pipeline by reflection, with the
//! attachment formats of the pass.

use ash::vk;

use crate::graph::declare::bound::{BindingName, Bound, DrawBindings};
use crate::graph::declare::desc::{BufferHandle, ImageHandle};
use crate::memory::{Buffer, Image, Sampler};
use crate::mesh::Mesh;
use crate::pipeline::{Blend, SpecKey, SpecValue, Specialization};
use crate::shader::ShaderModule;

/// Bytes held inline (push constants fit; a draw then allocates nothing).
const INLINE: usize = 128;

/// A draw's bytes: up to [`INLINE`] in place, more on the heap.
#[derive(Clone)]
pub(crate) enum Bytes {
    Inline(u8, [u8; INLINE]),
    Heap(Vec<u8>),
}

impl Default for Bytes {
    fn default() -> Self {
        Bytes::Inline(0, [0; INLINE])
    }
}

impl Bytes {
    #[inline]
    fn new(data: &[u8]) -> Self {
        if data.len() <= INLINE {
            let mut inline = [0; INLINE];
            inline[..data.len()].copy_from_slice(data);
            Bytes::Inline(data.len() as u8, inline)
        } else {
            Bytes::Heap(data.to_vec())
        }
    }

    pub(crate) fn as_slice(&self) -> &[u8] {
        match self {
            Bytes::Inline(len, data) => &data[..*len as usize],
            Bytes::Heap(v) => v,
        }
    }
}

impl std::fmt::Debug for Bytes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} bytes", self.as_slice().len())
    }
}

/// One declared draw; see [`PassBuilder::draw`](crate::graph::PassBuilder::draw).
#[derive(Debug, Clone)]
pub struct Draw<'a> {
    pub(crate) vertex: &'a ShaderModule,
    pub(crate) fragment: &'a ShaderModule,
    pub(crate) mesh: &'a Mesh,
    pub(crate) bindings: DrawBindings<'a>,
    pub(crate) push: Bytes,
    /// Per-draw uniform data: the block's name and its bytes, written into
    /// the frame's uniform arena.
    pub(crate) uniform: Option<(&'a str, Vec<u8>)>,
    /// The storage block its row is an element of (the shader indexes it
    /// by `gl_InstanceIndex`); the row's bytes are `push`'s (a draw with a
    /// row pushes nothing), so a `Draw` stays as small as it was.
    pub(crate) row: Option<&'a str>,
    /// A slice of a [`MeshPool`](crate::MeshPool)'s mesh: index count,
    /// first index, vertex offset.
    pub(crate) slice: Option<(u32, u32, i32)>,
    pub(crate) instances: u32,
    pub(crate) cull: vk::CullModeFlags,
    pub(crate) front_face: vk::FrontFace,
    pub(crate) blend: Blend,
    pub(crate) depth_write: bool,
    pub(crate) alpha_to_coverage: bool,
    pub(crate) specialization: Specialization,
}

impl<'a> Draw<'a> {
    /// Draws `mesh` with these shaders, once.
    #[inline]
    pub fn new(vertex: &'a ShaderModule, fragment: &'a ShaderModule, mesh: &'a Mesh) -> Self {
        Draw {
            vertex,
            fragment,
            mesh,
            bindings: DrawBindings::new(),
            push: Bytes::default(),
            uniform: None,
            row: None,
            slice: None,
            instances: mesh.instance_count,
            cull: vk::CullModeFlags::NONE,
            front_face: vk::FrontFace::COUNTER_CLOCKWISE,
            blend: Blend::Opaque,
            depth_write: true,
            alpha_to_coverage: false,
            specialization: Specialization::new(),
        }
    }

    /// Sets a specialization constant of its shaders, by name (`&str`) or
    /// constant_id (`u32`); the value is part of the pipeline's cache key.
    ///
    /// Both ways of getting `layout(constant_id = N)` constants work: SPIR-V
    /// that keeps them (glslc's, any `OpSpecConstant`) gets a
    /// `VkSpecializationInfo`; Lanterna's own GLSL path
    /// ([`ShaderModule::from_glsl`](crate::ShaderModule::from_glsl), and
    /// [`ShaderModule::from_glsl_source`](crate::ShaderModule::from_glsl_source)
    /// for `build::Shaders`' output) keeps naga's module and writes words with
    /// the values applied, once per set of values.
    pub fn specialize(mut self, key: impl Into<SpecKey>, value: impl Into<SpecValue>) -> Self {
        self.specialization.insert(key, value);
        self
    }

    /// Samples graph image `image` as the texture named `name`.
    #[inline]
    pub fn texture(mut self, name: &str, image: ImageHandle) -> Self {
        self.bindings
            .push((BindingName::new(name), Bound::GraphImage(image)));
        self
    }

    /// Reads graph buffer `buffer` as the storage buffer named `name`.
    #[inline]
    pub fn storage(mut self, name: &str, buffer: BufferHandle) -> Self {
        self.bindings
            .push((BindingName::new(name), Bound::GraphBuffer(buffer)));
        self
    }

    /// Binds an application image (already in `SHADER_READ_ONLY_OPTIMAL`).
    #[inline]
    pub fn external_image(mut self, name: &str, image: &'a Image) -> Self {
        self.bindings
            .push((BindingName::new(name), Bound::Image(image)));
        self
    }

    /// Binds an application buffer (uniform or storage) by name.
    #[inline]
    pub fn buffer(mut self, name: &str, buffer: &'a Buffer) -> Self {
        self.bindings
            .push((BindingName::new(name), Bound::Buffer(buffer)));
        self
    }

    /// Binds a top-level acceleration structure by name (a fragment
    /// shader's ray queries trace it; built before the frame, it needs no
    /// barrier).
    #[inline]
    pub fn acceleration_structure(
        mut self,
        name: &str,
        structure: &'a crate::memory::AccelerationStructure,
    ) -> Self {
        self.bindings
            .push((BindingName::new(name), Bound::Acceleration(structure)));
        self
    }

    /// Binds a sampler by name.
    #[inline]
    pub fn sampler(mut self, name: &str, sampler: &'a Sampler) -> Self {
        self.bindings
            .push((BindingName::new(name), Bound::Sampler(sampler)));
        self
    }

    /// Push-constant bytes, from offset 0 (in place of a row given before:
    /// see [`Draw::row`]).
    #[inline]
    pub fn push_constants(mut self, data: &[u8]) -> Self {
        self.row = None;
        self.push = Bytes::new(data);
        self
    }

    /// This draw's row of the storage block named `name`, a runtime-sized
    /// array its vertex shader indexes by `gl_InstanceIndex`
    /// (`readonly buffer Rows { Object rows[]; }`, `rows[gl_InstanceIndex]`):
    /// the row goes into the frame's row arena, and the draw is drawn with
    /// its row's index as `firstInstance`. Draws of a pass that share a
    /// pipeline, sets and mesh buffers and push nothing are drawn together,
    /// by one `vkCmdDrawIndexedIndirect` (one a run, with multi-draw
    /// indirect; a draw each without it), drawing what the draws one by
    /// one would. A draw with a row draws one instance and pushes no
    /// constants: the row and [`Draw::push_constants`] share the draw's
    /// bytes (the last call wins).
    #[inline]
    pub fn row(mut self, name: &'a str, data: &[u8]) -> Self {
        self.row = Some(name);
        self.push = Bytes::new(data);
        self
    }

    /// Draws one slice of a [`MeshPool`](crate::MeshPool) (whose
    /// [`MeshPool::mesh`](crate::MeshPool::mesh) is this draw's mesh):
    /// draws of different slices share the pool's buffers, so draws with
    /// rows batch across meshes.
    #[inline]
    pub fn slice(mut self, slice: &crate::MeshSlice) -> Self {
        self.slice = Some((slice.index_count, slice.first_index, slice.vertex_offset));
        self
    }

    /// This draw's own data for the uniform block named `name`: the bytes
    /// go into one host-visible buffer a frame slot (a linear arena), bound
    /// with a dynamic offset, so that a draw needs no buffer and no
    /// descriptor set of its own; for data larger than push constants hold.
    /// One block a draw (a second call replaces the first); the pipeline
    /// binds `name` as `UNIFORM_BUFFER_DYNAMIC`.
    #[inline]
    pub fn uniform_data(mut self, name: &'a str, data: &[u8]) -> Self {
        self.uniform = Some((name, data.to_vec()));
        self
    }

    /// Whether `other` needs the same pipeline (shaders, vertex layout,
    /// topology, fixed-function state, specialization, dynamic block):
    /// consecutive draws that do share one pipeline lookup.
    pub(crate) fn same_pipeline(&self, other: &Draw<'_>) -> bool {
        std::ptr::eq(self.vertex, other.vertex)
            && std::ptr::eq(self.fragment, other.fragment)
            && self.cull == other.cull
            && self.front_face == other.front_face
            && self.blend == other.blend
            && self.depth_write == other.depth_write
            && self.alpha_to_coverage == other.alpha_to_coverage
            && self.uniform.as_ref().map(|u| u.0) == other.uniform.as_ref().map(|u| u.0)
            && (std::ptr::eq(self.mesh, other.mesh) || self.mesh.same_layout(other.mesh))
            && self.specialization == other.specialization
    }

    /// Whether the graph may reorder this draw among its neighbours (an
    /// opaque draw that writes depth, in a pass with a depth attachment):
    /// blended and depth-less draws keep their place.
    pub(crate) fn reorderable(&self) -> bool {
        self.blend == Blend::Opaque && self.depth_write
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

    /// Which winding is the front face (clockwise for a mesh mirrored by a
    /// transform with a negative determinant).
    pub fn front_face(mut self, face: vk::FrontFace) -> Self {
        self.front_face = face;
        self
    }

    /// Blending; [`Blend::Alpha`] also turns depth writes off (the depth
    /// test stays), as see-through surfaces drawn back to front want.
    pub fn blend(mut self, blend: Blend) -> Self {
        self.blend = blend;
        self.depth_write = blend == Blend::Opaque;
        self
    }

    /// Whether the draw writes depth (on by default).
    pub fn depth_write(mut self, on: bool) -> Self {
        self.depth_write = on;
        self
    }

    /// Whether the fragment's alpha also sets its coverage in a
    /// multisampled pass (alpha-to-coverage: cut-out edges are smoothed);
    /// no effect with one sample a pixel.
    pub fn alpha_to_coverage(mut self, on: bool) -> Self {
        self.alpha_to_coverage = on;
        self
    }
}
