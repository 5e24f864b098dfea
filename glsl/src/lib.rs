//! `lanterna-glsl`: GLSL 450 → SPIR-V 1.3 in pure Rust (naga), with what
//! naga's front end lacks: `#include "file"` / `#include <file>` resolved
//! against a search path, errors that name the file (the included one where
//! the error is there) with line and column, and a build-script helper
//! ([`build::Shaders`]) for crates that compile their shaders at build time.
//! `lanterna` uses it for `ShaderModule::from_glsl`, and `lanterna-shaders`
//! for its own shaders.
//!
//! ```
//! use lanterna_glsl::{compile, GlslOptions, ShaderStage};
//!
//! let words = compile(
//!     "#version 450\nlayout(location = 0) out vec4 c;\nvoid main() { c = vec4(1.0); }",
//!     ShaderStage::Fragment,
//!     "white.frag",
//!     &GlslOptions::default(),
//! )
//! .unwrap();
//! assert_eq!(words[0], 0x0723_0203); // the SPIR-V magic number
//!
//! let err = compile(
//!     "#version 450\nvoid main() { oops }",
//!     ShaderStage::Fragment,
//!     "bad.frag",
//!     &GlslOptions::default(),
//! )
//! .unwrap_err();
//! assert!(err.to_string().starts_with("bad.frag:2:"), "{err}");
//! ```
//!
//! What naga's GLSL front end accepts differs from glslang: it rejects
//! combined `uniform sampler2D` (declare a `texture2D` and a `sampler`),
//! `in mat4` vertex inputs, atomics and `gl_VertexID` (write such a
//! shader in WGSL: [`compile_wgsl`], and `NAME.comp.wgsl` files in
//! [`build::Shaders`]), and `gl_VertexIndex`
//! is a `uint`. naga's SPIR-V writer cannot write `OpSpecConstant`: a
//! shader with `layout(constant_id = N)` constants is a [`GlslModule`],
//! whose words are written for each set of values
//! ([`GlslModule::spirv`]); [`compile`] refuses it, saying so.
//!
//! Descriptor arrays work as in glslang: `uniform texture2D textures[];`
//! and `uniform sampler samplers[N];` become binding arrays (naga's parser
//! types them as plain arrays, which its validator refuses), indexed with
//! or without `nonuniformEXT` (naga decorates non-uniform indices itself),
//! and the words declare `RuntimeDescriptorArray` and
//! `SampledImageArrayNonUniformIndexing` where Vulkan needs them (naga's
//! writer leaves them out). A bindless shader — a heap of textures indexed
//! by a material's number — can so be GLSL.

#![warn(missing_docs)]

mod binding_arrays;
pub mod build;
mod compile;
mod file;
mod include;
mod module;
mod wgsl;

pub use compile::{
    compile, compile_glsl, compile_glsl_with, CompileError, CompilePhase, GlslOptions, ShaderStage,
    SPIRV_VERSION,
};
pub use file::{compile_file, compile_file_as, compile_file_expanded};
pub use include::{expand, read_source, Expanded, IncludeError, SOURCE_FILE_LIMIT};
pub use module::{Constant, ConstantType, GlslModule, GlslSource};
pub use wgsl::{compile_wgsl, wgsl_stage_of};
