//! Ray-tracing acceleration structures (issue 31) as resources: a
//! `VkAccelerationStructureKHR` in a buffer of its own, destroyed when
//! dropped once the frames that may trace it have finished (as buffers
//! are). Building one records commands, so the constructors live with the
//! commands: built at once ([`AccelerationStructure::bottom_level`],
//! [`AccelerationStructure::top_level`]) or sized now and built by a graph
//! pass ([`AccelerationStructure::for_triangles`],
//! [`AccelerationStructure::for_instances`]).

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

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
    /// How it is built (fast trace or build, update, compaction).
    pub(crate) flags: vk::BuildAccelerationStructureFlagsKHR,
    /// The triangles or instances its storage was sized for.
    pub(crate) capacity: u32,
    /// A bottom level's geometry flags and most vertices (builds recorded
    /// in graph passes describe the geometry again).
    pub(crate) opaque: bool,
    pub(crate) max_vertices: u32,
    /// What it holds now (changed by builds recorded in graph passes).
    pub(crate) contents: Mutex<Contents>,
    /// Scratch bytes a build needs.
    pub(crate) build_scratch: u64,
    /// Scratch bytes a refit needs.
    pub(crate) update_scratch: u64,
    /// `minAccelerationStructureScratchOffsetAlignment`.
    pub(crate) scratch_alignment: u64,
    /// A top level's scratch for refits recorded in graph passes, and its
    /// aligned address.
    pub(crate) refit_scratch: Option<(Buffer, u64)>,
    /// A compactable bottom level built in a graph pass: the query its
    /// compacted size is written to.
    pub(crate) compaction: Option<CompactionQuery>,
    pub(crate) born: u64,
    /// Distinct for every structure made (descriptor caches key by it).
    pub(crate) uid: u64,
}

/// What a structure holds: set when it is built, at once or in a recorded
/// graph pass.
#[derive(Debug, Default)]
pub(crate) struct Contents {
    /// Whether a build of it was recorded (or done).
    pub built: bool,
    /// Triangles or instances it was built of.
    pub count: u32,
    /// Bottom levels an instance of a top level names: kept alive with it.
    pub instances: Vec<Arc<AccelerationStructure>>,
    /// A top level's instances as built, as `VkAccelerationStructureInstanceKHR`
    /// bytes: what [`AccelerationStructure::moved_input`] moves.
    pub template: Arc<Vec<u8>>,
}

/// A one-query pool a recorded build writes the compacted size into, and
/// the serial of the frame that wrote it (0: none yet).
pub(crate) struct CompactionQuery {
    pub pool: vk::QueryPool,
    pub written_at: AtomicU64,
}

impl CompactionQuery {
    /// The frame serial whose build wrote the size, if any.
    pub fn written_at(&self) -> u64 {
        self.written_at.load(Ordering::Acquire)
    }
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
        self.contents().count
    }

    /// How many triangles (bottom) or instances (top) its storage was
    /// sized for: a build recorded in a graph pass takes up to this many.
    pub fn capacity(&self) -> u32 {
        self.capacity
    }

    /// Whether it was built: at once, or by a graph pass already recorded
    /// (a structure made by [`for_triangles`](Self::for_triangles) or
    /// [`for_instances`](Self::for_instances) is not until a graph builds
    /// it, and a graph that traces it before refuses to run).
    pub fn is_built(&self) -> bool {
        self.contents().built
    }

    /// What it holds, locked (a poisoned lock is recovered: the contents
    /// are replaced whole).
    pub(crate) fn contents(&self) -> MutexGuard<'_, Contents> {
        self.contents.lock().unwrap_or_else(|p| p.into_inner())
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
        // SAFETY: no frame in flight reads it (or its query) any more; the
        // handles are ours.
        unsafe {
            self.loader.destroy_acceleration_structure(self.raw, None);
            if let Some(q) = &self.compaction {
                self.shared.device().destroy_query_pool(q.pool, None);
            }
        }
    }
}
