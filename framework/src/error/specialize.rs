//! Why a specialization does not fit a pipeline.

/// Why a specialization does not fit a pipeline's shaders.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecializeError {
    /// No shader of the pipeline has a constant of this name.
    #[error(
        "pipeline '{pipeline}': no specialization constant named '{name}' in its shaders; \
         they declare {}", list(.known)
    )]
    UnknownName {
        /// The pipeline.
        pipeline: String,
        /// The name asked for.
        name: String,
        /// The constants the shaders declare (`NAME (id N, type)`).
        known: Vec<String>,
    },
    /// No shader of the pipeline has a constant with this `constant_id`.
    #[error(
        "pipeline '{pipeline}': no specialization constant has constant_id {id}; \
         its shaders declare {}", list(.known)
    )]
    UnknownId {
        /// The pipeline.
        pipeline: String,
        /// The id asked for.
        id: u32,
        /// The constants the shaders declare (`NAME (id N, type)`).
        known: Vec<String>,
    },
    /// The value's type is not the constant's.
    #[error(
        "pipeline '{pipeline}': specialization constant {constant} of shader '{shader}' is a \
         {expected}, but the value given is a {given} ({value}); pass a {expected}"
    )]
    WrongType {
        /// The pipeline.
        pipeline: String,
        /// The shader that declares the constant.
        shader: String,
        /// The constant, as `NAME (id N)`.
        constant: String,
        /// Its declared type.
        expected: String,
        /// The value's type.
        given: String,
        /// The value.
        value: String,
    },
}

fn list(known: &[String]) -> String {
    if known.is_empty() {
        "none".to_string()
    } else {
        known.join(", ")
    }
}
