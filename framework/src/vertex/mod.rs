//! Vertex input state derived from the vertex shader and, when given, the
//! Rust vertex types that feed it.
//!
//! `#[derive(Vertex)]` on a `#[repr(C)]` struct records each field's real
//! offset (`offset_of!`), format and size; [`VertexLayout::derive`] matches
//! the fields to the shader's inputs by name or by `#[vertex(location = N)]`
//! and produces the exact Vulkan binding and attribute descriptions. Without
//! a Rust type, [`VertexLayout::packed`] lays the inputs out tightly in
//! location order.
//!
//! ```
//! use lanterna::vertex::{Vertex, VertexBinding, VertexLayout};
//! use lanterna::reflect::reflect_entry;
//!
//! #[derive(Clone, Copy, Vertex)]
//! #[repr(C)]
//! struct ColorVertex {
//!     position: [f32; 2],
//!     #[vertex(location = 1)]
//!     rgb: [f32; 3],
//! }
//!
//! let vs = reflect_entry(lanterna_shaders::TRIANGLE_VERT, "triangle.vert")?;
//! let layout = VertexLayout::derive(&vs, &[VertexBinding::per_vertex::<ColorVertex>(0)])?;
//! assert_eq!(layout.bindings[0].stride, 20);
//! assert_eq!(layout.attributes[1].offset, 8);
//! # Ok::<(), lanterna::Error>(())
//! ```

mod attribute;
mod layout;

pub use attribute::{normalized_format, reads_as, Normalizable, VertexAttribute};

pub use lanterna_derive::Vertex;
pub use layout::{VertexBinding, VertexLayout};

use crate::reflect::Scalar;

/// One field of a vertex type, as `#[derive(Vertex)]` records it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VertexField {
    /// The field's name.
    pub name: &'static str,
    /// The location given with `#[vertex(location = N)]`, if any.
    pub location: Option<u32>,
    /// Byte offset in the struct (`offset_of!`).
    pub offset: u32,
    /// Component type.
    pub scalar: Scalar,
    /// Components per column.
    pub components: u32,
    /// Columns (locations) it spans.
    pub columns: u32,
    /// The field type in GLSL words, for messages.
    pub glsl: &'static str,
    /// The component type the shader input must have (`float` for
    /// normalized and half fields, 32-bit for 8- and 16-bit integers).
    pub reads_as: Scalar,
    /// Read normalized (`#[vertex(normalized)]`: a `UNORM` / `SNORM`
    /// format).
    pub normalized: bool,
}

impl VertexField {
    /// The record of a field of type `T` at `offset`.
    pub fn of<T: VertexAttribute>(
        name: &'static str,
        location: Option<u32>,
        offset: usize,
    ) -> Self {
        VertexField {
            name,
            location,
            offset: offset as u32,
            scalar: T::SCALAR,
            components: T::COMPONENTS,
            columns: T::COLUMNS,
            glsl: T::GLSL,
            reads_as: T::READS_AS,
            normalized: false,
        }
    }

    /// The record of a normalized field (`#[vertex(normalized)]`): 8- or
    /// 16-bit integers the shader reads as floats in [0, 1] (unsigned) or
    /// [-1, 1] (signed).
    pub fn normalized<T: Normalizable>(
        name: &'static str,
        location: Option<u32>,
        offset: usize,
    ) -> Self {
        VertexField {
            reads_as: crate::reflect::Scalar {
                kind: crate::reflect::ScalarKind::Float,
                bits: 32,
            },
            normalized: true,
            ..Self::of::<T>(name, location, offset)
        }
    }

    /// The Vulkan format the field is fetched with.
    pub fn format(&self) -> Option<ash::vk::Format> {
        if self.normalized {
            normalized_format(self.scalar, self.components)
        } else {
            crate::reflect::vertex_format(self.scalar, self.components)
        }
    }

    /// Bytes one column takes.
    pub fn column_size(&self) -> u32 {
        self.scalar.bytes() * self.components
    }

    /// Bytes the whole field takes.
    pub fn size(&self) -> u32 {
        self.column_size() * self.columns
    }
}

/// A `#[repr(C)]` struct whose fields feed vertex shader inputs. Derive it:
/// `#[derive(Vertex)]`.
///
/// # Safety
///
/// [`Vertex::fields`] must list fields of `Self` that lie within it, each of
/// a [`VertexAttribute`] type at its real offset. The derive guarantees
/// this.
pub unsafe trait Vertex: Copy + 'static {
    /// Every field, in declaration order.
    fn fields() -> Vec<VertexField>;

    /// `size_of::<Self>()`, the binding stride.
    fn stride() -> u32 {
        std::mem::size_of::<Self>() as u32
    }
}

// SAFETY: a lone attribute value is its only field, at offset 0.
unsafe impl<T: VertexAttribute + Copy + 'static> Vertex for T {
    /// A bare attribute (`[f32; 3]`, `Vec2`, ...) is a vertex of one field
    /// that feeds location 0.
    fn fields() -> Vec<VertexField> {
        vec![VertexField::of::<T>("value", Some(0), 0)]
    }
}

/// The bytes of `vertices` as the GPU reads them: each field copied to its
/// offset, padding between fields zeroed (never read from the Rust value).
pub fn vertex_bytes<T: Vertex>(vertices: &[T]) -> Vec<u8> {
    let stride = std::mem::size_of::<T>();
    let fields = T::fields();
    let mut out = vec![0u8; std::mem::size_of_val(vertices)];
    for (v, chunk) in vertices.iter().zip(out.chunks_exact_mut(stride.max(1))) {
        let base = v as *const T as *const u8;
        for f in &fields {
            let (offset, size) = (f.offset as usize, f.size() as usize);
            // SAFETY: `Vertex`'s contract puts each field of a padding-free
            // attribute type at `offset` within `T`, so these `size` bytes
            // are initialized and inside the value.
            let src = unsafe { std::slice::from_raw_parts(base.add(offset), size) };
            chunk[offset..offset + size].copy_from_slice(src);
        }
    }
    out
}
