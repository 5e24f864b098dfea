//! Matching vertex shader inputs to vertex buffer bindings.

use ash::vk;

use super::{Vertex, VertexField};
use crate::error::{Error, Misfit, Result, VertexLayoutError};
use crate::reflect::{InterfaceVar, Reflection, ScalarKind};

/// The vertex input state: bindings and attributes, exactly as Vulkan takes
/// them.
#[derive(Debug, Clone, Default)]
pub struct VertexLayout {
    /// One entry per vertex buffer binding.
    pub bindings: Vec<vk::VertexInputBindingDescription>,
    /// One entry per shader input location, in location order.
    pub attributes: Vec<vk::VertexInputAttributeDescription>,
}

/// One vertex buffer binding: a Rust vertex type and how it advances.
#[derive(Debug, Clone)]
pub struct VertexBinding {
    /// The binding number.
    pub binding: u32,
    /// Bytes between consecutive elements.
    pub stride: u32,
    /// Per vertex or per instance.
    pub input_rate: vk::VertexInputRate,
    /// The type's fields.
    pub fields: Vec<VertexField>,
    /// The type's name, for messages.
    pub type_name: &'static str,
}

impl VertexBinding {
    /// `T` at binding `binding`, advancing per vertex.
    pub fn per_vertex<T: Vertex>(binding: u32) -> Self {
        Self::new::<T>(binding, vk::VertexInputRate::VERTEX)
    }

    /// `T` at binding `binding`, advancing per instance.
    pub fn per_instance<T: Vertex>(binding: u32) -> Self {
        Self::new::<T>(binding, vk::VertexInputRate::INSTANCE)
    }

    fn new<T: Vertex>(binding: u32, input_rate: vk::VertexInputRate) -> Self {
        let full = std::any::type_name::<T>();
        VertexBinding {
            binding,
            stride: T::stride(),
            input_rate,
            fields: T::fields(),
            type_name: full.rsplit("::").next().unwrap_or(full),
        }
    }
}

/// Whether a shader input name and a field name refer to the same thing:
/// equal, or equal after dropping a leading `in`, `in_`, `a_` or `v_` from
/// the shader name, ignoring case (`inPosition` ↔ `position`).
fn names_match(input: &str, field: &str) -> bool {
    if input == field {
        return true;
    }
    let lower = input.to_ascii_lowercase();
    let field = field.to_ascii_lowercase().replace('_', "");
    ["in_", "a_", "v_", "in"]
        .iter()
        .filter_map(|p| lower.strip_prefix(p))
        .chain(std::iter::once(lower.as_str()))
        .any(|rest| rest.replace('_', "") == field)
}

fn describe(input: &InterfaceVar) -> String {
    match &input.name {
        Some(n) => format!(
            "input '{n}' (location {}, {})",
            input.location,
            input.ty.glsl_name()
        ),
        None => format!(
            "input at location {} ({})",
            input.location,
            input.ty.glsl_name()
        ),
    }
}

impl VertexLayout {
    /// The layout from the vertex shader alone: every input in location
    /// order, tightly packed into one interleaved binding 0.
    pub fn packed(shader: &Reflection) -> Result<Self> {
        let mut attributes = Vec::new();
        let mut offset = 0u32;
        for input in &shader.inputs {
            let slots = input.ty.vertex_slots().ok_or_else(|| {
                Error::from(VertexLayoutError::NotAnAttribute {
                    shader: shader.module.clone(),
                    input: describe(input),
                })
            })?;
            for (i, slot) in slots.iter().enumerate() {
                if let Some((format, size)) = slot {
                    let location = input.location.checked_add(i as u32).ok_or_else(|| {
                        Error::InvalidInput {
                            what: format!(
                                "input {} of shader '{}'",
                                describe(input),
                                shader.module
                            ),
                            why: "its locations run past the largest location".to_string(),
                        }
                    })?;
                    attributes.push(vk::VertexInputAttributeDescription {
                        location,
                        binding: 0,
                        format: *format,
                        offset,
                    });
                    offset += size;
                }
            }
        }
        let bindings = if attributes.is_empty() {
            Vec::new()
        } else {
            vec![vk::VertexInputBindingDescription {
                binding: 0,
                stride: offset,
                input_rate: vk::VertexInputRate::VERTEX,
            }]
        };
        Ok(VertexLayout {
            bindings,
            attributes,
        })
    }

    /// The layout that feeds `shader`'s inputs from the fields of the given
    /// bindings. Each input is matched to a field with its location
    /// (`#[vertex(location = N)]`) or, failing that, its name. Errors name
    /// the input and the field: an input that no field provides, a field
    /// whose format does not fit (float against int, 32 against 64 bits,
    /// too few components, a matrix of other size), an offset past the
    /// stride, or two bindings with one number.
    pub fn derive(shader: &Reflection, bindings: &[VertexBinding]) -> Result<Self> {
        let shader_name = || shader.module.clone();
        for (i, b) in bindings.iter().enumerate() {
            if bindings[..i].iter().any(|o| o.binding == b.binding) {
                return Err(VertexLayoutError::BindingTwice {
                    shader: shader_name(),
                    binding: b.binding,
                }
                .into());
            }
            for f in &b.fields {
                if f.offset + f.size() > b.stride {
                    return Err(VertexLayoutError::PastStride {
                        shader: shader_name(),
                        field: f.name.to_string(),
                        vertex_type: b.type_name.to_string(),
                        end: f.offset + f.size(),
                        stride: b.stride,
                    }
                    .into());
                }
            }
        }
        let mut attributes = Vec::new();
        for input in &shader.inputs {
            let by_location = bindings.iter().find_map(|b| {
                b.fields
                    .iter()
                    .find(|f| f.location == Some(input.location))
                    .map(|f| (b, f))
            });
            let by_name = || {
                let name = input.name.as_deref()?;
                bindings.iter().find_map(|b| {
                    b.fields
                        .iter()
                        .filter(|f| f.location.is_none())
                        .find(|f| names_match(name, f.name))
                        .map(|f| (b, f))
                })
            };
            let (binding, field) = by_location.or_else(by_name).ok_or_else(|| {
                Error::from(VertexLayoutError::NoField {
                    shader: shader_name(),
                    input: describe(input),
                    location: input.location,
                    types: bindings.iter().map(|b| b.type_name.to_string()).collect(),
                })
            })?;
            check_fit(input, field, binding).map_err(|misfit| match misfit {
                Some(misfit) => VertexLayoutError::Misfit {
                    shader: shader_name(),
                    field: field.name.to_string(),
                    vertex_type: binding.type_name.to_string(),
                    field_type: field.glsl.to_string(),
                    input: describe(input),
                    misfit,
                },
                None => VertexLayoutError::NotAnAttribute {
                    shader: shader_name(),
                    input: describe(input),
                },
            })?;
            for column in 0..field.columns {
                let format = field.format().ok_or_else(|| {
                    Error::from(VertexLayoutError::NoFormat {
                        shader: shader_name(),
                        field: field.name.to_string(),
                        ty: field.glsl.to_string(),
                    })
                })?;
                let double_wide = field.column_size() > 16;
                attributes.push(vk::VertexInputAttributeDescription {
                    location: input.location + column * if double_wide { 2 } else { 1 },
                    binding: binding.binding,
                    format,
                    offset: field.offset + column * field.column_size(),
                });
            }
        }
        attributes.sort_by_key(|a| a.location);
        let bindings = bindings
            .iter()
            .map(|b| vk::VertexInputBindingDescription {
                binding: b.binding,
                stride: b.stride,
                input_rate: b.input_rate,
            })
            .collect();
        Ok(VertexLayout {
            bindings,
            attributes,
        })
    }
}

/// Whether `field` can feed `input`: how it differs if not (`None`: the
/// input cannot be a vertex attribute at all).
fn check_fit(
    input: &InterfaceVar,
    field: &VertexField,
    _binding: &VertexBinding,
) -> Result<(), Option<Misfit>> {
    let input_scalar = input.ty.scalar().ok_or(None)?;
    let kind = |k: ScalarKind| match k {
        ScalarKind::Float => "floating-point",
        ScalarKind::SInt => "signed integer",
        ScalarKind::UInt => "unsigned integer",
        ScalarKind::Bool => "boolean",
    };
    let reads = field.reads_as;
    if input_scalar.kind != reads.kind {
        // Small integers reach float inputs only normalized.
        if input_scalar.kind == ScalarKind::Float && field.scalar.bits < 32 && !field.normalized {
            return Err(Some(Misfit::NotNormalized {
                bits: field.scalar.bits,
            }));
        }
        return Err(Some(Misfit::Kind {
            field: if field.normalized {
                "normalized (floating-point)"
            } else {
                kind(reads.kind)
            },
            input: kind(input_scalar.kind),
        }));
    }
    if input_scalar.bits != reads.bits {
        return Err(Some(Misfit::Bits {
            field: reads.bits,
            input: input_scalar.bits,
        }));
    }
    let (columns, rows) = match &input.ty {
        crate::reflect::ShaderType::Matrix { columns, rows, .. } => (*columns, *rows),
        crate::reflect::ShaderType::Vector { count, .. } => (1, *count),
        crate::reflect::ShaderType::Scalar(_) => (1, 1),
        _ => return Err(Some(Misfit::Array)),
    };
    if field.columns != columns {
        return Err(Some(Misfit::Columns {
            field: field.columns,
            input: columns,
        }));
    }
    if field.components < rows {
        return Err(Some(Misfit::Components {
            field: field.components,
            input: rows,
        }));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shader_names_match_field_names() {
        assert!(names_match("inPosition", "position"));
        assert!(names_match("in_normal", "normal"));
        assert!(names_match("aTexCoord", "a_tex_coord"));
        assert!(names_match("uv", "uv"));
        assert!(names_match("inUV", "uv"));
        assert!(!names_match("inColor", "position"));
    }
}
