//! Why a vertex shader's inputs and the Rust vertex types do not fit.

/// Why a vertex shader's inputs and the Rust vertex types do not fit. Every
/// variant names the shader, the input (name, location, type) and the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VertexLayoutError {
    /// A vertex format the device cannot fetch (3-component 8- and 16-bit
    /// formats are often missing on desktop GPUs).
    #[error(
        "pipeline '{pipeline}': the device ({device}) cannot fetch vertex attributes of format \
         {format:?} (location {location}); pad the field to 4 components (a [u8; 4] instead of \
         a [u8; 3]) or use 32-bit floats"
    )]
    FormatUnsupported {
        /// The pipeline.
        pipeline: String,
        /// The device's name.
        device: String,
        /// The attribute's location.
        location: u32,
        /// Its format.
        format: ash::vk::Format,
    },
    /// An input of a type vertex input cannot carry (a struct, a bool).
    #[error("vertex input of shader '{shader}': {input} cannot be a vertex attribute")]
    NotAnAttribute {
        /// The vertex shader.
        shader: String,
        /// The input: name, location, type.
        input: String,
    },
    /// Two bindings with one number.
    #[error("vertex input of shader '{shader}': binding {binding} is given twice")]
    BindingTwice {
        /// The vertex shader.
        shader: String,
        /// The binding number.
        binding: u32,
    },
    /// A field that ends past its binding's stride.
    #[error(
        "vertex input of shader '{shader}': field '{field}' of {vertex_type} ends at byte {end}, \
         past the stride {stride}"
    )]
    PastStride {
        /// The vertex shader.
        shader: String,
        /// The field.
        field: String,
        /// Its Rust type.
        vertex_type: String,
        /// Its end, in bytes.
        end: u32,
        /// The stride.
        stride: u32,
    },
    /// An input no field provides.
    #[error(
        "vertex input of shader '{shader}': vertex shader {input} is provided by no field of {}; \
         add a field with its name, mark one #[vertex(location = {location})], or feed it from \
         another binding (per-instance data: Mesh::with_instances)",
        if .types.is_empty() { "the (empty) bindings".to_string() } else { .types.join(", ") }
    )]
    NoField {
        /// The vertex shader.
        shader: String,
        /// The input: name, location, type.
        input: String,
        /// Its location.
        location: u32,
        /// The vertex types given.
        types: Vec<String>,
    },
    /// A field of a type without a vertex format.
    #[error("vertex input of shader '{shader}': field '{field}' ({ty}) has no vertex format")]
    NoFormat {
        /// The vertex shader.
        shader: String,
        /// The field.
        field: String,
        /// Its GLSL type.
        ty: String,
    },
    /// A field that cannot feed its input.
    #[error(
        "vertex input of shader '{shader}': field '{field}' of {vertex_type} ({field_type}) does \
         not fit vertex shader {input}: {misfit}"
    )]
    Misfit {
        /// The vertex shader.
        shader: String,
        /// The field.
        field: String,
        /// Its Rust type.
        vertex_type: String,
        /// The field's GLSL type.
        field_type: String,
        /// The input: name, location, type.
        input: String,
        /// How they differ.
        misfit: Misfit,
    },
}

/// How a vertex field differs from the input it would feed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Misfit {
    /// Floating point against integer, signed against unsigned.
    #[error("{field} against {input}")]
    Kind {
        /// The field's numeric kind.
        field: &'static str,
        /// The input's.
        input: &'static str,
    },
    /// 32-bit against 64-bit components.
    #[error("{field}-bit components against {input}-bit")]
    Bits {
        /// The field's component width.
        field: u32,
        /// The input's.
        input: u32,
    },
    /// An array input (fed one field per element).
    #[error("arrays are fed by one field per element")]
    Array,
    /// An 8- or 16-bit integer field against a float input.
    #[error(
        "a {bits}-bit integer field feeds a float input only normalized: mark the field \
         #[vertex(normalized)] (0..max maps to 0.0..1.0), or declare the input uint / int"
    )]
    NotNormalized {
        /// The field's component width.
        bits: u32,
    },
    /// A matrix of another column count.
    #[error("{field} column(s) against {input}")]
    Columns {
        /// The field's columns.
        field: u32,
        /// The input's.
        input: u32,
    },
    /// Fewer components than the input has.
    #[error("too few components, {field} against {input}")]
    Components {
        /// The field's components.
        field: u32,
        /// The input's.
        input: u32,
    },
}
