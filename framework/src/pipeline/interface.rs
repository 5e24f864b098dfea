//! Checks between stages: vertex outputs against fragment inputs, fragment
//! outputs against color attachments.

use ash::vk;

use crate::error::InterfaceError;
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

/// Every interface location within the device's limits: vertex inputs
/// below `maxVertexInputAttributes`, vertex outputs and fragment inputs
/// below a quarter of `maxVertexOutputComponents` /
/// `maxFragmentInputComponents`, fragment outputs below
/// `maxColorAttachments` (a Location of 0xFFFFFFFF is valid SPIR-V, and
/// no device's).
pub(crate) fn check_locations(
    pipeline: &str,
    (vertex, fragment): (&Reflection, &Reflection),
    limits: &vk::PhysicalDeviceLimits,
) -> Result<(), Box<InterfaceError>> {
    let checks = [
        (
            vertex,
            &vertex.inputs,
            "vertex input",
            limits.max_vertex_input_attributes,
            "maxVertexInputAttributes",
        ),
        (
            vertex,
            &vertex.outputs,
            "vertex output",
            limits.max_vertex_output_components / 4,
            "maxVertexOutputComponents / 4",
        ),
        (
            fragment,
            &fragment.inputs,
            "fragment input",
            limits.max_fragment_input_components / 4,
            "maxFragmentInputComponents / 4",
        ),
        (
            fragment,
            &fragment.outputs,
            "fragment output",
            limits.max_color_attachments,
            "maxColorAttachments",
        ),
    ];
    for (shader, vars, what, limit, name) in checks {
        if let Some(v) = vars.iter().find(|v| v.location >= limit) {
            return Err(Box::new(InterfaceError::LocationPastLimit {
                pipeline: pipeline.to_string(),
                shader: shader.module.clone(),
                what,
                variable: named(v),
                location: v.location,
                limit,
                limit_name: name,
            }));
        }
    }
    Ok(())
}

/// Every fragment input must be written by the vertex shader at its
/// location, with a type that fits. Unused vertex outputs are fine.
pub(crate) fn check_stage_interface(
    pipeline: &str,
    vertex: &Reflection,
    fragment: &Reflection,
) -> Result<(), Box<InterfaceError>> {
    for input in &fragment.inputs {
        let out = vertex
            .outputs
            .iter()
            .find(|o| o.location == input.location && o.component == input.component);
        match out {
            None => {
                return Err(Box::new(InterfaceError::MissingInput {
                    pipeline: pipeline.to_string(),
                    location: input.location,
                    input: named(input),
                    fragment: fragment.module.clone(),
                    vertex: vertex.module.clone(),
                    written: vertex.outputs.iter().map(|o| o.location).collect(),
                }))
            }
            Some(o) if !fits(&o.ty, &input.ty) => {
                return Err(Box::new(InterfaceError::TypeMismatch {
                    pipeline: pipeline.to_string(),
                    location: input.location,
                    vertex: vertex.module.clone(),
                    written_type: o.ty.glsl_name(),
                    written: named(o),
                    fragment: fragment.module.clone(),
                    read_type: input.ty.glsl_name(),
                    read: named(input),
                }))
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
    pipeline: &str,
    fragment: &Reflection,
    formats: &[vk::Format],
) -> Result<(), Box<InterfaceError>> {
    for out in &fragment.outputs {
        let Some(&format) = formats.get(out.location as usize) else {
            return Err(Box::new(InterfaceError::NoAttachment {
                pipeline: pipeline.to_string(),
                shader: fragment.module.clone(),
                output: named(out),
                location: out.location,
                attachments: formats.len(),
            }));
        };
        let out_kind = out.ty.scalar().map(|s| s.kind);
        if out_kind != format_kind(format) {
            return Err(Box::new(InterfaceError::AttachmentKind {
                pipeline: pipeline.to_string(),
                shader: fragment.module.clone(),
                ty: out.ty.glsl_name(),
                output: named(out),
                location: out.location,
                format,
                holds: match format_kind(format) {
                    Some(ScalarKind::Float) => "floating-point values",
                    Some(ScalarKind::SInt) => "signed integers",
                    Some(ScalarKind::UInt) => "unsigned integers",
                    _ => "no color values",
                },
            }));
        }
    }
    Ok(())
}
