//! What a Rust field type is as a vertex attribute: its scalar, its
//! component count and how many columns (locations) it spans.

use crate::reflect::{Scalar, ScalarKind};

/// A type that can be a field of a [`Vertex`](super::Vertex): scalars,
/// arrays of 1–4 scalars, glam vectors and glam matrices.
///
/// # Safety
///
/// An implementing type must be exactly `COLUMNS * COMPONENTS` values of
/// `SCALAR`, with no padding and no invalid bit patterns: its bytes are read
/// directly when vertices are uploaded.
pub unsafe trait VertexAttribute {
    /// The component type.
    const SCALAR: Scalar;
    /// Components per column (per location).
    const COMPONENTS: u32;
    /// Columns, each taking one location (1 except for matrices).
    const COLUMNS: u32 = 1;
    /// The GLSL spelling, for error messages.
    const GLSL: &'static str;
    /// The component type the shader reads it as: 32-bit for 8- and 16-bit
    /// integers (`uint`, `int`) and for half floats (`float`), else
    /// [`VertexAttribute::SCALAR`].
    const READS_AS: Scalar = reads_as(Self::SCALAR);
}

/// The scalar a shader input fed by `stored` components has: vertex
/// fetch widens 8- and 16-bit components to 32 bits.
pub const fn reads_as(stored: Scalar) -> Scalar {
    if stored.bits < 32 {
        Scalar {
            kind: stored.kind,
            bits: 32,
        }
    } else {
        stored
    }
}

/// An 8- or 16-bit integer attribute that can be read *normalized*
/// (`#[vertex(normalized)]`): unsigned to [0, 1], signed to [-1, 1], as a
/// `float` / `vecN` input (`UNORM` / `SNORM` formats). `[u8; 4]` colors
/// take 4 bytes instead of 16 as floats.
///
/// # Safety
///
/// As [`VertexAttribute`]; `SCALAR` must be an 8- or 16-bit integer.
pub unsafe trait Normalizable: VertexAttribute {}

const fn scalar(kind: ScalarKind, bits: u32) -> Scalar {
    Scalar { kind, bits }
}

macro_rules! attribute {
    ($($ty:ty => ($kind:ident, $bits:expr, $n:expr, $cols:expr, $glsl:expr)),* $(,)?) => {
        // SAFETY: each listed type is a plain array of its scalars, without
        // padding (glam's vectors and matrices are #[repr(C)] arrays).
        $(unsafe impl VertexAttribute for $ty {
            const SCALAR: Scalar = scalar(ScalarKind::$kind, $bits);
            const COMPONENTS: u32 = $n;
            const COLUMNS: u32 = $cols;
            const GLSL: &'static str = $glsl;
        })*
    };
}

attribute! {
    f32 => (Float, 32, 1, 1, "float"),
    [f32; 1] => (Float, 32, 1, 1, "float"),
    [f32; 2] => (Float, 32, 2, 1, "vec2"),
    [f32; 3] => (Float, 32, 3, 1, "vec3"),
    [f32; 4] => (Float, 32, 4, 1, "vec4"),
    i32 => (SInt, 32, 1, 1, "int"),
    [i32; 2] => (SInt, 32, 2, 1, "ivec2"),
    [i32; 3] => (SInt, 32, 3, 1, "ivec3"),
    [i32; 4] => (SInt, 32, 4, 1, "ivec4"),
    u32 => (UInt, 32, 1, 1, "uint"),
    [u32; 2] => (UInt, 32, 2, 1, "uvec2"),
    [u32; 3] => (UInt, 32, 3, 1, "uvec3"),
    [u32; 4] => (UInt, 32, 4, 1, "uvec4"),
    f64 => (Float, 64, 1, 1, "double"),
    [f64; 2] => (Float, 64, 2, 1, "dvec2"),
    [f64; 3] => (Float, 64, 3, 1, "dvec3"),
    [f64; 4] => (Float, 64, 4, 1, "dvec4"),
    glam::Vec2 => (Float, 32, 2, 1, "vec2"),
    glam::Vec3 => (Float, 32, 3, 1, "vec3"),
    glam::Vec4 => (Float, 32, 4, 1, "vec4"),
    glam::Quat => (Float, 32, 4, 1, "vec4"),
    glam::IVec2 => (SInt, 32, 2, 1, "ivec2"),
    glam::IVec3 => (SInt, 32, 3, 1, "ivec3"),
    glam::IVec4 => (SInt, 32, 4, 1, "ivec4"),
    glam::UVec2 => (UInt, 32, 2, 1, "uvec2"),
    glam::UVec3 => (UInt, 32, 3, 1, "uvec3"),
    glam::UVec4 => (UInt, 32, 4, 1, "uvec4"),
    glam::DVec2 => (Float, 64, 2, 1, "dvec2"),
    glam::DVec3 => (Float, 64, 3, 1, "dvec3"),
    glam::DVec4 => (Float, 64, 4, 1, "dvec4"),
    glam::Mat2 => (Float, 32, 2, 2, "mat2"),
    glam::Mat3 => (Float, 32, 3, 3, "mat3"),
    glam::Mat4 => (Float, 32, 4, 4, "mat4"),
    [[f32; 4]; 4] => (Float, 32, 4, 4, "mat4"),
    u8 => (UInt, 8, 1, 1, "uint"),
    [u8; 2] => (UInt, 8, 2, 1, "uvec2"),
    [u8; 3] => (UInt, 8, 3, 1, "uvec3"),
    [u8; 4] => (UInt, 8, 4, 1, "uvec4"),
    i8 => (SInt, 8, 1, 1, "int"),
    [i8; 2] => (SInt, 8, 2, 1, "ivec2"),
    [i8; 3] => (SInt, 8, 3, 1, "ivec3"),
    [i8; 4] => (SInt, 8, 4, 1, "ivec4"),
    u16 => (UInt, 16, 1, 1, "uint"),
    [u16; 2] => (UInt, 16, 2, 1, "uvec2"),
    [u16; 3] => (UInt, 16, 3, 1, "uvec3"),
    [u16; 4] => (UInt, 16, 4, 1, "uvec4"),
    i16 => (SInt, 16, 1, 1, "int"),
    [i16; 2] => (SInt, 16, 2, 1, "ivec2"),
    [i16; 3] => (SInt, 16, 3, 1, "ivec3"),
    [i16; 4] => (SInt, 16, 4, 1, "ivec4"),
    half::f16 => (Float, 16, 1, 1, "float (half)"),
    [half::f16; 2] => (Float, 16, 2, 1, "vec2 (half)"),
    [half::f16; 3] => (Float, 16, 3, 1, "vec3 (half)"),
    [half::f16; 4] => (Float, 16, 4, 1, "vec4 (half)"),
}

macro_rules! normalizable {
    ($($ty:ty),* $(,)?) => {
        // SAFETY: each is an array of 8- or 16-bit integers (listed above).
        $(unsafe impl Normalizable for $ty {})*
    };
}

normalizable! {
    u8, [u8; 2], [u8; 3], [u8; 4], i8, [i8; 2], [i8; 3], [i8; 4],
    u16, [u16; 2], [u16; 3], [u16; 4], i16, [i16; 2], [i16; 3], [i16; 4],
}

/// The `UNORM` / `SNORM` format of `count` normalized components of
/// `scalar` (an 8- or 16-bit integer).
pub fn normalized_format(scalar: Scalar, count: u32) -> Option<ash::vk::Format> {
    use ash::vk::Format as F;
    let table: [F; 4] = match (scalar.kind, scalar.bits) {
        (ScalarKind::UInt, 8) => [
            F::R8_UNORM,
            F::R8G8_UNORM,
            F::R8G8B8_UNORM,
            F::R8G8B8A8_UNORM,
        ],
        (ScalarKind::SInt, 8) => [
            F::R8_SNORM,
            F::R8G8_SNORM,
            F::R8G8B8_SNORM,
            F::R8G8B8A8_SNORM,
        ],
        (ScalarKind::UInt, 16) => [
            F::R16_UNORM,
            F::R16G16_UNORM,
            F::R16G16B16_UNORM,
            F::R16G16B16A16_UNORM,
        ],
        (ScalarKind::SInt, 16) => [
            F::R16_SNORM,
            F::R16G16_SNORM,
            F::R16G16B16_SNORM,
            F::R16G16B16A16_SNORM,
        ],
        _ => return None,
    };
    table.get(count.checked_sub(1)? as usize).copied()
}
