//! Checks between stages: vertex outputs against fragment inputs, fragment
//! outputs against color attachments.

use ash::vk;

use crate::reflect::{InterfaceVar, Reflection, ScalarKind, ShaderType};

fn named(v: &InterfaceVar) -> String {
    match &v.name {
        Some(n) => format!("'{n}' ({})", v.ty.glsl_name()),
        None => format!("({})", v.ty.glsl_name()),
    }
}

/// Whether an output of type `out` can feed an input of type `input`: the
/// same type, or a vector with more components of the same scalar.
fn fits(out: &ShaderType, input: &ShaderType) -> bool {
    match (out, input) {
        (
            ShaderType::Vector {
                scalar: a,
                count: n,
            },
            ShaderType::Vector {
                scalar: b,
                count: m,
            },
        ) => a == b && n >= m,
        (ShaderType::Vector { scalar: a, .. }, ShaderType::Scalar(b)) => a == b,
        _ => out == input,
    }
}

/// Every fragment input must be written by the vertex shader at its
/// location, with a type that fits. Unused vertex outputs are fine.
pub(crate) fn check_stage_interface(
    vertex: &Reflection,
    fragment: &Reflection,
) -> Result<(), String> {
    for input in &fragment.inputs {
        let out = vertex
            .outputs
            .iter()
            .find(|o| o.location == input.location && o.component == input.component);
        match out {
            None => {
                return Err(format!(
                    "Location[{}] {} of the fragment shader '{}' is not provided by the previous \
                     stage outputs (vertex shader '{}' writes locations {:?})",
                    input.location,
                    named(input),
                    fragment.module,
                    vertex.module,
                    vertex
                        .outputs
                        .iter()
                        .map(|o| o.location)
                        .collect::<Vec<_>>()
                ))
            }
            Some(o) if !fits(&o.ty, &input.ty) => {
                return Err(format!(
                "Location[{}]: the vertex shader '{}' writes {} {} but the fragment shader '{}' \
                     reads {} {}",
                input.location,
                vertex.module,
                o.ty.glsl_name(),
                named(o),
                fragment.module,
                input.ty.glsl_name(),
                named(input)
            ))
            }
            Some(_) => {}
        }
    }
    Ok(())
}

/// The numeric kind a color format's texels read as in a shader.
fn format_kind(format: vk::Format) -> Option<ScalarKind> {
    let name = format!("{format:?}");
    if name.ends_with("_UINT") {
        Some(ScalarKind::UInt)
    } else if name.ends_with("_SINT") {
        Some(ScalarKind::SInt)
    } else if name.contains("UNORM")
        || name.contains("SNORM")
        || name.contains("SFLOAT")
        || name.contains("UFLOAT")
        || name.contains("SRGB")
    {
        Some(ScalarKind::Float)
    } else {
        None
    }
}

/// Every fragment output needs a color attachment at its location, of the
/// same numeric kind (float, signed or unsigned integer).
pub(crate) fn check_color_outputs(
    fragment: &Reflection,
    formats: &[vk::Format],
) -> Result<(), String> {
    for out in &fragment.outputs {
        let Some(&format) = formats.get(out.location as usize) else {
            return Err(format!(
                "the fragment shader '{}' writes output {} at location {}, but the pipeline has \
                 {} color attachment(s)",
                fragment.module,
                named(out),
                out.location,
                formats.len()
            ));
        };
        let out_kind = out.ty.scalar().map(|s| s.kind);
        if out_kind != format_kind(format) {
            return Err(format!(
                "the fragment shader '{}' writes {} {} to location {}, but color attachment {} is \
                 {format:?}, which holds {}",
                fragment.module,
                out.ty.glsl_name(),
                named(out),
                out.location,
                out.location,
                match format_kind(format) {
                    Some(ScalarKind::Float) => "floating-point values",
                    Some(ScalarKind::SInt) => "signed integers",
                    Some(ScalarKind::UInt) => "unsigned integers",
                    _ => "no color values",
                }
            ));
        }
    }
    Ok(())
}
