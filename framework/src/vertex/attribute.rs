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
}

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
}
