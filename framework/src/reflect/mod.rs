//! SPIR-V reflection: what a module's entry points take and give.
//!
//! Any SPIR-V 1.0–1.6 module is accepted, whichever compiler made it. A
//! structural scan runs first (header, version, id bound, instruction
//! lengths), then an id check (every id an instruction uses is defined,
//! every function ends, each entry point names a function: a module cut
//! short anywhere is refused), then spirq reflects it, and whatever it
//! finds is turned into
//! Lanterna's plain types ([`Reflection`]). A malformed, truncated or
//! unsupported module is an [`Error::Reflect`] ([`ReflectError`]):
//! reflection never panics and
//! never aborts the process (spirq's rare panics are caught).
//!
//! ```
//! let r = lanterna::reflect::reflect_entry(lanterna_shaders::TRIANGLE_VERT, "triangle.vert")?;
//! assert_eq!(r.stage, lanterna::Stage::Vertex);
//! assert_eq!(r.inputs[0].name.as_deref(), Some("inPosition"));
//! assert_eq!(r.inputs[0].ty.glsl_name(), "vec2");
//! # Ok::<(), lanterna::Error>(())
//! ```

mod convert;
mod ids;
mod nonuniform;
mod rules;
mod scan;
mod type_check;
mod types;
mod workgroup;

use std::panic::{catch_unwind, AssertUnwindSafe};

pub use scan::MAX_ID_BOUND;
pub use type_check::{MAX_STRUCT_DEPTH, MAX_TYPE_DEPTH};
pub use types::{
    vertex_format, Descriptor, DescriptorKind, InterfaceVar, Member, PushConstants, Reflection,
    Scalar, ScalarKind, ShaderType, SpecConstant, SpecValue, Stage,
};
pub use workgroup::WorkgroupSize;

use crate::error::{Error, ReflectError, Result};

/// A failed structural scan of module `name`, as the error it is.
fn scan_error(name: &str, e: scan::ScanError) -> Error {
    let module = name.to_string();
    match e {
        scan::ScanError::Header(reason) => ReflectError::NotSpirv { module, reason },
        scan::ScanError::Instruction { word, reason } => ReflectError::Malformed {
            module,
            word,
            reason,
        },
        scan::ScanError::NoEntryPoint => ReflectError::NoEntryPoint { module },
    }
    .into()
}

/// A failed id check of module `name`, as the error it is.
fn id_error(name: &str, e: ids::IdError) -> Error {
    let module = name.to_string();
    match e {
        ids::IdError::Undefined {
            id,
            instruction,
            word,
        } => ReflectError::UndefinedId {
            module,
            id,
            instruction,
            word,
        },
        ids::IdError::Unended { function } => ReflectError::UnendedFunction { module, function },
        ids::IdError::EntryPointNotFunction { entry_point, id } => {
            ReflectError::EntryPointNotFunction {
                module,
                entry_point,
                id,
            }
        }
        ids::IdError::Invalid {
            instruction,
            word,
            reason,
        } => ReflectError::Invalid {
            module,
            instruction,
            word,
            reason,
        },
        ids::IdError::TooDeep {
            instruction,
            word,
            depth,
        } => ReflectError::TooDeep {
            module,
            instruction,
            word,
            depth,
            limit: MAX_TYPE_DEPTH,
        },
        ids::IdError::Parse { reason } => ReflectError::Malformed {
            module,
            word: 0,
            reason,
        },
    }
    .into()
}

/// Reflects every entry point of a module. `name` (a file name, usually)
/// appears in errors.
pub fn reflect(words: &[u32], name: &str) -> Result<Vec<Reflection>> {
    let module = || name.to_string();
    scan::scan(words).map_err(|e| scan_error(name, e))?;
    ids::check(words).map_err(|e| id_error(name, e))?;
    let attempt = |words: &[u32]| {
        catch_unwind(AssertUnwindSafe(|| {
            convert::reflect_with_spirq(words, name)
        }))
    };
    let mut result = attempt(words);
    // spirq evaluates specialization-constant expressions and gives up on
    // some it cannot (glslc writes `B ? 1.0 : 0.0` as OpSpecConstantOp
    // Select, and reads `gl_WorkGroupSize.x` of a specialized workgroup as
    // OpSpecConstantOp CompositeExtract, which spirq calls a "broken
    // expression tree"). Their values matter to reflection only as array
    // lengths, so the module is reflected again with them undefined.
    if matches!(&result, Ok(Err(reason))
        if reason.starts_with("cannot evaluate") || reason.starts_with("broken expression tree"))
    {
        if let Some(plain) = scan::without_spec_constant_ops(words) {
            if let Ok(Ok(r)) = attempt(&plain) {
                result = Ok(Ok(r));
            }
        }
    }
    match result {
        Ok(Ok(reflections)) if reflections.is_empty() => {
            Err(ReflectError::NoEntryPoint { module: module() }.into())
        }
        Ok(Ok(mut reflections)) => {
            let nonuniform = nonuniform::nonuniform_bindings(words);
            for d in reflections
                .iter_mut()
                .flat_map(|r| r.descriptors.iter_mut())
            {
                d.non_uniform = nonuniform.contains(&(d.set, d.binding));
            }
            for r in &reflections {
                rules::check(r).map_err(|reason| ReflectError::Interface {
                    module: module(),
                    entry_point: r.entry_point.clone(),
                    reason,
                })?;
            }
            Ok(reflections)
        }
        Ok(Err(reason)) => Err(ReflectError::Unsupported {
            module: module(),
            reason,
        }
        .into()),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".to_string());
            Err(ReflectError::ReflectorPanicked {
                module: module(),
                what,
            }
            .into())
        }
    }
}

/// Reflects a module that has one entry point (as every GLSL module does);
/// with several, the first.
pub fn reflect_entry(words: &[u32], name: &str) -> Result<Reflection> {
    let mut all = reflect(words, name)?;
    Ok(all.swap_remove(0))
}

/// The `OpCapability` operands of a module that passed [`reflect`]'s
/// structural scan, in order (they open every module, before its
/// extensions).
pub fn capabilities(words: &[u32]) -> Vec<u32> {
    let mut out = Vec::new();
    let mut at = 5;
    while at < words.len() {
        let (len, opcode) = ((words[at] >> 16) as usize, words[at] & 0xffff);
        if opcode != 17 || len < 2 || at + len > words.len() {
            break;
        }
        out.push(words[at + 1]);
        at += len;
    }
    out
}

/// The device features a module's capabilities need, each with the first
/// capability that needs it (see [`Feature::of_capability`](crate::Feature::of_capability)).
pub fn needed_features(words: &[u32]) -> Vec<(&'static str, crate::Feature)> {
    let mut out: Vec<(&'static str, crate::Feature)> = Vec::new();
    for (capability, feature) in capabilities(words)
        .into_iter()
        .filter_map(crate::Feature::of_capability)
    {
        if !out.iter().any(|(_, f)| *f == feature) {
            out.push((capability, feature));
        }
    }
    out
}

/// [`reflect`] for the bytes of a `.spv` file (either byte order).
pub fn reflect_bytes(bytes: &[u8], name: &str) -> Result<Vec<Reflection>> {
    let words = scan::words_from_bytes(bytes).map_err(|e| scan_error(name, e))?;
    reflect(&words, name)
}

/// The words of a `.spv` file's bytes (either byte order).
pub fn words_from_bytes(bytes: &[u8], name: &str) -> Result<Vec<u32>> {
    scan::words_from_bytes(bytes).map_err(|e| scan_error(name, e))
}
