//! Descriptor sets that persist across frames. A declared draw's or
//! dispatch's set is keyed by its layout and by the identities of the
//! resources written into it (buffers, images and samplers carry an
//! identity that is never reused); a frame that binds the same resources
//! again binds the same set, so a static scene allocates no set after its
//! first frames. Sets come from a few large pools; a set no frame has used
//! for [`EVICT_AFTER`] frames is freed (its frames have long finished).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use ash::vk;

use crate::error::{Result, VkContext};
use crate::pipeline::LayoutBinding;
use crate::reflect::DescriptorKind;

/// Frames a cached set may go unused before it is freed.
pub const EVICT_AFTER: u64 = 120;

/// Sets the first pool holds; each further pool holds twice the last.
const FIRST_POOL_SETS: u32 = 64;

/// What one binding of a cached set holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum ResourceKey {
    /// A buffer, whole.
    Buffer(u64),
    /// A dynamic uniform buffer and the window its offsets move.
    Dynamic(u64, u64),
    /// An image through its default view.
    Image(u64),
    /// One mip level of an image.
    Level(u64, u32),
    /// A sampler.
    Sampler(u64),
    /// An acceleration structure.
    Acceleration(u64),
}

/// A set's identity: its layout (binding, type, count, stages) and what
/// each binding holds.
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash)]
struct SetKey {
    layout: Vec<(u32, DescriptorKind, u32, u32)>,
    resources: Vec<(u32, ResourceKey)>,
}

#[derive(Debug)]
struct Entry {
    set: vk::DescriptorSet,
    pool: usize,
    last_used: u64,
}

/// How many sets a runner's cache made and holds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DescriptorStats {
    /// Sets allocated since the runner was made.
    pub allocated: u64,
    /// Lookups answered by a set made before.
    pub reused: u64,
    /// Sets freed because no frame used them for a while.
    pub freed: u64,
    /// Sets held now.
    pub live: usize,
    /// Descriptor pools held now.
    pub pools: usize,
}

/// FxHash (rustc's): keys here are small integers, hashed once a lookup.
#[derive(Default)]
pub(crate) struct FxHasher(u64);

impl Hasher for FxHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }
    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_u32(&mut self, i: u32) {
        self.write_u64(i as u64);
    }
    fn write_u8(&mut self, i: u8) {
        self.write_u64(i as u64);
    }
    fn write_usize(&mut self, i: usize) {
        self.write_u64(i as u64);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

/// The runner's persistent descriptor sets.
pub(crate) struct DescriptorCache {
    device: ash::Device,
    sets: HashMap<SetKey, Entry, BuildHasherDefault<FxHasher>>,
    pools: Vec<(vk::DescriptorPool, u32)>,
    /// The key being looked up (reused, so a lookup allocates nothing).
    scratch: SetKey,
    stats: DescriptorStats,
    last_evicted: u64,
}

impl DescriptorCache {
    pub(crate) fn new(device: &ash::Device) -> Self {
        DescriptorCache {
            device: device.clone(),
            sets: HashMap::default(),
            pools: Vec::new(),
            scratch: SetKey::default(),
            stats: DescriptorStats::default(),
            last_evicted: 0,
        }
    }

    pub(crate) fn stats(&self) -> DescriptorStats {
        DescriptorStats {
            live: self.sets.len(),
            pools: self.pools.len(),
            ..self.stats
        }
    }

    /// The set of `layout` holding `resources` (binding, what it holds),
    /// marked used by `frame`; made by `write` when there is none, which
    /// is handed an allocator for the set's Vulkan layout.
    pub(crate) fn get_or_write(
        &mut self,
        layout: &[LayoutBinding],
        resources: &[(u32, ResourceKey)],
        frame: u64,
        write: impl FnOnce(
            &mut dyn FnMut(vk::DescriptorSetLayout) -> Result<vk::DescriptorSet>,
        ) -> Result<vk::DescriptorSet>,
    ) -> Result<vk::DescriptorSet> {
        let mut key = std::mem::take(&mut self.scratch);
        key.layout.clear();
        key.layout.extend(
            layout
                .iter()
                .map(|b| (b.binding, b.kind, b.count, b.stages.as_raw())),
        );
        key.resources.clear();
        key.resources.extend_from_slice(resources);
        key.resources.sort_unstable_by_key(|r| r.0);
        if let Some(e) = self.sets.get_mut(&key) {
            e.last_used = frame;
            self.stats.reused += 1;
            let set = e.set;
            self.scratch = key;
            return Ok(set);
        }
        let mut made: Option<(vk::DescriptorSet, usize)> = None;
        let result = write(&mut |set_layout| {
            let (set, pool) = self.allocate(set_layout)?;
            made = Some((set, pool));
            Ok(set)
        });
        let (set, pool) = match (result, made) {
            (Ok(set), Some((_, pool))) => (set, pool),
            (result, made) => {
                if let Some((set, pool)) = made {
                    self.free(set, pool);
                }
                self.scratch = key;
                return result;
            }
        };
        self.stats.allocated += 1;
        self.sets.insert(
            key.clone(),
            Entry {
                set,
                pool,
                last_used: frame,
            },
        );
        self.scratch = key;
        Ok(set)
    }

    fn allocate(
        &mut self,
        set_layout: vk::DescriptorSetLayout,
    ) -> Result<(vk::DescriptorSet, usize)> {
        let layouts = [set_layout];
        if let Some(&(pool, _)) = self.pools.last() {
            let info = vk::DescriptorSetAllocateInfo::default()
                .descriptor_pool(pool)
                .set_layouts(&layouts);
            // SAFETY: a live pool and set layout of this device.
            match unsafe { self.device.allocate_descriptor_sets(&info) } {
                Ok(sets) => return Ok((sets[0], self.pools.len() - 1)),
                Err(vk::Result::ERROR_OUT_OF_POOL_MEMORY | vk::Result::ERROR_FRAGMENTED_POOL) => {}
                Err(e) => return Err(e).vk("vkAllocateDescriptorSets"),
            }
        }
        // A new pool, twice the last.
        let sets = self
            .pools
            .last()
            .map_or(FIRST_POOL_SETS, |&(_, n)| n.saturating_mul(2));
        let kinds = [
            vk::DescriptorType::UNIFORM_BUFFER,
            vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC,
            vk::DescriptorType::STORAGE_BUFFER,
            vk::DescriptorType::SAMPLED_IMAGE,
            vk::DescriptorType::STORAGE_IMAGE,
            vk::DescriptorType::SAMPLER,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
        ];
        let sizes: Vec<_> = kinds
            .iter()
            .map(|&ty| vk::DescriptorPoolSize {
                ty,
                descriptor_count: sets.saturating_mul(4),
            })
            .collect();
        let info = vk::DescriptorPoolCreateInfo::default()
            .flags(vk::DescriptorPoolCreateFlags::FREE_DESCRIPTOR_SET)
            .max_sets(sets)
            .pool_sizes(&sizes);
        // SAFETY: valid pool sizes on a live device.
        let pool = unsafe { self.device.create_descriptor_pool(&info, None) }
            .vk("vkCreateDescriptorPool")?;
        self.pools.push((pool, sets));
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool)
            .set_layouts(&layouts);
        // SAFETY: a fresh pool and a live set layout of this device.
        let set = unsafe { self.device.allocate_descriptor_sets(&info) }
            .vk("vkAllocateDescriptorSets")?[0];
        Ok((set, self.pools.len() - 1))
    }

    fn free(&mut self, set: vk::DescriptorSet, pool: usize) {
        // SAFETY: the set came from this pool (made with
        // FREE_DESCRIPTOR_SET) and no pending frame uses it.
        let _ = unsafe { self.device.free_descriptor_sets(self.pools[pool].0, &[set]) };
    }

    /// Frees the sets no frame has used since `frame - EVICT_AFTER`;
    /// `frame` is the frame about to record, and every frame up to
    /// `frame - frames_in_flight` has finished. Runs every few frames.
    pub(crate) fn evict(&mut self, frame: u64, frames_in_flight: u64) {
        if frame < self.last_evicted + 16 {
            return;
        }
        self.last_evicted = frame;
        let horizon = EVICT_AFTER.max(frames_in_flight + 1);
        let Some(before) = frame.checked_sub(horizon) else {
            return;
        };
        let stale: Vec<SetKey> = self
            .sets
            .iter()
            .filter(|(_, e)| e.last_used < before)
            .map(|(k, _)| k.clone())
            .collect();
        for k in stale {
            if let Some(e) = self.sets.remove(&k) {
                self.free(e.set, e.pool);
                self.stats.freed += 1;
            }
        }
    }
}

impl DescriptorCache {
    /// Destroys every pool (and so every set). The runner calls it once
    /// every frame has finished, before the device can go.
    pub(crate) fn destroy(&mut self) {
        self.sets.clear();
        for (pool, _) in self.pools.drain(..) {
            // SAFETY: every frame that used the pool's sets has finished;
            // destroying a pool frees its sets.
            unsafe { self.device.destroy_descriptor_pool(pool, None) };
        }
    }
}

impl Drop for DescriptorCache {
    fn drop(&mut self) {
        self.destroy();
    }
}
