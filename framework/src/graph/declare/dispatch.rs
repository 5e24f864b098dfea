//! Declared dispatches: a compute pass names its pipeline's resources by
//! name, the graph registers the uses (so it places the barriers), writes
//! and keeps the descriptor sets, and sizes the dispatch from the shader's
//! workgroup size. A ray-tracing pipeline's trace is declared the same way
//! ([`Dispatch::ray_tracing`]).

use crate::error::GraphError;
use crate::graph::declare::access::{Access, ShaderUse};
use crate::graph::declare::bound::{declared_names, Bound};
use crate::graph::declare::desc::{BufferHandle, Handle, ImageHandle};
use crate::memory::{Buffer, Image, Sampler};
use crate::pipeline::{ComputePipeline, LayoutSource, RayTracingPipeline};
use crate::reflect::DescriptorKind;

/// What a dispatch runs: a compute pipeline's workgroups or a ray-tracing
/// pipeline's rays.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Dispatched<'a> {
    /// Workgroups of a compute shader.
    Compute(&'a ComputePipeline),
    /// Rays of a ray-generation shader.
    Rays(&'a RayTracingPipeline),
}

impl<'a> Dispatched<'a> {
    pub(crate) fn layout(self) -> &'a dyn LayoutSource {
        match self {
            Dispatched::Compute(p) => p,
            Dispatched::Rays(p) => p,
        }
    }

    fn workgroup_size(self) -> [u32; 3] {
        match self {
            Dispatched::Compute(p) => p.workgroup_size(),
            Dispatched::Rays(_) => [1, 1, 1],
        }
    }

    /// The stage its shaders' uses are in.
    fn shader_use(self) -> ShaderUse {
        match self {
            Dispatched::Compute(_) => ShaderUse::Compute,
            Dispatched::Rays(_) => ShaderUse::RayTracing,
        }
    }
}

/// How many workgroups a dispatch runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Groups {
    /// Exactly this many workgroups in x, y and z.
    Count([u32; 3]),
    /// Enough workgroups to cover this many invocations in x, y and z: each
    /// divided by the shader's workgroup size, rounded up.
    Cover([u32; 3]),
}

impl Groups {
    /// The workgroup counts for a shader of workgroup size `size`.
    pub fn counts(self, size: [u32; 3]) -> [u32; 3] {
        match self {
            Groups::Count(c) => c,
            Groups::Cover(n) => [0, 1, 2].map(|k| n[k].div_ceil(size[k].max(1))),
        }
    }
}

/// What a binding of a dispatch is, as the shader must declare it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Want {
    StorageImage,
    Texture,
    AnyBuffer,
    StorageBuffer,
    Any,
}

impl Want {
    fn fits(self, kind: DescriptorKind) -> bool {
        use DescriptorKind as K;
        match self {
            Want::StorageImage => kind == K::StorageImage,
            Want::Texture => matches!(kind, K::SampledImage | K::CombinedImageSampler),
            Want::AnyBuffer => matches!(kind, K::UniformBuffer | K::StorageBuffer),
            Want::StorageBuffer => kind == K::StorageBuffer,
            Want::Any => true,
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Want::StorageImage => "a storage image",
            Want::Texture => "a texture",
            Want::AnyBuffer => "a buffer",
            Want::StorageBuffer => "a storage buffer",
            Want::Any => "a resource",
        }
    }
}

fn describe_kind(kind: DescriptorKind) -> String {
    use DescriptorKind as K;
    match kind {
        K::UniformBuffer => "a uniform buffer".into(),
        K::StorageBuffer => "a storage buffer".into(),
        K::CombinedImageSampler | K::SampledImage => "a texture".into(),
        K::StorageImage => "a storage image".into(),
        K::Sampler => "a sampler".into(),
        other => format!("{other:?}"),
    }
}

/// A graph resource a binding uses, and how (given the shader stage).
type GraphUse = (Handle, fn(ShaderUse) -> Access);

/// A use a dispatch registers: the resource, the access, and the one mip
/// level it covers, if it covers one level only.
pub(crate) type DispatchUse = (Handle, Access, Option<(ImageHandle, u32)>);

/// One binding: its name, what it is bound to, what the shader must
/// declare, and the graph use it registers (if any).
#[derive(Debug, Clone)]
pub(crate) struct Binding<'a> {
    pub(crate) name: String,
    pub(crate) bound: Bound<'a>,
    want: Want,
    access: Option<GraphUse>,
    /// The one mip level the use covers (a level of a storage image).
    level: Option<(ImageHandle, u32)>,
}

/// One declared compute dispatch; see
/// [`PassBuilder::dispatch`](crate::graph::PassBuilder::dispatch).
///
/// ```no_run
/// # use lanterna::prelude::*;
/// # fn f(ctx: &Context, pipeline: &ComputePipeline) -> lanterna::Result<()> {
/// let mut graph = RenderGraph::new();
/// let field = graph.image(
///     "field",
///     ImageInfo::new_2d(vk::Format::R32G32B32A32_SFLOAT, 256, 256),
/// );
/// graph.add_compute_pass("simulate").dispatch(
///     Dispatch::new(pipeline)
///         .storage_image("field", field) // `image2D field` in the shader
///         .push_constants(&1.5f32.to_le_bytes())
///         .groups_for(256, 256), // 256×256 invocations / local_size, rounded up
/// );
/// graph.output(field, Output::Readback);
/// GraphRunner::new(ctx)?.run(graph)?;
/// # Ok(()) }
/// ```
#[derive(Debug, Clone)]
pub struct Dispatch<'a> {
    pub(crate) pipeline: Dispatched<'a>,
    pub(crate) bindings: Vec<Binding<'a>>,
    pub(crate) push: Vec<u8>,
    pub(crate) groups: Groups,
}

impl<'a> Dispatch<'a> {
    /// Dispatches `pipeline`: one workgroup until [`Dispatch::groups`] or
    /// [`Dispatch::groups_for`] says otherwise.
    pub fn new(pipeline: &'a ComputePipeline) -> Self {
        Dispatch {
            pipeline: Dispatched::Compute(pipeline),
            bindings: Vec::new(),
            push: Vec::new(),
            groups: Groups::Count([1, 1, 1]),
        }
    }

    /// Traces rays of ray-tracing `pipeline` (one ray until
    /// [`Dispatch::trace_rays`] says how many), through its shader binding
    /// table. Its bindings are named as a compute dispatch's are, and its
    /// uses are in the ray-tracing stage. Declare it on a compute pass.
    ///
    /// ```no_run
    /// # use lanterna::prelude::*;
    /// # use lanterna::pipeline::RayTracingPipeline;
    /// # fn f(ctx: &Context, rt: &RayTracingPipeline, tlas: &lanterna::memory::AccelerationStructure) -> lanterna::Result<()> {
    /// let mut graph = RenderGraph::new();
    /// let picture = graph.image("picture", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 320, 240));
    /// graph.add_compute_pass("trace").dispatch(
    ///     Dispatch::ray_tracing(rt)
    ///         .acceleration_structure("scene", tlas)
    ///         .storage_image("target_image", picture)
    ///         .trace_rays(320, 240, 1),
    /// );
    /// graph.output(picture, Output::Readback);
    /// GraphRunner::new(ctx)?.run(graph)?;
    /// # Ok(()) }
    /// ```
    pub fn ray_tracing(pipeline: &'a RayTracingPipeline) -> Self {
        Dispatch {
            pipeline: Dispatched::Rays(pipeline),
            bindings: Vec::new(),
            push: Vec::new(),
            groups: Groups::Count([1, 1, 1]),
        }
    }

    /// Launches `width`×`height`×`depth` rays (a ray-tracing dispatch; on
    /// a compute one, that many workgroups). The size is checked against
    /// the device's limits when recorded.
    pub fn trace_rays(mut self, width: u32, height: u32, depth: u32) -> Self {
        self.groups = Groups::Count([width, height, depth]);
        self
    }

    fn bind(mut self, name: &str, bound: Bound<'a>, want: Want, access: Option<GraphUse>) -> Self {
        let level = match bound {
            Bound::GraphImageLevel(h, l) => Some((h, l)),
            _ => None,
        };
        self.bindings.push(Binding {
            name: name.to_string(),
            bound,
            want,
            access,
            level,
        });
        self
    }

    /// Mip level `level` of graph image `image` (every layer; a cube as a
    /// 2D array) as the storage image named `name`, which the shader
    /// writes: a mip chain filled level by level, one dispatch each. The
    /// graph tracks the level alone, so the dispatches of different levels
    /// need no barrier between them.
    pub fn storage_image_level(self, name: &str, image: ImageHandle, level: u32) -> Self {
        let access: fn(ShaderUse) -> Access = Access::StorageWrite;
        self.bind(
            name,
            Bound::GraphImageLevel(image, level),
            Want::StorageImage,
            Some((image.into(), access)),
        )
    }

    /// Mip level `level` of graph image `image` as the storage image named
    /// `name`, read only: the level above, when a chain is reduced level
    /// by level (a depth pyramid).
    pub fn storage_image_level_read(self, name: &str, image: ImageHandle, level: u32) -> Self {
        let access: fn(ShaderUse) -> Access = Access::StorageRead;
        self.bind(
            name,
            Bound::GraphImageLevel(image, level),
            Want::StorageImage,
            Some((image.into(), access)),
        )
    }

    /// Graph image `image` as the storage image named `name`, which the
    /// shader writes (all of it, or what it does not write is undefined).
    pub fn storage_image(self, name: &str, image: ImageHandle) -> Self {
        let access: fn(ShaderUse) -> Access = Access::StorageWrite;
        self.bind(
            name,
            Bound::GraphImage(image),
            Want::StorageImage,
            Some((image.into(), access)),
        )
    }

    /// Graph image `image` as the storage image named `name`, read only.
    pub fn storage_image_read(self, name: &str, image: ImageHandle) -> Self {
        let access: fn(ShaderUse) -> Access = Access::StorageRead;
        self.bind(
            name,
            Bound::GraphImage(image),
            Want::StorageImage,
            Some((image.into(), access)),
        )
    }

    /// Graph image `image` as the storage image named `name`, read and
    /// written in place.
    pub fn storage_image_read_write(self, name: &str, image: ImageHandle) -> Self {
        let access: fn(ShaderUse) -> Access = Access::StorageReadWrite;
        self.bind(
            name,
            Bound::GraphImage(image),
            Want::StorageImage,
            Some((image.into(), access)),
        )
    }

    /// Samples graph image `image` as the texture named `name`.
    pub fn texture(self, name: &str, image: ImageHandle) -> Self {
        let access: fn(ShaderUse) -> Access = Access::Sampled;
        self.bind(
            name,
            Bound::GraphImage(image),
            Want::Texture,
            Some((image.into(), access)),
        )
    }

    /// Reads graph buffer `buffer` as the uniform or storage buffer named
    /// `name` (the use follows the shader's declaration).
    pub fn buffer(self, name: &str, buffer: BufferHandle) -> Self {
        // Refined to Uniform when the shader declares a uniform block.
        let access: fn(ShaderUse) -> Access = Access::StorageRead;
        self.bind(
            name,
            Bound::GraphBuffer(buffer),
            Want::AnyBuffer,
            Some((buffer.into(), access)),
        )
    }

    /// Graph buffer `buffer` as the storage buffer named `name`, which the
    /// shader writes.
    pub fn storage_buffer(self, name: &str, buffer: BufferHandle) -> Self {
        let access: fn(ShaderUse) -> Access = Access::StorageWrite;
        self.bind(
            name,
            Bound::GraphBuffer(buffer),
            Want::StorageBuffer,
            Some((buffer.into(), access)),
        )
    }

    /// Graph buffer `buffer` as the storage buffer named `name`, read and
    /// written in place.
    pub fn storage_buffer_read_write(self, name: &str, buffer: BufferHandle) -> Self {
        let access: fn(ShaderUse) -> Access = Access::StorageReadWrite;
        self.bind(
            name,
            Bound::GraphBuffer(buffer),
            Want::StorageBuffer,
            Some((buffer.into(), access)),
        )
    }

    /// Binds an application image by name: sampled, it must be in
    /// `SHADER_READ_ONLY_OPTIMAL`; as a storage image, in `GENERAL`. The
    /// graph places no barrier for it.
    pub fn external_image(self, name: &str, image: &'a Image) -> Self {
        self.bind(name, Bound::Image(image), Want::Any, None)
    }

    /// Binds an application buffer (uniform or storage) by name; the graph
    /// places no barrier for it.
    pub fn external_buffer(self, name: &str, buffer: &'a Buffer) -> Self {
        self.bind(name, Bound::Buffer(buffer), Want::AnyBuffer, None)
    }

    /// Binds a sampler by name.
    pub fn sampler(self, name: &str, sampler: &'a Sampler) -> Self {
        self.bind(name, Bound::Sampler(sampler), Want::Any, None)
    }

    /// Binds a top-level acceleration structure by name (what the
    /// shader's ray queries trace). Built before the frame (its build
    /// waited for), it needs no barrier.
    pub fn acceleration_structure(
        self,
        name: &str,
        structure: &'a crate::memory::AccelerationStructure,
    ) -> Self {
        self.bind(name, Bound::Acceleration(structure), Want::Any, None)
    }

    /// Binds a top-level acceleration structure by name and traces it as
    /// `handle` ([`RenderGraph::import_acceleration_structure`](crate::graph::RenderGraph::import_acceleration_structure)):
    /// the graph orders this pass after the pass that refits it, with the
    /// barrier between.
    pub fn trace(
        self,
        name: &str,
        structure: &'a crate::memory::AccelerationStructure,
        handle: BufferHandle,
    ) -> Self {
        let access: fn(ShaderUse) -> Access = Access::AccelerationRead;
        self.bind(
            name,
            Bound::Acceleration(structure),
            Want::Any,
            Some((handle.into(), access)),
        )
    }

    /// Push-constant bytes, from offset 0.
    pub fn push_constants(mut self, data: &[u8]) -> Self {
        self.push = data.to_vec();
        self
    }

    /// Runs exactly `x`×`y`×`z` workgroups.
    pub fn groups(mut self, x: u32, y: u32, z: u32) -> Self {
        self.groups = Groups::Count([x, y, z]);
        self
    }

    /// Runs enough workgroups for `width`×`height` invocations, from the
    /// shader's workgroup size (`local_size_x/y`, specialized or not).
    pub fn groups_for(self, width: u32, height: u32) -> Self {
        self.groups_for_3d(width, height, 1)
    }

    /// Runs enough workgroups for `width`×`height`×`depth` invocations
    /// (the layers of a cubemap as depth, say).
    pub fn groups_for_3d(mut self, width: u32, height: u32, depth: u32) -> Self {
        self.groups = Groups::Cover([width, height, depth]);
        self
    }

    /// The workgroup counts this dispatch records (the rays of a
    /// ray-tracing dispatch).
    pub fn group_counts(&self) -> [u32; 3] {
        self.groups.counts(self.pipeline.workgroup_size())
    }

    /// Checks every name against the pipeline's layout; returns the uses
    /// the pass registers (a uniform block read as `Uniform`).
    pub(crate) fn uses(&self, pass: &str) -> std::result::Result<Vec<DispatchUse>, GraphError> {
        let layout = self.pipeline.layout().resources();
        let stage = self.pipeline.shader_use();
        let mut uses = Vec::new();
        for b in &self.bindings {
            let Some((_, declared)) = layout.find(&b.name) else {
                return Err(GraphError::UnknownBinding {
                    pass: pass.to_string(),
                    name: b.name.clone(),
                    declared: declared_names(layout),
                });
            };
            if !b.want.fits(declared.kind) {
                return Err(GraphError::BindingKind {
                    pass: pass.to_string(),
                    pipeline: self.pipeline.layout().pipeline_name().to_string(),
                    name: b.name.clone(),
                    declared: describe_kind(declared.kind),
                    given: b.want.describe().to_string(),
                });
            }
            if let Some((handle, access)) = b.access {
                let access = if declared.kind == DescriptorKind::UniformBuffer {
                    Access::Uniform(stage)
                } else {
                    access(stage)
                };
                uses.push((handle, access, b.level));
            }
        }
        Ok(uses)
    }
}
