//! Synchronization scopes as Vulkan defines them: stages with the
//! logically earlier (first scope) or later (second scope) ones, meta
//! stages and meta accesses spelled out.

use ash::vk;

use crate::graph::compile::barriers::WRITE_BITS;

pub(super) type Stages = vk::PipelineStageFlags2;
pub(super) type Accesses = vk::AccessFlags2;

/// The stages of the graphics pipeline in logical order (stages of one
/// rank are unordered among themselves).
pub(super) const GRAPHICS_ORDER: [Stages; 11] = [
    Stages::DRAW_INDIRECT,
    Stages::from_raw(Stages::INDEX_INPUT.as_raw() | Stages::VERTEX_ATTRIBUTE_INPUT.as_raw()),
    Stages::VERTEX_SHADER,
    Stages::TESSELLATION_CONTROL_SHADER,
    Stages::TESSELLATION_EVALUATION_SHADER,
    Stages::GEOMETRY_SHADER,
    Stages::FRAGMENT_SHADING_RATE_ATTACHMENT_KHR,
    Stages::EARLY_FRAGMENT_TESTS,
    Stages::FRAGMENT_SHADER,
    Stages::LATE_FRAGMENT_TESTS,
    Stages::COLOR_ATTACHMENT_OUTPUT,
];

pub(super) const TRANSFER: Stages = Stages::from_raw(
    Stages::COPY.as_raw()
        | Stages::BLIT.as_raw()
        | Stages::RESOLVE.as_raw()
        | Stages::CLEAR.as_raw(),
);

pub(super) fn graphics_stages() -> Stages {
    GRAPHICS_ORDER.iter().fold(Stages::NONE, |a, &s| a | s)
}

/// Every stage bit the verifier knows.
pub(super) fn all_stages() -> Stages {
    graphics_stages()
        | Stages::COMPUTE_SHADER
        | Stages::RAY_TRACING_SHADER_KHR
        | TRANSFER
        | Stages::HOST
        | Stages::ACCELERATION_STRUCTURE_BUILD_KHR
        | Stages::ACCELERATION_STRUCTURE_COPY_KHR
}

/// Meta stages replaced by the stages they stand for (access scopes use
/// these, without logically earlier or later stages).
pub(super) fn meta(s: Stages) -> Stages {
    let mut out = s;
    if s.intersects(Stages::ALL_COMMANDS) {
        return all_stages();
    }
    if s.intersects(Stages::ALL_GRAPHICS) {
        out |= graphics_stages();
    }
    if s.intersects(Stages::ALL_TRANSFER) {
        out |= TRANSFER;
    }
    if s.intersects(Stages::VERTEX_INPUT) {
        out |= Stages::INDEX_INPUT | Stages::VERTEX_ATTRIBUTE_INPUT;
    }
    if s.intersects(Stages::PRE_RASTERIZATION_SHADERS) {
        out |= Stages::VERTEX_SHADER
            | Stages::TESSELLATION_CONTROL_SHADER
            | Stages::TESSELLATION_EVALUATION_SHADER
            | Stages::GEOMETRY_SHADER;
    }
    out & (all_stages() | Stages::TOP_OF_PIPE | Stages::BOTTOM_OF_PIPE)
}

/// A first synchronization scope: the stages named and those logically
/// earlier.
pub(super) fn first_scope(s: Stages) -> Stages {
    let m = meta(s);
    if m.contains(Stages::BOTTOM_OF_PIPE) {
        return all_stages();
    }
    let mut out = m & all_stages();
    for (i, &rank) in GRAPHICS_ORDER.iter().enumerate() {
        if m.intersects(rank) {
            for &earlier in &GRAPHICS_ORDER[..i] {
                out |= earlier;
            }
        }
    }
    if m.intersects(Stages::COMPUTE_SHADER | Stages::RAY_TRACING_SHADER_KHR) {
        out |= Stages::DRAW_INDIRECT;
    }
    out
}

/// A second synchronization scope: the stages named and those logically
/// later.
pub(super) fn second_scope(s: Stages) -> Stages {
    let m = meta(s);
    if m.contains(Stages::TOP_OF_PIPE) {
        return all_stages();
    }
    let mut out = m & all_stages();
    for (i, &rank) in GRAPHICS_ORDER.iter().enumerate() {
        if m.intersects(rank) {
            for &later in &GRAPHICS_ORDER[i + 1..] {
                out |= later;
            }
        }
    }
    if m.intersects(Stages::DRAW_INDIRECT) {
        out |= Stages::COMPUTE_SHADER | Stages::RAY_TRACING_SHADER_KHR;
    }
    out
}

pub(super) const READ_BITS: Accesses = Accesses::from_raw(
    Accesses::INDIRECT_COMMAND_READ.as_raw()
        | Accesses::INDEX_READ.as_raw()
        | Accesses::VERTEX_ATTRIBUTE_READ.as_raw()
        | Accesses::UNIFORM_READ.as_raw()
        | Accesses::INPUT_ATTACHMENT_READ.as_raw()
        | Accesses::SHADER_SAMPLED_READ.as_raw()
        | Accesses::SHADER_STORAGE_READ.as_raw()
        | Accesses::COLOR_ATTACHMENT_READ.as_raw()
        | Accesses::DEPTH_STENCIL_ATTACHMENT_READ.as_raw()
        | Accesses::TRANSFER_READ.as_raw()
        | Accesses::ACCELERATION_STRUCTURE_READ_KHR.as_raw()
        | Accesses::HOST_READ.as_raw(),
);

/// Meta accesses replaced by the accesses they stand for.
pub(super) fn accesses(a: Accesses) -> Accesses {
    let mut out = a;
    if a.intersects(Accesses::MEMORY_READ) {
        out |= READ_BITS;
    }
    if a.intersects(Accesses::MEMORY_WRITE) {
        out |= WRITE_BITS;
    }
    if a.intersects(Accesses::SHADER_READ) {
        out |= Accesses::SHADER_SAMPLED_READ | Accesses::SHADER_STORAGE_READ;
    }
    if a.intersects(Accesses::SHADER_WRITE) {
        out |= Accesses::SHADER_STORAGE_WRITE;
    }
    out
}
