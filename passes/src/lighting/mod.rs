//! The lighting passes: SPEC.md's direct light (Lambert + Phong or
//! Blinn–Phong) + ambient (constant, hemispheric, spherical harmonics of
//! order 1 and 2, irradiance cubemap) + emission, on the GPU ([`forward`],
//! [`deferred`]) and on the CPU ([`spec`]) for tests.

pub mod deferred;
pub mod forward;
pub mod spec;

pub use deferred::DeferredLighting;
pub use forward::{
    ForwardLighting, Instance, MaterialTextures, MaterialUniform, SceneUniform, TangentVertex,
    MAX_LIGHTS,
};
pub use spec::{Ambient, Light, Material, Specular};
