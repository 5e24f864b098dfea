//! What a pass's record closure receives, and what a frame read back.

use std::collections::HashMap;

use ash::vk;

use crate::commands::{Recorder, Rendering};
use crate::descriptors::{DescriptorSet, FrameSet};
use crate::error::{Error, GraphError, Result};
use crate::graph::declare::desc::{BufferHandle, ImageHandle, ResourceId, ResourceKind};
use crate::memory::{Buffer, Image};

/// A resource the application gave the graph.
pub(crate) enum Imported<'a> {
    Image(&'a Image),
    Buffer(&'a Buffer),
    /// A swapchain image: the frame holds it until it has finished.
    #[cfg_attr(not(feature = "window"), allow(dead_code))]
    Swapchain(std::sync::Arc<Image>),
    /// Bytes the frame uploads ([`RenderGraph::upload`](crate::graph::RenderGraph::upload)):
    /// written into one of the frame slot's host-visible buffers before
    /// the frame is recorded.
    Upload(std::borrow::Cow<'a, [u8]>),
    /// `len` bytes a closure writes straight into the slot's buffer
    /// ([`RenderGraph::upload_with`](crate::graph::RenderGraph::upload_with)).
    UploadWith(u64, Option<UploadWriter<'a>>),
}

/// What writes an upload's bytes in place.
pub(crate) type UploadWriter<'a> = Box<dyn FnOnce(&mut [u8]) + 'a>;

/// A pass's record closure.
pub(crate) type RecordFn<'a> = Box<dyn FnOnce(&mut PassContext<'_, '_, '_>) -> Result<()> + 'a>;

/// The physical resource behind a handle, during recording.
#[derive(Clone, Copy)]
pub(crate) enum Physical<'p> {
    Image(&'p Image),
    Buffer(&'p Buffer),
    Unused,
}

pub(crate) enum Target<'r, 'a> {
    Rendering(Rendering<'r, 'a>),
    Commands(&'r mut Recorder<'a>),
}

/// What a pass's record closure receives: the physical resources behind its
/// handles, and the open rendering scope (graphics passes) or the command
/// recorder (compute and transfer passes).
pub struct PassContext<'p, 'r, 'a> {
    pub(crate) graph: u64,
    pub(crate) name: &'p str,
    pub(crate) physical: &'p [Physical<'p>],
    /// Per resource: false for last frame's image of a history declared
    /// [`HistoryInit::Invalid`](crate::graph::HistoryInit::Invalid) in its first
    /// frame.
    pub(crate) history_valid: &'p [bool],
    /// The pass's declared uses and the graph's resources: in debug
    /// builds, a handle the pass did not declare is an error.
    pub(crate) declared: &'p [crate::graph::declare::desc::Use],
    pub(crate) resources: &'p [crate::graph::declare::desc::ResourceDesc],
    pub(crate) target: Target<'r, 'a>,
    pub(crate) retained: &'p mut Vec<vk::DescriptorPool>,
}

impl<'p, 'r, 'a> PassContext<'p, 'r, 'a> {
    /// The pass's name.
    pub fn pass_name(&self) -> &str {
        self.name
    }

    /// The rendering scope over the pass's attachments (graphics passes).
    pub fn rendering(&mut self) -> Result<&mut Rendering<'r, 'a>> {
        match &mut self.target {
            Target::Rendering(r) => Ok(r),
            Target::Commands(_) => Err(GraphError::NotGraphics {
                pass: self.name.to_string(),
            }
            .into()),
        }
    }

    /// The command recorder (compute and transfer passes).
    pub fn commands(&mut self) -> Result<&mut Recorder<'a>> {
        match &mut self.target {
            Target::Commands(r) => Ok(r),
            Target::Rendering(_) => Err(GraphError::NotCommands {
                pass: self.name.to_string(),
            }
            .into()),
        }
    }

    /// Keeps `set` alive until this frame has finished on the device, and
    /// returns what binds it. Descriptor sets made inside a pass must go
    /// through here: the pass's commands run after the closure returns.
    pub fn retain(&mut self, set: DescriptorSet<'_>) -> FrameSet {
        let (pool, frame_set) = set.detach();
        self.retained.push(pool);
        frame_set
    }

    /// The image behind `handle`. In debug builds, an image this pass did
    /// not declare a use of is a [`GraphError::Undeclared`]: the graph
    /// placed no barrier for it.
    pub fn image(&self, handle: ImageHandle) -> Result<&'p Image> {
        self.check_declared(handle.graph, handle.id)?;
        match self.lookup(handle.graph, handle.id) {
            Physical::Image(i) => Ok(i),
            _ => Err(self.not_here("an image")),
        }
    }

    /// Whether `previous`, last frame's image of a history pair, holds
    /// defined contents: false only in the first frame of a history
    /// declared [`HistoryInit::Invalid`](crate::graph::HistoryInit::Invalid) (and
    /// the first after its size or format changed), where the pass should
    /// write without reading it. True for any other image.
    pub fn history_valid(&self, previous: ImageHandle) -> bool {
        previous.graph != self.graph || self.history_valid.get(previous.id).copied().unwrap_or(true)
    }

    /// The buffer behind `handle` (in debug builds, one the pass declared;
    /// see [`PassContext::image`]).
    pub fn buffer(&self, handle: BufferHandle) -> Result<&'p Buffer> {
        self.check_declared(handle.graph, handle.id)?;
        match self.lookup(handle.graph, handle.id) {
            Physical::Buffer(b) => Ok(b),
            _ => Err(self.not_here("a buffer")),
        }
    }

    fn check_declared(&self, graph: u64, id: ResourceId) -> Result<()> {
        if !cfg!(debug_assertions) || graph != self.graph {
            return Ok(());
        }
        if self.declared.iter().any(|u| u.resource == id) {
            return Ok(());
        }
        let resource = self
            .resources
            .get(id)
            .map_or_else(|| format!("#{id}"), |r| r.name.clone());
        Err(GraphError::Undeclared {
            pass: self.name.to_string(),
            resource,
        }
        .into())
    }

    fn lookup(&self, graph: u64, id: ResourceId) -> Physical<'p> {
        if graph != self.graph {
            return Physical::Unused;
        }
        self.physical.get(id).copied().unwrap_or(Physical::Unused)
    }

    fn not_here(&self, what: &'static str) -> Error {
        GraphError::NotInFrame {
            pass: self.name.to_string(),
            what,
        }
        .into()
    }
}

/// What a frame read back: the bytes of every `Readback` output.
#[derive(Debug, Default)]
pub struct FrameOutput {
    pub(crate) graph: u64,
    pub(crate) data: HashMap<ResourceId, (ResourceKind, Vec<u8>)>,
}

impl FrameOutput {
    /// The bytes of a read-back image (level 0, layer 0, tightly packed).
    pub fn image_bytes(&self, handle: ImageHandle) -> Option<&[u8]> {
        (handle.graph == self.graph)
            .then(|| self.data.get(&handle.id).map(|d| d.1.as_slice()))
            .flatten()
    }

    /// The bytes of a read-back buffer.
    pub fn buffer_bytes(&self, handle: BufferHandle) -> Option<&[u8]> {
        (handle.graph == self.graph)
            .then(|| self.data.get(&handle.id).map(|d| d.1.as_slice()))
            .flatten()
    }

    /// A read-back `R8G8B8A8` or `B8G8R8A8` image.
    pub fn rgba8(&self, handle: ImageHandle) -> Result<image::RgbaImage> {
        let missing = || Error::from(GraphError::NotReadBack);
        if handle.graph != self.graph {
            return Err(missing());
        }
        let (kind, bytes) = self.data.get(&handle.id).ok_or_else(missing)?;
        let ResourceKind::Image(info) = kind else {
            return Err(missing());
        };
        let mut bytes = bytes.clone();
        match info.format {
            vk::Format::R8G8B8A8_UNORM | vk::Format::R8G8B8A8_SRGB => {}
            vk::Format::B8G8R8A8_UNORM | vk::Format::B8G8R8A8_SRGB => {
                for px in bytes.chunks_exact_mut(4) {
                    px.swap(0, 2);
                }
            }
            other => return Err(GraphError::NotRgba8 { format: other }.into()),
        }
        image::RgbaImage::from_raw(info.width, info.height, bytes).ok_or_else(missing)
    }
}
