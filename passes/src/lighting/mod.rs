//! The lighting passes: SPEC.md's direct light (Lambert + Phong or
//! Blinn–Phong) + ambient (constant, hemispheric, spherical harmonics of
//! order 1 and 2) + emission, on the GPU ([`forward`]) and on the CPU
//! ([`spec`]) for tests.

pub mod forward;
pub mod spec;

pub use forward::{ForwardLighting, Instance, MaterialUniform, SceneUniform, MAX_LIGHTS};
pub use spec::{Ambient, Light, Material, Specular};
