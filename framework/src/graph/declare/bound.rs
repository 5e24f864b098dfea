//! What a declared draw, a pass's shared bindings or a dispatch binds a
//! named shader resource to, and the names a layout declares (for errors
//! that list them).

use crate::graph::declare::desc::{BufferHandle, ImageHandle};
use crate::memory::{AccelerationStructure, Buffer, Image, Sampler};
use crate::pipeline::ResourceLayout;

/// A binding's shader-resource name: in place up to 23 bytes (no
/// allocation, as every name Lanterna's shaders use), on the heap past that.
pub(crate) type BindingName = smol_str::SmolStr;

/// A named binding: the shader resource's name and what it is bound to.
pub(crate) type Named<'a> = (BindingName, Bound<'a>);

/// A whole descriptor set a pass binds for its declared draws by set
/// number ([`PassBuilder::bind_set`](crate::graph::PassBuilder::bind_set)):
/// a bindless heap, bound once a pass.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PassSet<'a> {
    pub index: u32,
    pub raw: ash::vk::DescriptorSet,
    pub bindings: &'a [crate::pipeline::LayoutBinding],
}

/// A declared draw's bindings: two in place, more on the heap (an enum
/// over `ArrayVec`, not a `SmallVec`, so that a graph stays covariant in
/// the lifetime of what it borrows).
#[derive(Debug, Clone)]
pub(crate) enum DrawBindings<'a> {
    Inline(arrayvec::ArrayVec<Named<'a>, 2>),
    Heap(Vec<Named<'a>>),
}

impl<'a> DrawBindings<'a> {
    /// No bindings.
    pub(crate) fn new() -> Self {
        DrawBindings::Inline(arrayvec::ArrayVec::new())
    }

    /// Adds one, moving to the heap past two.
    pub(crate) fn push(&mut self, named: Named<'a>) {
        match self {
            DrawBindings::Inline(inline) => {
                if let Err(full) = inline.try_push(named) {
                    let mut heap: Vec<Named<'a>> = inline.drain(..).collect();
                    heap.push(full.element());
                    *self = DrawBindings::Heap(heap);
                }
            }
            DrawBindings::Heap(heap) => heap.push(named),
        }
    }
}

impl<'s, 'a> IntoIterator for &'s DrawBindings<'a> {
    type Item = &'s Named<'a>;
    type IntoIter = std::slice::Iter<'s, Named<'a>>;

    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl<'a> std::ops::Deref for DrawBindings<'a> {
    type Target = [Named<'a>];

    fn deref(&self) -> &Self::Target {
        match self {
            DrawBindings::Inline(inline) => inline,
            DrawBindings::Heap(heap) => heap,
        }
    }
}

/// What a named shader resource of a declared draw, a pass's shared
/// bindings ([`PassBuilder::bind`](crate::graph::PassBuilder::bind)) or a dispatch
/// is bound to. Made from a `&Buffer`, `&Image`, `&Sampler` (the
/// application's) or from a graph handle: an [`ImageHandle`] is sampled
/// (or a storage image, as the shader declares it), a [`BufferHandle`] is
/// read as a uniform or storage buffer.
#[derive(Debug, Clone, Copy)]
pub enum Bound<'a> {
    /// A graph image (sampled or storage, as the shader declares it).
    GraphImage(ImageHandle),
    /// One mip level of a graph image, as a storage image.
    GraphImageLevel(ImageHandle, u32),
    /// A graph buffer (uniform or storage, read).
    GraphBuffer(BufferHandle),
    /// An image the application owns, sampled (in `SHADER_READ_ONLY_OPTIMAL`).
    Image(&'a Image),
    /// A buffer the application owns.
    Buffer(&'a Buffer),
    /// A sampler.
    Sampler(&'a Sampler),
    /// A top-level acceleration structure (ray queries trace it).
    Acceleration(&'a AccelerationStructure),
}

impl Bound<'_> {
    /// Whether both name one resource (the same object, not an equal one).
    #[inline]
    pub(crate) fn same_resource(&self, other: &Bound<'_>) -> bool {
        use std::ptr::eq;
        match (self, other) {
            (Bound::GraphImage(a), Bound::GraphImage(b)) => a == b,
            (Bound::GraphImageLevel(a, l), Bound::GraphImageLevel(b, m)) => a == b && l == m,
            (Bound::GraphBuffer(a), Bound::GraphBuffer(b)) => a == b,
            (Bound::Image(a), Bound::Image(b)) => eq(*a, *b),
            (Bound::Buffer(a), Bound::Buffer(b)) => eq(*a, *b),
            (Bound::Sampler(a), Bound::Sampler(b)) => eq(*a, *b),
            (Bound::Acceleration(a), Bound::Acceleration(b)) => eq(*a, *b),
            _ => false,
        }
    }
}

impl<'a> From<&'a Buffer> for Bound<'a> {
    fn from(b: &'a Buffer) -> Self {
        Bound::Buffer(b)
    }
}

impl<'a> From<&'a Image> for Bound<'a> {
    fn from(i: &'a Image) -> Self {
        Bound::Image(i)
    }
}

impl<'a> From<&'a Sampler> for Bound<'a> {
    fn from(s: &'a Sampler) -> Self {
        Bound::Sampler(s)
    }
}

impl From<ImageHandle> for Bound<'_> {
    fn from(h: ImageHandle) -> Self {
        Bound::GraphImage(h)
    }
}

impl From<BufferHandle> for Bound<'_> {
    fn from(h: BufferHandle) -> Self {
        Bound::GraphBuffer(h)
    }
}

/// The names `layout` declares, for an error that lists them.
pub(crate) fn declared_names(layout: &ResourceLayout) -> Vec<String> {
    layout
        .sets
        .iter()
        .flatten()
        .filter_map(|b| b.name.clone())
        .collect()
}
