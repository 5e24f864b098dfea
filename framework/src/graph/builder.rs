//! The declaration API: a graph that reads like the frame.

use std::sync::atomic::{AtomicU64, Ordering};

use ash::vk;

use super::access::{Access, DepthLoad, LoadOp, ShaderUse};
use super::declare::{
    BufferHandle, GraphDesc, HistoryDesc, HistoryInit, HistoryRole, ImageHandle, ImageInfo,
    ImageRange, Origin, Output, PassDesc, PassKind, ResourceDesc, ResourceId, ResourceKind,
    ResourceState, Use,
};
use super::pass_context::{Imported, RecordFn};
use super::plan::{self, Plan};
use crate::error::{GraphError, Result};
use crate::memory::{Buffer, Image};

static NEXT_GRAPH: AtomicU64 = AtomicU64::new(1);

/// A render graph being declared: resources, passes and outputs. Compile it
/// to a [`Plan`] (plain data), or hand it to a
/// [`GraphRunner`](super::GraphRunner) to compile (cached by shape) and
/// execute.
pub struct RenderGraph<'a> {
    pub(crate) id: u64,
    pub(crate) desc: GraphDesc,
    pub(crate) records: Vec<Option<RecordFn<'a>>>,
    pub(crate) draws: Vec<Vec<super::draw::Draw<'a>>>,
    pub(crate) dispatches: Vec<Vec<super::dispatch::Dispatch<'a>>>,
    /// Each pass's bindings shared by all its declared draws.
    pub(crate) pass_bindings: Vec<Vec<(String, super::bind::Bound<'a>)>>,
    /// Passes whose declared draws keep their declaration order.
    pub(crate) in_order: Vec<bool>,
    pub(crate) imported: Vec<Option<Imported<'a>>>,
    after_names: Vec<(usize, String)>,
    /// Pass names → the first pass of that name (declaring stays linear).
    pass_names: std::collections::HashMap<String, usize>,
    errors: Vec<GraphError>,
}

impl Default for RenderGraph<'_> {
    fn default() -> Self {
        Self::new()
    }
}

/// The two handles of a history image ([`RenderGraph::history_image`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct History {
    /// This frame's image: write it.
    pub current: ImageHandle,
    /// Last frame's image: read it.
    pub previous: ImageHandle,
}

/// Either kind of handle, for calls that take both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Handle {
    /// An image.
    Image(ImageHandle),
    /// A buffer.
    Buffer(BufferHandle),
}

impl From<ImageHandle> for Handle {
    fn from(h: ImageHandle) -> Self {
        Handle::Image(h)
    }
}

impl From<BufferHandle> for Handle {
    fn from(h: BufferHandle) -> Self {
        Handle::Buffer(h)
    }
}

impl Handle {
    fn parts(self) -> (u64, ResourceId) {
        match self {
            Handle::Image(h) => (h.graph, h.id),
            Handle::Buffer(h) => (h.graph, h.id),
        }
    }
}

impl<'a> RenderGraph<'a> {
    /// An empty graph.
    pub fn new() -> Self {
        RenderGraph {
            id: NEXT_GRAPH.fetch_add(1, Ordering::Relaxed),
            desc: GraphDesc::default(),
            records: Vec::new(),
            draws: Vec::new(),
            dispatches: Vec::new(),
            pass_bindings: Vec::new(),
            in_order: Vec::new(),
            imported: Vec::new(),
            after_names: Vec::new(),
            pass_names: std::collections::HashMap::new(),
            errors: Vec::new(),
        }
    }

    fn add_resource(
        &mut self,
        name: &str,
        kind: ResourceKind,
        origin: Origin,
        imported: Option<Imported<'a>>,
    ) -> ResourceId {
        self.desc.resources.push(ResourceDesc {
            name: name.to_string(),
            kind,
            origin,
            output: None,
        });
        self.imported.push(imported);
        self.desc.resources.len() - 1
    }

    /// A transient image, created (and perhaps aliased) by the graph.
    pub fn image(&mut self, name: &str, info: ImageInfo) -> ImageHandle {
        if info.width == 0 || info.height == 0 || info.mip_levels == 0 || info.layers == 0 {
            self.errors.push(GraphError::EmptyImage {
                image: name.to_string(),
                info: format!("{info:?}"),
            });
        }
        if !(info.samples.is_power_of_two() && info.samples <= 64) {
            self.errors.push(GraphError::InvalidSamples {
                image: name.to_string(),
                samples: info.samples,
            });
        }
        let id = self.add_resource(name, ResourceKind::Image(info), Origin::Transient, None);
        ImageHandle { graph: self.id, id }
    }

    /// A history image: two images the runner keeps across frames and
    /// swaps after each, so that a pass writes this frame's
    /// ([`History::current`]) and reads last frame's
    /// ([`History::previous`]): TAA, temporal accumulation, exposure
    /// adaptation. They are never aliased; their layout and access carry
    /// over from frame to frame, so a graph of one shape compiles to one
    /// plan every frame. The first frame (and the first after `info`
    /// changes: a resize) finds `previous` as `init` says. `previous` is
    /// read only; neither image can be an output (copy `current` into one
    /// in a pass).
    ///
    /// ```
    /// use lanterna::graph::{GraphRunner, HistoryInit, ImageInfo, LoadOp, Output, RenderGraph};
    /// use lanterna::{vk, Context};
    ///
    /// # fn main() -> lanterna::Result<()> {
    /// let ctx = Context::new()?;
    /// let mut runner = GraphRunner::new(&ctx)?;
    /// for frame in 0..3 {
    ///     let mut graph = RenderGraph::new();
    ///     let info = ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 8, 8);
    ///     let taa = graph.history_image("taa", info, HistoryInit::Clear([0.0; 4]));
    ///     let shown = graph.image("shown", info);
    ///     graph
    ///         .add_transfer_pass("accumulate")
    ///         .copy_src(taa.previous)
    ///         .copy_dst(taa.current)
    ///         .copy_dst(shown)
    ///         .record(move |cx| {
    ///             let (previous, current) = (cx.image(taa.previous)?, cx.image(taa.current)?);
    ///             let shown = cx.image(shown)?;
    ///             let valid = cx.history_valid(taa.previous);
    ///             let rec = cx.commands()?;
    ///             assert!(valid);
    ///             rec.blit_image(previous, current)?;
    ///             rec.blit_image(previous, shown)
    ///         });
    ///     graph.output(shown, Output::Readback);
    ///     let out = runner.run(graph)?;
    ///     assert_eq!(out.rgba8(shown)?.get_pixel(0, 0).0, [0, 0, 0, 0]);
    /// }
    /// # Ok(())
    /// # }
    /// ```
    pub fn history_image(&mut self, name: &str, info: ImageInfo, init: HistoryInit) -> History {
        if info.width == 0 || info.height == 0 || info.mip_levels == 0 || info.layers == 0 {
            self.errors.push(GraphError::EmptyImage {
                image: name.to_string(),
                info: format!("{info:?}"),
            });
        }
        if info.samples != 1 {
            self.errors.push(GraphError::InvalidSamples {
                image: name.to_string(),
                samples: info.samples,
            });
        }
        if self.desc.histories.iter().any(|h| h.name == name) {
            self.errors.push(GraphError::DuplicateHistory {
                history: name.to_string(),
            });
        }
        let pair = self.desc.histories.len();
        let kind = ResourceKind::Image(info);
        let current = self.add_resource(
            name,
            kind,
            Origin::History(pair, HistoryRole::Current),
            None,
        );
        let previous = self.add_resource(
            &format!("{name} (previous)"),
            kind,
            Origin::History(pair, HistoryRole::Previous),
            None,
        );
        self.desc.histories.push(HistoryDesc {
            name: name.to_string(),
            current,
            previous,
            init,
        });
        History {
            current: ImageHandle {
                graph: self.id,
                id: current,
            },
            previous: ImageHandle {
                graph: self.id,
                id: previous,
            },
        }
    }

    /// A transient buffer of `size` bytes.
    pub fn buffer(&mut self, name: &str, size: u64) -> BufferHandle {
        if size == 0 {
            self.errors.push(GraphError::EmptyBuffer {
                buffer: name.to_string(),
            });
        }
        let id = self.add_resource(name, ResourceKind::Buffer(size), Origin::Transient, None);
        BufferHandle { graph: self.id, id }
    }

    /// An existing image, in `state` when the frame starts.
    pub fn import_image(
        &mut self,
        name: &str,
        image: &'a Image,
        state: ResourceState,
    ) -> ImageHandle {
        let info = ImageInfo::of(image);
        let id = self.add_resource(
            name,
            ResourceKind::Image(info),
            Origin::Imported(state),
            Some(Imported::Image(image)),
        );
        ImageHandle { graph: self.id, id }
    }

    /// The image of an acquired swapchain frame, to be presented: passes
    /// write it like any color attachment; the frame leaves it in
    /// `PRESENT_SRC_KHR`. Its old contents are discarded.
    pub fn import_swapchain(&mut self, frame: &crate::present::SwapchainFrame) -> ImageHandle {
        let info = ImageInfo::of(&frame.image);
        // The acquire semaphore is waited for at ALL_COMMANDS, so the first
        // barrier (from this stage) is ordered after it.
        let state = ResourceState {
            layout: vk::ImageLayout::UNDEFINED,
            stage: vk::PipelineStageFlags2::ALL_COMMANDS,
            access: vk::AccessFlags2::NONE,
        };
        let id = self.add_resource(
            "swapchain",
            ResourceKind::Image(info),
            Origin::Imported(state),
            Some(Imported::Swapchain(frame.image.clone())),
        );
        self.desc.resources[id].output = Some(Output::Present);
        ImageHandle { graph: self.id, id }
    }

    /// The description of a declared image (`None` for a handle of
    /// another graph).
    pub fn image_info(&self, image: ImageHandle) -> Option<ImageInfo> {
        match self.desc.resources.get(image.id) {
            Some(ResourceDesc {
                kind: ResourceKind::Image(info),
                ..
            }) if image.graph == self.id => Some(*info),
            _ => None,
        }
    }

    /// Width and height of a declared image (0×0 for a handle of another
    /// graph).
    pub fn image_extent(&self, image: ImageHandle) -> (u32, u32) {
        match self.desc.resources.get(image.id) {
            Some(ResourceDesc {
                kind: ResourceKind::Image(info),
                ..
            }) if image.graph == self.id => (info.width, info.height),
            _ => (0, 0),
        }
    }

    /// An existing buffer, in `state` when the frame starts.
    pub fn import_buffer(
        &mut self,
        name: &str,
        buffer: &'a Buffer,
        state: ResourceState,
    ) -> BufferHandle {
        let id = self.add_resource(
            name,
            ResourceKind::Buffer(buffer.size()),
            Origin::Imported(state),
            Some(Imported::Buffer(buffer)),
        );
        BufferHandle { graph: self.id, id }
    }

    fn check(&mut self, handle: Handle, what: &str) -> Option<ResourceId> {
        let (graph, id) = handle.parts();
        if graph != self.id || id >= self.desc.resources.len() {
            self.errors.push(GraphError::ForeignHandle {
                what: what.to_string(),
            });
            None
        } else {
            Some(id)
        }
    }

    /// Marks a resource as an output: what the frame is for.
    pub fn output(&mut self, handle: impl Into<Handle>, output: Output) {
        if let Some(id) = self.check(handle.into(), "output") {
            self.desc.resources[id].output = Some(output);
        }
    }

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
        self.in_order.push(false);
        let index = self.desc.passes.len() - 1;
        PassBuilder { graph: self, index }
    }

    /// The declared graph as plain data.
    pub fn desc(&self) -> &GraphDesc {
        &self.desc
    }

    /// Resolves `after` names and reports declaration errors.
    pub(crate) fn finish_declaration(&mut self) -> Result<()> {
        for (p, name) in std::mem::take(&mut self.after_names) {
            match self.pass_names.get(&name).copied() {
                Some(q) => self.desc.passes[p].after.push(q),
                None => self.errors.push(GraphError::AfterUnknown {
                    pass: self.desc.passes[p].name.clone(),
                    after: name,
                }),
            }
        }
        if self.errors.is_empty() {
            Ok(())
        } else {
            let mut errors = self.errors.clone();
            Err(if errors.len() == 1 {
                errors.remove(0)
            } else {
                GraphError::Declaration(errors)
            }
            .into())
        }
    }

    /// Compiles the graph to a plan with the CPU memory estimate.
    pub fn compile(&mut self) -> Result<Plan> {
        self.finish_declaration()?;
        plan::compile(&self.desc)
    }

    /// The dot graph of `plan`.
    pub fn to_dot(&self, plan: &Plan) -> String {
        super::dot::to_dot(&self.desc, plan)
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
        self.graph.desc.passes[self.index].uses.push(Use {
            resource: id,
            access,
            range,
        });
        self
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
    pub fn bind(mut self, name: &str, resource: impl Into<super::bind::Bound<'a>>) -> Self {
        let bound = resource.into();
        self = match bound {
            super::bind::Bound::GraphImage(h) => self.read(h),
            super::bind::Bound::GraphBuffer(h) => self.storage_read(h),
            _ => self,
        };
        let list = &mut self.graph.pass_bindings[self.index];
        match list.iter_mut().find(|(n, _)| n == name) {
            Some(entry) => entry.1 = bound,
            None => list.push((name.to_string(), bound)),
        }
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
    pub fn draw(mut self, draw: super::draw::Draw<'a>) -> Self {
        if self.kind() != PassKind::Graphics {
            let name = self.graph.desc.passes[self.index].name.clone();
            self.graph
                .errors
                .push(GraphError::DrawOutsideGraphics { pass: name });
            return self;
        }
        for (_, bound) in &draw.bindings {
            self = match *bound {
                super::bind::Bound::GraphImage(h) => self.read(h),
                super::bind::Bound::GraphBuffer(h) => self.storage_read(h),
                _ => self,
            };
        }
        self.graph.draws[self.index].push(draw);
        self
    }

    /// Adds a declared dispatch (compute passes): its bindings are checked
    /// by name against the pipeline's shader (an unknown name, or a name
    /// bound as another kind, is a [`GraphError`] when the graph compiles),
    /// become this pass's uses (so the graph places their barriers), and
    /// are written into descriptor sets the runner keeps until the frame
    /// ends. Dispatches run in order, before the record closure if any.
    pub fn dispatch(mut self, dispatch: super::dispatch::Dispatch<'a>) -> Self {
        let name = self.graph.desc.passes[self.index].name.clone();
        if self.kind() != PassKind::Compute {
            self.graph
                .errors
                .push(GraphError::DispatchOutsideCompute { pass: name });
            return self;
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
    /// the runner has one ([`GraphRunner::set_async_queue`](super::GraphRunner::set_async_queue)),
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
        record: impl FnOnce(&mut super::PassContext<'_, '_, '_>) -> Result<()> + 'a,
    ) {
        self.graph.records[self.index] = Some(Box::new(record));
    }
}
