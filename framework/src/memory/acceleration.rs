//! Ray-tracing acceleration structures (issue 31) as resources: a
//! `VkAccelerationStructureKHR` in a buffer of its own, destroyed when
//! dropped once the frames that may trace it have finished (as buffers
//! are). Building one records commands, so the constructors live with the
//! commands ([`AccelerationStructure::bottom_level`],
//! [`AccelerationStructure::top_level`]).

use std::sync::Arc;

use ash::vk;

use crate::context::Shared;
use crate::memory::Buffer;

/// A bottom level (triangles) or a top level (instances of bottom levels).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AccelerationLevel {
    /// Geometry: triangles in the structure's own space.
    Bottom,
    /// Instances of bottom levels, each with a transform: what a shader
    /// traces (`accelerationStructureEXT`).
    Top,
}

/// A built acceleration structure; see the module documentation.
pub struct AccelerationStructure {
    pub(crate) shared: Arc<Shared>,
    pub(crate) loader: ash::khr::acceleration_structure::Device,
    pub(crate) raw: vk::AccelerationStructureKHR,
    /// The storage the structure lives in (dropped after it).
    pub(crate) _storage: Buffer,
    pub(crate) address: u64,
    pub(crate) level: AccelerationLevel,
    pub(crate) name: String,
    /// Bottom levels an instance of a top level names: kept alive with it.
    pub(crate) _instances: Vec<Arc<AccelerationStructure>>,
    /// Triangles or instances it was built of.
    pub(crate) count: u32,
    /// A top level's instances as built, as `VkAccelerationStructureInstanceKHR`
    /// bytes: what [`AccelerationStructure::moved_input`] moves.
    pub(crate) template: Vec<u8>,
    /// Scratch bytes a refit needs.
    pub(crate) update_scratch: u64,
    /// `minAccelerationStructureScratchOffsetAlignment`.
    pub(crate) scratch_alignment: u64,
    /// A top level's scratch for refits recorded in graph passes, and its
    /// aligned address.
    pub(crate) refit_scratch: Option<(Buffer, u64)>,
    pub(crate) born: u64,
    /// Distinct for every structure made (descriptor caches key by it).
    pub(crate) uid: u64,
}

impl std::fmt::Debug for AccelerationStructure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AccelerationStructure")
            .field("name", &self.name)
            .field("level", &self.level)
            .finish_non_exhaustive()
    }
}

impl AccelerationStructure {
    /// The Vulkan handle.
    pub fn raw(&self) -> vk::AccelerationStructureKHR {
        self.raw
    }

    /// Its device address (what a top level's instances name).
    pub fn device_address(&self) -> u64 {
        self.address
    }

    /// How many triangles (bottom) or instances (top) it holds.
    pub fn primitive_count(&self) -> u32 {
        self.count
    }

    /// Bottom or top.
    pub fn level(&self) -> AccelerationLevel {
        self.level
    }

    /// Distinct for every structure made, never reused.
    pub fn uid(&self) -> u64 {
        self.uid
    }

    /// The buffer it lives in (what the graph orders its builds and traces
    /// by).
    pub fn storage(&self) -> &Buffer {
        &self._storage
    }

    /// The name given when it was built.
    pub fn name(&self) -> &str {
        &self.name
    }
}

impl Drop for AccelerationStructure {
    fn drop(&mut self) {
        // Frames submitted since it was built may still trace it.
        self.shared.wait_frames_since(self.born);
        // SAFETY: no frame in flight reads it any more; the handle is ours.
        unsafe { self.loader.destroy_acceleration_structure(self.raw, None) };
    }
}
