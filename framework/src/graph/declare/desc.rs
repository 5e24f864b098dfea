//! The declared graph as plain data: resources (images and buffers,
//! transient or imported), passes with their uses, outputs.

use ash::vk;

use crate::graph::declare::access::Access;

/// Index of a resource in its graph.
pub type ResourceId = usize;
/// Index of a pass in its graph, in declaration order.
pub type PassId = usize;

/// An image the graph knows, by handle. Only valid in the graph that made it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ImageHandle {
    pub(crate) graph: u64,
    pub(crate) id: ResourceId,
}

/// A buffer the graph knows, by handle. Only valid in the graph that made it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct BufferHandle {
    pub(crate) graph: u64,
    pub(crate) id: ResourceId,
}

/// What an image is; its usage is derived from how passes use it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ImageInfo {
    /// Texel format.
    pub format: vk::Format,
    /// Width of level 0.
    pub width: u32,
    /// Height of level 0.
    pub height: u32,
    /// Mip levels.
    pub mip_levels: u32,
    /// Array layers.
    pub layers: u32,
    /// Samples per texel: 1, or 2, 4, 8 ... for a multisampled colour or
    /// depth attachment (resolved into a single-sampled image by
    /// [`PassBuilder::write_color_resolved`](crate::graph::PassBuilder::write_color_resolved)).
    pub samples: u32,
}

/// The Vulkan flag of a sample count (1 for anything that is not a power
/// of two up to 64).
pub(crate) fn sample_flag(samples: u32) -> vk::SampleCountFlags {
    match samples {
        2 => vk::SampleCountFlags::TYPE_2,
        4 => vk::SampleCountFlags::TYPE_4,
        8 => vk::SampleCountFlags::TYPE_8,
        16 => vk::SampleCountFlags::TYPE_16,
        32 => vk::SampleCountFlags::TYPE_32,
        64 => vk::SampleCountFlags::TYPE_64,
        _ => vk::SampleCountFlags::TYPE_1,
    }
}

impl ImageInfo {
    /// This image with `samples` samples a texel (a multisampled
    /// attachment).
    pub fn with_samples(mut self, samples: u32) -> Self {
        self.samples = samples;
        self
    }

    /// The graph's description of an existing image (for imports).
    pub fn of(image: &crate::memory::Image) -> Self {
        let extent = image.extent_2d();
        ImageInfo {
            format: image.format(),
            width: extent.width,
            height: extent.height,
            mip_levels: image.mip_levels(),
            layers: image.array_layers(),
            samples: 1,
        }
    }
}

impl ImageInfo {
    /// A single-level, single-layer 2D image.
    pub fn new_2d(format: vk::Format, width: u32, height: u32) -> Self {
        ImageInfo {
            format,
            width,
            height,
            mip_levels: 1,
            layers: 1,
            samples: 1,
        }
    }

    /// With `levels` mip levels.
    pub fn mips(mut self, levels: u32) -> Self {
        self.mip_levels = levels;
        self
    }

    /// With `layers` array layers.
    pub fn layers(mut self, layers: u32) -> Self {
        self.layers = layers;
        self
    }
}

/// A subresource range of an image: mip levels and layers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ImageRange {
    /// First mip level.
    pub base_mip: u32,
    /// Number of levels.
    pub mip_count: u32,
    /// First array layer.
    pub base_layer: u32,
    /// Number of layers.
    pub layer_count: u32,
}

impl ImageRange {
    /// Every level and layer of an image.
    pub fn all(info: &ImageInfo) -> Self {
        ImageRange {
            base_mip: 0,
            mip_count: info.mip_levels,
            base_layer: 0,
            layer_count: info.layers,
        }
    }

    /// One mip level of every layer.
    pub fn mip(level: u32, info: &ImageInfo) -> Self {
        ImageRange {
            base_mip: level,
            mip_count: 1,
            base_layer: 0,
            layer_count: info.layers,
        }
    }

    /// Whether two ranges share a subresource.
    pub fn overlaps(&self, other: &ImageRange) -> bool {
        self.base_mip < other.base_mip + other.mip_count
            && other.base_mip < self.base_mip + self.mip_count
            && self.base_layer < other.base_layer + other.layer_count
            && other.base_layer < self.base_layer + self.layer_count
    }

    /// Whether this range lies within an image of `info`.
    pub fn fits(&self, info: &ImageInfo) -> bool {
        self.mip_count > 0
            && self.layer_count > 0
            && self.base_mip + self.mip_count <= info.mip_levels
            && self.base_layer + self.layer_count <= info.layers
    }
}

pub use crate::commands::ResourceState;

/// Whether the graph creates the resource or is given it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Origin {
    /// Created by the graph for the frame; its memory may be aliased.
    Transient,
    /// An existing image or buffer, in the given state.
    Imported(ResourceState),
    /// One image of a history pair ([`GraphDesc::histories`], by index):
    /// kept by the runner across frames, never aliased.
    History(usize, HistoryRole),
}

/// Which image of a history pair a resource is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum HistoryRole {
    /// This frame's image, written by the frame (and read next frame).
    Current,
    /// Last frame's image, read only.
    Previous,
}

/// What a history image holds before any frame wrote it: in the first
/// frame, and in the first after its size or format changed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HistoryInit {
    /// Cleared to this colour (a depth image: to the first component).
    Clear([f32; 4]),
    /// Undefined contents, which a pass tests with
    /// [`PassContext::history_valid`](crate::graph::PassContext::history_valid).
    Invalid,
}

impl std::hash::Hash for HistoryInit {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        match self {
            HistoryInit::Clear(c) => (0u8, c.map(f32::to_bits)).hash(state),
            HistoryInit::Invalid => 1u8.hash(state),
        }
    }
}

/// A declared history pair: two images that swap roles every frame.
#[derive(Debug, Clone, PartialEq)]
pub struct HistoryDesc {
    /// Its name: the runner keeps the images of this name across frames.
    pub name: String,
    /// This frame's image (written).
    pub current: ResourceId,
    /// Last frame's image (read).
    pub previous: ResourceId,
    /// What the first frame's `previous` holds.
    pub init: HistoryInit,
}

/// What a marked output is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Output {
    /// Read back to the host after the frame.
    Readback,
    /// Presented: left in `PRESENT_SRC_KHR`.
    Present,
    /// Kept for later use, left in the given state (or wherever the last
    /// pass left it, when `None`).
    Export(Option<ResourceState>),
}

/// An image or a buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ResourceKind {
    /// An image.
    Image(ImageInfo),
    /// A buffer of this many bytes.
    Buffer(u64),
}

/// A declared resource.
#[derive(Debug, Clone, PartialEq)]
pub struct ResourceDesc {
    /// Its name, in errors and in the dot graph.
    pub name: String,
    /// Image or buffer.
    pub kind: ResourceKind,
    /// Transient or imported.
    pub origin: Origin,
    /// Marked as an output.
    pub output: Option<Output>,
}

/// What kind of work a pass records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PassKind {
    /// Draws inside one dynamic-rendering scope over its attachments.
    Graphics,
    /// Dispatches compute work.
    Compute,
    /// Copies, blits and clears.
    Transfer,
}

/// One use of one resource by a pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Use {
    /// The resource.
    pub resource: ResourceId,
    /// How it is used.
    pub access: Access,
    /// Which subresources (whole range for buffers).
    pub range: ImageRange,
}

/// A declared pass, without its record closure.
#[derive(Debug, Clone, PartialEq)]
pub struct PassDesc {
    /// Its name, in errors, labels and the dot graph.
    pub name: String,
    /// Graphics, compute or transfer.
    pub kind: PassKind,
    /// Its uses, in declaration order.
    pub uses: Vec<Use>,
    /// Passes it must run after, besides its data dependencies.
    pub after: Vec<PassId>,
    /// Asks for the async compute queue
    /// ([`PassBuilder::on_async_queue`](crate::graph::PassBuilder::on_async_queue)).
    pub async_queue: bool,
}

/// A declared graph as plain data: what the compiler takes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GraphDesc {
    /// Every resource.
    pub resources: Vec<ResourceDesc>,
    /// Every pass, in declaration order.
    pub passes: Vec<PassDesc>,
    /// Every history pair.
    pub histories: Vec<HistoryDesc>,
}

impl GraphDesc {
    /// The range a use of `resource` covers when none is named: all of it.
    pub fn full_range(&self, resource: ResourceId) -> ImageRange {
        match self.resources[resource].kind {
            ResourceKind::Image(info) => ImageRange::all(&info),
            ResourceKind::Buffer(_) => ImageRange {
                base_mip: 0,
                mip_count: 1,
                base_layer: 0,
                layer_count: 1,
            },
        }
    }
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
    pub(crate) fn parts(self) -> (u64, ResourceId) {
        match self {
            Handle::Image(h) => (h.graph, h.id),
            Handle::Buffer(h) => (h.graph, h.id),
        }
    }
}
