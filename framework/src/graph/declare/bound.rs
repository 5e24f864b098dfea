//! What a declared draw, a pass's shared bindings or a dispatch binds a
//! named shader resource to, and the names a layout declares (for errors
//! that list them).

use crate::graph::declare::desc::{BufferHandle, ImageHandle};
use crate::memory::{Buffer, Image, Sampler};
use crate::pipeline::ResourceLayout;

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
