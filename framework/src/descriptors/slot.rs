//! Where a descriptor goes: a shader's name for it, or its set and binding.

/// Where a resource goes: the name the shaders give it, or set and binding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot<'a> {
    /// The variable (or block) name in the shaders.
    Name(&'a str),
    /// `layout(set = S, binding = B)`.
    At {
        /// The set.
        set: u32,
        /// The binding.
        binding: u32,
    },
}

impl<'a> From<&'a str> for Slot<'a> {
    fn from(name: &'a str) -> Self {
        Slot::Name(name)
    }
}

impl<'a> From<(u32, u32)> for Slot<'a> {
    fn from((set, binding): (u32, u32)) -> Self {
        Slot::At { set, binding }
    }
}

impl std::fmt::Display for Slot<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Slot::Name(n) => write!(f, "'{n}'"),
            Slot::At { set, binding } => write!(f, "set {set} binding {binding}"),
        }
    }
}
