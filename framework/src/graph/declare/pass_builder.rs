//! Declaring one pass: its uses of the graph's resources, its draws and
//! dispatches, its queue, and its commands.

use crate::error::{GraphError, Result};
use crate::graph::declare::access::{Access, DepthLoad, LoadOp, ShaderUse};
use crate::graph::declare::builder::RenderGraph;
use crate::graph::declare::desc::Handle;
use crate::graph::declare::desc::{
    BufferHandle, ImageHandle, ImageRange, PassDesc, PassKind, ResourceKind, Use,
};

impl<'a> RenderGraph<'a> {
    /// Declares a graphics pass.
    pub fn add_pass(&mut self, name: &str) -> PassBuilder<'_, 'a> {
        self.new_pass(name, PassKind::Graphics)
    }

    /// Declares a compute pass.
    pub fn add_compute_pass(&mut self, name: &str) -> PassBuilder<'_, 'a> {
        self.new_pass(name, PassKind::Compute)
    }

    /// Declares a transfer pass (copies, blits, clears).
    pub fn add_transfer_pass(&mut self, name: &str) -> PassBuilder<'_, 'a> {
        self.new_pass(name, PassKind::Transfer)
    }

    fn new_pass(&mut self, name: &str, kind: PassKind) -> PassBuilder<'_, 'a> {
        let index = self.desc.passes.len();
        if self.pass_names.contains_key(name) {
            self.errors.push(GraphError::DuplicatePass {
                pass: name.to_string(),
            });
        } else {
            self.pass_names.insert(name.to_string(), index);
        }
        self.desc.passes.push(PassDesc {
            name: name.to_string(),
            kind,
            uses: Vec::new(),
            after: Vec::new(),
            async_queue: false,
        });
        self.records.push(None);
        self.draws.push(Vec::new());
        self.dispatches.push(Vec::new());
        self.pass_bindings.push(Vec::new());
        self.pass_sets.push(Vec::new());
        self.in_order.push(false);
        let index = self.desc.passes.len() - 1;
        PassBuilder { graph: self, index }
    }
}

/// Declares one pass's uses; ends with [`PassBuilder::record`] (or is
/// dropped, for a pass whose commands the graph needs none of).
pub struct PassBuilder<'g, 'a> {
    graph: &'g mut RenderGraph<'a>,
    index: usize,
}

impl<'a> PassBuilder<'_, 'a> {
    fn kind(&self) -> PassKind {
        self.graph.desc.passes[self.index].kind
    }

    fn shader_use(&self) -> ShaderUse {
        match self.kind() {
            PassKind::Compute => ShaderUse::Compute,
            _ => ShaderUse::Fragment,
        }
    }

    fn push(self, handle: Handle, access: Access, range: Option<ImageRange>) -> Self {
        let pass_name = self.graph.desc.passes[self.index].name.clone();
        let Some(id) = self.graph.check(handle, &format!("pass '{pass_name}'")) else {
            return self;
        };
        let resource = &self.graph.desc.resources[id];
        let ok = match (resource.kind, handle) {
            (ResourceKind::Image(_), Handle::Image(_)) => access.fits_image(),
            (ResourceKind::Buffer(_), Handle::Buffer(_)) => access.fits_buffer(),
            _ => false,
        };
        let kind = self.kind();
        let fits_pass = match access {
            Access::ColorAttachment(_)
            | Access::ResolveTarget
            | Access::DepthAttachment(_)
            | Access::DepthRead => kind == PassKind::Graphics,
            Access::TransferSrc | Access::TransferDst => kind == PassKind::Transfer,
            _ => kind != PassKind::Transfer,
        };
        if !ok || !fits_pass {
            let name = resource.name.clone();
            self.graph.errors.push(GraphError::WrongAccess {
                pass: pass_name,
                kind: format!("{kind:?}"),
                resource: name,
                access: format!("{access:?}"),
            });
            return self;
        }
        let range = range.unwrap_or_else(|| self.graph.desc.full_range(id));
        if let ResourceKind::Image(info) = resource.kind {
            if !range.fits(&info) {
                let name = resource.name.clone();
                self.graph.errors.push(GraphError::OutsideImage {
                    pass: pass_name,
                    range: format!("{range:?}"),
                    image: name,
                    info: format!("{info:?}"),
                });
                return self;
            }
        }
        if let Some(e) = self.sample_mismatch(id, access) {
            self.graph.errors.push(e);
            return self;
        }
        self.graph.desc.passes[self.index].uses.push(Use {
            resource: id,
            access,
            range,
        });
        self
    }

    /// An error where attachment `id` has another sample count than an
    /// attachment this pass already renders to (colour and depth
    /// attachments of one rendering share theirs).
    fn sample_mismatch(&self, id: usize, access: Access) -> Option<GraphError> {
        let attachment = |a: Access| {
            matches!(
                a,
                Access::ColorAttachment(_) | Access::DepthAttachment(_) | Access::DepthRead
            )
        };
        if !attachment(access) {
            return None;
        }
        let resources = &self.graph.desc.resources;
        let samples = |r: usize| match resources[r].kind {
            ResourceKind::Image(info) => info.samples,
            ResourceKind::Buffer(_) => 1,
        };
        let pass = &self.graph.desc.passes[self.index];
        let other = pass
            .uses
            .iter()
            .find(|u| attachment(u.access) && samples(u.resource) != samples(id))?;
        Some(GraphError::SampleCountMismatch {
            pass: pass.name.clone(),
            first: resources[other.resource].name.clone(),
            first_samples: samples(other.resource),
            second: resources[id].name.clone(),
            second_samples: samples(id),
        })
    }

    /// Samples `image` (all of it) in the pass's shader stage.
    pub fn read(self, image: ImageHandle) -> Self {
        let s = self.shader_use();
        self.push(image.into(), Access::Sampled(s), None)
    }

    /// Samples one mip level of `image`.
    pub fn read_mip(self, image: ImageHandle, level: u32) -> Self {
        let range = self.mip_range(image, level);
        let s = self.shader_use();
        self.push(image.into(), Access::Sampled(s), range)
    }

    fn mip_range(&self, image: ImageHandle, level: u32) -> Option<ImageRange> {
        match self.graph.desc.resources.get(image.id).map(|r| r.kind) {
            Some(ResourceKind::Image(info)) if image.graph == self.graph.id => {
                Some(ImageRange::mip(level, &info))
            }
            _ => None,
        }
    }

    /// Renders to `image` as the next color attachment.
    pub fn write_color(self, image: ImageHandle, load: LoadOp) -> Self {
        self.push(image.into(), Access::ColorAttachment(load), None)
    }

    /// Renders to `multisampled` (an image of 2 or more samples) as the
    /// next color attachment and resolves it into `target` (one sample, the
    /// same format and size) when the pass ends: MSAA. The multisampled
    /// image is usually a transient the graph aliases; its depth
    /// attachment must have as many samples.
    pub fn write_color_resolved(
        self,
        multisampled: ImageHandle,
        load: LoadOp,
        target: ImageHandle,
    ) -> Self {
        self.push(multisampled.into(), Access::ColorAttachment(load), None)
            .push(target.into(), Access::ResolveTarget, None)
    }

    /// Renders to one mip level of `image` as the next color attachment.
    pub fn write_color_mip(self, image: ImageHandle, level: u32, load: LoadOp) -> Self {
        let range = self.mip_range(image, level);
        self.push(image.into(), Access::ColorAttachment(load), range)
    }

    /// Depth-tests against and writes `image`.
    pub fn depth(self, image: ImageHandle, load: DepthLoad) -> Self {
        self.push(image.into(), Access::DepthAttachment(load), None)
    }

    /// Reads a storage image or buffer.
    pub fn storage_read(self, resource: impl Into<Handle>) -> Self {
        let s = self.shader_use();
        self.push(resource.into(), Access::StorageRead(s), None)
    }

    /// Writes a storage image or buffer.
    pub fn storage_write(self, resource: impl Into<Handle>) -> Self {
        let s = self.shader_use();
        self.push(resource.into(), Access::StorageWrite(s), None)
    }

    /// Writes one mip level of a storage image.
    pub fn storage_write_mip(self, image: ImageHandle, level: u32) -> Self {
        let range = self.mip_range(image, level);
        let s = self.shader_use();
        self.push(image.into(), Access::StorageWrite(s), range)
    }

    /// Reads and writes a storage image or buffer.
    pub fn storage_read_write(self, resource: impl Into<Handle>) -> Self {
        let s = self.shader_use();
        self.push(resource.into(), Access::StorageReadWrite(s), None)
    }

    /// Reads a uniform buffer.
    pub fn uniform(self, buffer: BufferHandle) -> Self {
        let s = self.shader_use();
        self.push(buffer.into(), Access::Uniform(s), None)
    }

    /// Reads a vertex buffer.
    pub fn vertex_buffer(self, buffer: BufferHandle) -> Self {
        self.push(buffer.into(), Access::VertexBuffer, None)
    }

    /// Reads an index buffer.
    pub fn index_buffer(self, buffer: BufferHandle) -> Self {
        self.push(buffer.into(), Access::IndexBuffer, None)
    }

    /// Reads `buffer` as indirect commands (`Rendering::draw_indirect`,
    /// `draw_indexed_indirect`, or an indirect dispatch): the graph orders it
    /// after the pass that wrote them, with the DRAW_INDIRECT stage's
    /// barrier, and gives a graph buffer INDIRECT_BUFFER usage.
    pub fn indirect_read(self, buffer: BufferHandle) -> Self {
        self.push(buffer.into(), Access::IndirectRead, None)
    }

    /// The source of a copy or blit (transfer passes).
    pub fn copy_src(self, resource: impl Into<Handle>) -> Self {
        self.push(resource.into(), Access::TransferSrc, None)
    }

    /// The destination of a copy, blit or clear (transfer passes).
    pub fn copy_dst(self, resource: impl Into<Handle>) -> Self {
        self.push(resource.into(), Access::TransferDst, None)
    }

    /// Any use, with an explicit range (`None`: all of it).
    pub fn access(
        self,
        resource: impl Into<Handle>,
        access: Access,
        range: Option<ImageRange>,
    ) -> Self {
        self.push(resource.into(), access, range)
    }

    /// Binds `name` for every declared draw of this pass whose shaders
    /// declare it (the camera, the lights): written into a descriptor set
    /// once for the pass, so that a draw names only what is its own (a
    /// draw's binding of the same name wins). A graph image or buffer
    /// becomes a read of this pass. A name that no draw's shaders declare
    /// is a [`GraphError::UnusedPassBinding`].
    pub fn bind(
        mut self,
        name: &str,
        resource: impl Into<crate::graph::declare::bound::Bound<'a>>,
    ) -> Self {
        let bound = resource.into();
        self.graph.check_bound_structure(self.index, &bound);
        self = match bound {
            crate::graph::declare::bound::Bound::GraphImage(h) => self.read(h),
            crate::graph::declare::bound::Bound::GraphBuffer(h) => self.storage_read(h),
            _ => self,
        };
        let list = &mut self.graph.pass_bindings[self.index];
        match list.iter_mut().find(|(n, _)| n == name) {
            Some(entry) => entry.1 = bound,
            None => list.push((name.into(), bound)),
        }
        self
    }

    /// Binds a whole descriptor set — a [`BindlessHeap`](crate::BindlessHeap)
    /// — for every declared draw of this pass whose pipeline declares set
    /// `set.index()` with the same bindings: bound once for the pass, not
    /// written per draw. A draw whose pipeline has a heap's set (a
    /// runtime-sized array) and no such set here is an error at run.
    pub fn bind_set(self, set: &'a impl crate::descriptors::BindableSet) -> Self {
        let entry = crate::graph::declare::bound::PassSet {
            index: set.index(),
            raw: set.raw(),
            bindings: set.bindings(),
        };
        let list = &mut self.graph.pass_sets[self.index];
        list.retain(|s| s.index != entry.index);
        list.push(entry);
        self
    }

    /// Keeps this pass's declared draws in the order they were declared.
    /// By default the graph orders the opaque draws that write depth (in
    /// a pass with a depth attachment) by pipeline, descriptor sets and
    /// mesh, so each is bound once; blended draws, draws that do not write
    /// depth and draws of passes without depth always keep their place.
    pub fn draw_in_order(self) -> Self {
        self.graph.in_order[self.index] = true;
        self
    }

    /// Adds a declared draw: the graph builds its pipeline by reflection
    /// (attachment formats from this pass, vertex layout and topology from
    /// the mesh), caches it, writes its bindings by name and draws; graph
    /// textures and storage buffers it names become reads of this pass.
    /// Draws run before the record closure if there is one, ordered as
    /// [`PassBuilder::draw_in_order`] says.
    #[inline]
    pub fn draw(mut self, draw: crate::graph::declare::draw::Draw<'a>) -> Self {
        if self.kind() != PassKind::Graphics {
            let name = self.graph.desc.passes[self.index].name.clone();
            self.graph
                .errors
                .push(GraphError::DrawOutsideGraphics { pass: name });
            return self;
        }
        for (_, bound) in &draw.bindings {
            self.graph.check_bound_structure(self.index, bound);
            self = match *bound {
                crate::graph::declare::bound::Bound::GraphImage(h) => self.read(h),
                crate::graph::declare::bound::Bound::GraphBuffer(h) => self.storage_read(h),
                _ => self,
            };
        }
        let list = &mut self.graph.draws[self.index];
        if list.capacity() == 0 {
            *list = crate::graph::declare::draw_storage::take();
        }
        list.push(draw);
        self
    }

    /// Adds a declared dispatch (compute passes): its bindings are checked
    /// by name against the pipeline's shader (an unknown name, or a name
    /// bound as another kind, is a [`GraphError`] when the graph compiles),
    /// become this pass's uses (so the graph places their barriers), and
    /// are written into descriptor sets the runner keeps until the frame
    /// ends. Dispatches run in order, before the record closure if any.
    pub fn dispatch(mut self, dispatch: crate::graph::declare::dispatch::Dispatch<'a>) -> Self {
        let name = self.graph.desc.passes[self.index].name.clone();
        if self.kind() != PassKind::Compute {
            self.graph
                .errors
                .push(GraphError::DispatchOutsideCompute { pass: name });
            return self;
        }
        for b in &dispatch.bindings {
            self.graph.check_bound_structure(self.index, &b.bound);
        }
        match dispatch.uses(&name) {
            Ok(uses) => {
                for (handle, access, level) in uses {
                    let range = level.and_then(|(image, l)| self.mip_range(image, l));
                    self = self.push(handle, access, range);
                }
                self.graph.dispatches[self.index].push(dispatch);
            }
            Err(e) => self.graph.errors.push(e),
        }
        self
    }

    /// Runs this compute or transfer pass on the async compute queue when
    /// the runner has one ([`GraphRunner::set_async_queue`](crate::graph::GraphRunner::set_async_queue)),
    /// beside the main queue's passes: the plan splits the frame into
    /// submissions of each queue, ordered by timeline semaphores where
    /// they depend on each other, and moves queue-family ownership of what
    /// crosses (a release on one queue, the acquire on the other). Without
    /// an async queue it runs on the main queue, and the plan is the one
    /// it would be without this call. A graphics pass cannot ask
    /// ([`GraphError::AsyncGraphics`]).
    pub fn on_async_queue(self) -> Self {
        if self.kind() == PassKind::Graphics {
            let name = self.graph.desc.passes[self.index].name.clone();
            self.graph
                .errors
                .push(GraphError::AsyncGraphics { pass: name });
            return self;
        }
        self.graph.desc.passes[self.index].async_queue = true;
        self
    }

    /// Runs after the pass named `name`, besides the data dependencies.
    pub fn after(self, name: &str) -> Self {
        self.graph.after_names.push((self.index, name.to_string()));
        self
    }

    /// The commands of the pass, recorded when the graph executes.
    pub fn record(
        self,
        record: impl FnOnce(&mut crate::graph::declare::pass_context::PassContext<'_, '_, '_>) -> Result<()>
            + 'a,
    ) {
        self.graph.records[self.index] = Some(Box::new(record));
    }
}
