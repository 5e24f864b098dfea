//! Lanterna's shaders: the GLSL 450 sources under `shaders/glsl/`, compiled
//! to SPIR-V 1.3 by naga when the crate builds and embedded as
//! `&'static [u32]`, plus [`compile_glsl`] (from `lanterna-glsl`) for GLSL
//! compiled at run time.
//!
//! ```
//! use lanterna_shaders::{compile_glsl, ShaderStage, TRIANGLE_VERT};
//!
//! // Embedded at build time:
//! assert_eq!(TRIANGLE_VERT[0], 0x0723_0203); // the SPIR-V magic number
//!
//! // Compiled at run time, with errors that name the file and the line:
//! let words = compile_glsl(
//!     "#version 450\nlayout(location = 0) out vec4 c;\nvoid main() { c = vec4(1.0); }",
//!     ShaderStage::Fragment,
//!     "white.frag",
//! )
//! .unwrap();
//! assert_eq!(words[1], 0x0001_0300); // SPIR-V 1.3
//!
//! let err = compile_glsl("#version 450\nvoid main() { oops }", ShaderStage::Fragment, "bad.frag")
//!     .unwrap_err();
//! assert!(err.to_string().starts_with("bad.frag:2:"), "{err}");
//! ```
//!
//! Each shader's source (includes expanded) is embedded too, as
//! `NAME_GLSL`, for variants compiled at run time with preprocessor macros
//! ([`compile_glsl_with`]): lanterna-passes specializes its lighting shaders
//! so. (Shaders with `layout(constant_id)` constants keep them on the
//! GLSL path too, as `lanterna_glsl::GlslModule`s; none of these does.)
//!
//! The build script compiles with [`lanterna_glsl`], which expands
//! `#include "name.glsl"` (naga has none), so the lighting equation lives once
//! in `lighting.glsl` for the forward and deferred passes; an error inside
//! an included file names that file and its line. What naga's GLSL accepts
//! is listed in [`lanterna_glsl`]'s docs.

#![warn(missing_docs)]

pub use lanterna_glsl::{
    compile, compile_glsl, compile_glsl_with, CompileError, CompilePhase, GlslOptions, ShaderStage,
    SPIRV_VERSION,
};

/// A shader compiled into the crate.
#[derive(Debug, Clone, Copy)]
pub struct EmbeddedShader {
    /// Its file name under `shaders/glsl/`.
    pub file: &'static str,
    /// Its stage, from the file extension.
    pub stage: ShaderStage,
    /// The SPIR-V words.
    pub words: &'static [u32],
    /// The GLSL source, `#include`s expanded: what run-time variants
    /// compile with [`compile_glsl_with`].
    pub source: &'static str,
}

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
