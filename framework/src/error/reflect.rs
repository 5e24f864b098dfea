//! Why a SPIR-V module was refused before any driver saw it.

/// Why a SPIR-V module was refused before any driver saw it. Every variant
/// names the module (its file, usually).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReflectError {
    /// Not a SPIR-V 1.0–1.6 module: the byte count, magic number, version,
    /// id bound or reserved word.
    #[error("SPIR-V module '{module}': {reason}")]
    NotSpirv {
        /// The module.
        module: String,
        /// What is wrong with its header.
        reason: String,
    },
    /// An instruction that cannot be walked (a zero or too long word count,
    /// an unknown opcode) or access chains based on themselves.
    #[error("SPIR-V module '{module}': {reason}")]
    Malformed {
        /// The module.
        module: String,
        /// The word the instruction starts at (0 for a loop of chains).
        word: usize,
        /// What is wrong.
        reason: String,
    },
    /// No entry point.
    #[error("SPIR-V module '{module}': the module has no OpEntryPoint")]
    NoEntryPoint {
        /// The module.
        module: String,
    },
    /// An instruction uses an id that nothing in the module defines (a
    /// module cut short, or a broken compiler or tool).
    #[error(
        "SPIR-V module '{module}': {instruction} at word {word} uses %{id}, which the module \
         never defines (truncated? spirv-val reports this as a forward reference to an \
         undefined id)"
    )]
    UndefinedId {
        /// The module.
        module: String,
        /// The first undefined id used.
        id: u32,
        /// The instruction using it (`OpFunctionCall`, ...).
        instruction: String,
        /// Where that instruction starts.
        word: usize,
    },
    /// An instruction breaks a rule spirv-val enforces and reflection or
    /// drivers rely on: an id at or above the header's bound or defined
    /// twice, a type used before it is declared (a struct containing
    /// itself), structs nested deeper than SPIR-V's 255, a vector or
    /// matrix of a size SPIR-V has no such type for, a zero stride.
    #[error(
        "SPIR-V module '{module}': {instruction} at word {word}: {reason} (spirv-val refuses \
         this module; rebuild it with a conforming compiler)"
    )]
    Invalid {
        /// The module.
        module: String,
        /// The instruction breaking the rule (`OpTypeStruct`, ...).
        instruction: String,
        /// Where that instruction starts.
        word: usize,
        /// The rule broken, in words.
        reason: String,
    },
    /// Types nested past Lanterna's resource limit
    /// ([`MAX_TYPE_DEPTH`](crate::reflect::MAX_TYPE_DEPTH)): not a SPIR-V
    /// rule (spirv-val accepts the module), a bound on reflection's time
    /// and memory.
    #[error(
        "SPIR-V module '{module}': {instruction} at word {word}: types nest {depth} deep, past \
         Lanterna's resource limit of {limit} (reflection's time and memory grow with the \
         depth; the module is valid SPIR-V, but no compiler writes such nesting)"
    )]
    TooDeep {
        /// The module.
        module: String,
        /// The type instruction past the limit.
        instruction: String,
        /// Where it starts.
        word: usize,
        /// Its depth.
        depth: u32,
        /// The limit.
        limit: u32,
    },
    /// An entry point's interface breaks a rule spirv-val enforces:
    /// vertex or fragment variables sharing a location component, or block
    /// members that overlap.
    #[error(
        "SPIR-V module '{module}', entry point '{entry_point}': {reason} (spirv-val refuses \
         this module; rebuild it with a conforming compiler)"
    )]
    Interface {
        /// The module.
        module: String,
        /// The entry point.
        entry_point: String,
        /// The rule broken, in words.
        reason: String,
    },
    /// A function without its `OpFunctionEnd`.
    #[error(
        "SPIR-V module '{module}': function %{function} has no OpFunctionEnd (the module is \
         truncated)"
    )]
    UnendedFunction {
        /// The module.
        module: String,
        /// The function's id.
        function: u32,
    },
    /// An entry point naming an id that is not a function.
    #[error(
        "SPIR-V module '{module}': entry point '{entry_point}' names %{id}, which is not an \
         OpFunction"
    )]
    EntryPointNotFunction {
        /// The module.
        module: String,
        /// The entry point's name.
        entry_point: String,
        /// The id it names.
        id: u32,
    },
    /// The reflector refused what it read.
    #[error("SPIR-V module '{module}': {reason}")]
    Unsupported {
        /// The module.
        module: String,
        /// The reflector's reason.
        reason: String,
    },
    /// The reflector panicked on it (caught).
    #[error("SPIR-V module '{module}': the reflector could not make sense of it ({what})")]
    ReflectorPanicked {
        /// The module.
        module: String,
        /// The panic's message.
        what: String,
    },
}

impl ReflectError {
    /// The module refused (as named to reflection).
    pub fn module(&self) -> &str {
        match self {
            ReflectError::NotSpirv { module, .. }
            | ReflectError::Malformed { module, .. }
            | ReflectError::NoEntryPoint { module }
            | ReflectError::UndefinedId { module, .. }
            | ReflectError::Invalid { module, .. }
            | ReflectError::TooDeep { module, .. }
            | ReflectError::Interface { module, .. }
            | ReflectError::UnendedFunction { module, .. }
            | ReflectError::EntryPointNotFunction { module, .. }
            | ReflectError::Unsupported { module, .. }
            | ReflectError::ReflectorPanicked { module, .. } => module,
        }
    }
}
