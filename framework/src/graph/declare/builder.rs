//! The declaration API: a graph that reads like the frame.

use std::sync::atomic::{AtomicU64, Ordering};

use ash::vk;

use crate::error::{GraphError, Result};
use crate::graph::declare::desc::{
    BufferHandle, GraphDesc, Handle, HistoryDesc, HistoryInit, HistoryRole, ImageHandle, ImageInfo,
    Origin, Output, ResourceDesc, ResourceId, ResourceKind, ResourceState,
};
use crate::graph::declare::pass_context::{Imported, RecordFn};
use crate::memory::{Buffer, Image};

static NEXT_GRAPH: AtomicU64 = AtomicU64::new(1);

/// A render graph being declared: resources, passes and outputs. Compile it
/// to a [`Plan`](crate::graph::Plan) (plain data), or hand it to a
/// [`GraphRunner`](crate::graph::GraphRunner) to compile (cached by shape) and
/// execute.
pub struct RenderGraph<'a> {
    pub(crate) id: u64,
    pub(crate) desc: GraphDesc,
    pub(crate) records: Vec<Option<RecordFn<'a>>>,
    pub(crate) draws: Vec<Vec<crate::graph::declare::draw::Draw<'a>>>,
    pub(crate) dispatches: Vec<Vec<crate::graph::declare::dispatch::Dispatch<'a>>>,
    /// Each pass's bindings shared by all its declared draws.
    pub(crate) pass_bindings: Vec<Vec<crate::graph::declare::bound::Named<'a>>>,
    /// Per pass: whole sets its declared draws bind (bindless heaps).
    pub(crate) pass_sets: Vec<Vec<crate::graph::declare::bound::PassSet<'a>>>,
    /// Passes whose declared draws keep their declaration order.
    pub(crate) in_order: Vec<bool>,
    pub(crate) imported: Vec<Option<Imported<'a>>>,
    pub(crate) after_names: Vec<(usize, String)>,
    /// Pass names → the first pass of that name (declaring stays linear).
    pub(crate) pass_names: std::collections::HashMap<String, usize>,
    /// Acceleration structures imported: uid, handle, and whether it was
    /// built when imported.
    pub(crate) structures: Vec<(u64, BufferHandle, bool)>,
    /// Buffers imported as acceleration-structure build inputs.
    pub(crate) build_inputs: Vec<(vk::Buffer, BufferHandle)>,
    pub(crate) errors: Vec<GraphError>,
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
            pass_sets: Vec::new(),
            in_order: Vec::new(),
            imported: Vec::new(),
            after_names: Vec::new(),
            pass_names: std::collections::HashMap::new(),
            structures: Vec::new(),
            build_inputs: Vec::new(),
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

    /// A buffer holding `data` when the frame starts: the frame's
    /// per-object rows, indirect commands written on the CPU, a counter
    /// starting at zero. The bytes go into a host-visible buffer of the
    /// frame slot (kept and grown across frames, like the uniform arena),
    /// so the application owns nothing and never overwrites bytes a frame
    /// in flight still reads. Passes read it (storage, uniform, vertex,
    /// index or indirect) or write it like any buffer; its size is
    /// `data.len()`, and an empty `data` is an error.
    ///
    /// ```
    /// # use lanterna::graph::RenderGraph;
    /// let rows: Vec<u8> = vec![0; 80 * 100];
    /// let mut g = RenderGraph::new();
    /// let rows = g.upload("rows", &rows[..]);
    /// let count = g.upload("count", vec![0u8; 4]);
    /// # let _ = (rows, count);
    /// ```
    pub fn upload(
        &mut self,
        name: &str,
        data: impl Into<std::borrow::Cow<'a, [u8]>>,
    ) -> BufferHandle {
        let data = data.into();
        if data.is_empty() {
            self.errors.push(GraphError::EmptyBuffer {
                buffer: name.to_string(),
            });
        }
        let state = ResourceState {
            layout: vk::ImageLayout::UNDEFINED,
            stage: vk::PipelineStageFlags2::HOST,
            access: vk::AccessFlags2::HOST_WRITE,
        };
        let id = self.add_resource(
            name,
            ResourceKind::Buffer(data.len() as u64),
            Origin::Imported(state),
            Some(Imported::Upload(data)),
        );
        BufferHandle { graph: self.id, id }
    }

    /// [`RenderGraph::upload`] of `len` bytes that `write` fills in place
    /// when the frame runs, straight into the frame slot's host-visible
    /// buffer: no copy of the bytes, and no allocation for them (100,000
    /// objects' rows, say). `write` receives exactly `len` bytes, zeroed or
    /// left from an earlier frame; it should only write them (the memory
    /// may be write-combined, slow to read).
    ///
    /// ```
    /// # use lanterna::graph::RenderGraph;
    /// let mut g = RenderGraph::new();
    /// let rows = g.upload_with("rows", 16 * 1000, |bytes| {
    ///     for (i, row) in bytes.chunks_exact_mut(16).enumerate() {
    ///         row[..4].copy_from_slice(&(i as f32).to_le_bytes());
    ///     }
    /// });
    /// # let _ = rows;
    /// ```
    pub fn upload_with(
        &mut self,
        name: &str,
        len: u64,
        write: impl FnOnce(&mut [u8]) + 'a,
    ) -> BufferHandle {
        if len == 0 {
            self.errors.push(GraphError::EmptyBuffer {
                buffer: name.to_string(),
            });
        }
        let state = ResourceState {
            layout: vk::ImageLayout::UNDEFINED,
            stage: vk::PipelineStageFlags2::HOST,
            access: vk::AccessFlags2::HOST_WRITE,
        };
        let writer: crate::graph::declare::pass_context::UploadWriter<'a> = Box::new(write);
        let id = self.add_resource(
            name,
            ResourceKind::Buffer(len),
            Origin::Imported(state),
            Some(Imported::UploadWith(len, Some(writer))),
        );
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
    #[cfg(feature = "window")]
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

    /// An acceleration structure's storage, as a graph buffer: a pass
    /// that refits it declares [`Access::AccelerationBuild`](crate::graph::Access::AccelerationBuild)
    /// ([`AccelerationStructure::record_refit`](crate::AccelerationStructure::record_refit)),
    /// one that traces it binds it with
    /// [`Dispatch::trace`](crate::graph::Dispatch::trace), and the graph
    /// places the barriers between them. At the frame's start it may have
    /// been built or traced by anything before (its state says so). One
    /// structure imported twice is one resource (the first name holds). A
    /// structure that is not built yet must be built by the graph's first
    /// pass that uses it ([`GraphError::AccelerationNotBuilt`]).
    pub fn import_acceleration_structure(
        &mut self,
        name: &str,
        structure: &'a crate::memory::AccelerationStructure,
    ) -> BufferHandle {
        if let Some(h) = self.structure_handle(structure) {
            return h;
        }
        let state = ResourceState {
            layout: ash::vk::ImageLayout::UNDEFINED,
            stage: ash::vk::PipelineStageFlags2::ALL_COMMANDS,
            access: ash::vk::AccessFlags2::ACCELERATION_STRUCTURE_WRITE_KHR,
        };
        let h = self.import_buffer(name, structure.storage(), state);
        self.structures
            .push((structure.uid(), h, structure.is_built()));
        h
    }

    /// The handle `structure` was imported as in this graph, if it was.
    pub fn structure_handle(
        &self,
        structure: &crate::memory::AccelerationStructure,
    ) -> Option<BufferHandle> {
        let uid = structure.uid();
        self.structures
            .iter()
            .find(|(u, _, _)| *u == uid)
            .map(|&(_, h, _)| h)
    }

    /// An error where pass `pass` binds an acceleration structure that is
    /// not built and that this graph does not import (so cannot build
    /// first).
    pub(crate) fn check_bound_structure(
        &mut self,
        pass: usize,
        bound: &crate::graph::declare::bound::Bound<'a>,
    ) {
        if let crate::graph::declare::bound::Bound::Acceleration(a) = bound {
            if !a.is_built() && self.structure_handle(a).is_none() {
                self.errors.push(GraphError::AccelerationNotBuilt {
                    pass: self.desc.passes[pass].name.clone(),
                    structure: a.name().to_string(),
                });
            }
        }
    }

    /// An error for each structure imported unbuilt whose first use is
    /// not a build.
    fn check_unbuilt(&mut self) {
        for &(_, h, built) in &self.structures {
            if built {
                continue;
            }
            let first = self.desc.passes.iter().find_map(|p| {
                p.uses
                    .iter()
                    .find(|u| u.resource == h.id)
                    .map(|u| (p, u.access))
            });
            if let Some((pass, access)) = first {
                if access != crate::graph::declare::access::Access::AccelerationBuild {
                    self.errors.push(GraphError::AccelerationNotBuilt {
                        pass: pass.name.clone(),
                        structure: self.desc.resources[h.id].name.clone(),
                    });
                }
            }
        }
    }

    pub(crate) fn check(&mut self, handle: Handle, what: &str) -> Option<ResourceId> {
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

    /// The declared graph as plain data.
    pub fn desc(&self) -> &GraphDesc {
        &self.desc
    }

    /// Resolves `after` names and reports declaration errors.
    pub(crate) fn finish_declaration(&mut self) -> Result<()> {
        self.check_unbuilt();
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
}
