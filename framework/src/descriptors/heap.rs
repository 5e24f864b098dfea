//! Bindless resources (issue 30): a descriptor set whose runtime-sized
//! arrays (`uniform sampler2D textures[]`, WGSL's `binding_array`) hold up
//! to [`HEAP_CAPACITY`] images, samplers or storage buffers each, written
//! while frames that read other elements are in flight, and bound once.
//! A resource added gets a [`HeapIndex`], the number a shader indexes the
//! array with; a removed index is reused only once the frames submitted
//! before it was removed have finished.
//!
//! The heap is made for one set of a pipeline's reflected layout (a set
//! with a runtime-sized array: pipelines give such a set the heap's
//! update-after-bind, partially bound layout), and binds with every
//! pipeline whose set is declared the same. Its other bindings (a camera
//! block beside the textures, say) are written once with
//! [`BindlessHeap::buffer`] before the heap is first bound.
//!
//! It borrows what it holds for its own life (`'r`), so no resource can be
//! dropped while the heap may hand it to a shader.
//!
//! A device without descriptor indexing gets
//! [`Error::MissingFeatures`]; so does the pipeline (its shader's
//! `RuntimeDescriptorArray` capability), before any heap.

use std::marker::PhantomData;
use std::sync::Arc;

use ash::vk;

use super::{BindableSet, Slot};
use crate::context::{Context, Shared};
use crate::error::{Error, Result, VkContext};
use crate::memory::{Buffer, Image, Sampler};
use crate::pipeline::{LayoutBinding, LayoutSource, HEAP_CAPACITY};
use crate::reflect::DescriptorKind;

/// Where a resource sits in a heap: the number its shader indexes the
/// array with ([`HeapIndex::get`]), tied to its array and its heap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct HeapIndex {
    index: u32,
    binding: u32,
    heap: u64,
    generation: u32,
}

impl HeapIndex {
    /// The element number, as the shader indexes the array.
    pub fn get(self) -> u32 {
        self.index
    }

    /// The array's binding.
    pub fn binding(self) -> u32 {
        self.binding
    }
}

/// One runtime-sized array's elements.
#[derive(Debug)]
struct Array {
    binding: u32,
    /// Per element: its generation (bumped when removed) and whether live.
    slots: Vec<(u32, bool)>,
    free: Vec<u32>,
    /// Removed elements and the newest frame serial that may read them.
    retired: Vec<(u64, u32)>,
}

/// A bindless descriptor set; see the module documentation.
pub struct BindlessHeap<'r> {
    shared: Arc<Shared>,
    uid: u64,
    born: u64,
    pool: vk::DescriptorPool,
    raw: vk::DescriptorSet,
    index: u32,
    pipeline: String,
    bindings: Vec<LayoutBinding>,
    arrays: Vec<Array>,
    /// What the `*_shared` calls handed over, kept until the heap drops.
    held: Vec<Held>,
    _resources: PhantomData<&'r ()>,
}

/// A resource a heap owns a share of (see
/// [`BindlessHeap::add_image_shared`]), held only to be dropped with it.
type Held = Arc<dyn std::any::Any + Send + Sync>;

impl std::fmt::Debug for BindlessHeap<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BindlessHeap")
            .field("set", &self.index)
            .field("pipeline", &self.pipeline)
            .field("arrays", &self.arrays.len())
            .finish()
    }
}

impl<'r> BindlessHeap<'r> {
    /// A heap for set `set` of `pipeline` (a set with at least one
    /// runtime-sized array), empty.
    pub fn new(ctx: &Context, pipeline: &dyn LayoutSource, set: u32) -> Result<Self> {
        let shared = ctx.shared.clone();
        let features = shared.info.features;
        if !features.contains(crate::Feature::DescriptorIndexing) {
            return Err(Error::MissingFeatures {
                device: shared.info.name.clone(),
                missing: crate::Feature::DescriptorIndexing.into(),
            });
        }
        let what = || {
            format!(
                "a bindless heap for set {set} of pipeline '{}'",
                pipeline.pipeline_name()
            )
        };
        let bindings = pipeline
            .resources()
            .sets
            .get(set as usize)
            .cloned()
            .unwrap_or_default();
        if !bindings.iter().any(|b| b.count == 0) {
            return Err(Error::InvalidInput {
                what: what(),
                why: "the set has no runtime-sized array (`textures[]`): write it with \
                      descriptor_set instead"
                    .into(),
            });
        }
        let mut sizes: Vec<vk::DescriptorPoolSize> = Vec::new();
        for b in &bindings {
            let n = if b.count == 0 { HEAP_CAPACITY } else { b.count };
            match sizes.iter_mut().find(|s| s.ty == b.kind.to_vk()) {
                Some(s) => s.descriptor_count += n,
                None => sizes.push(vk::DescriptorPoolSize {
                    ty: b.kind.to_vk(),
                    descriptor_count: n,
                }),
            }
        }
        let device = shared.device();
        let pool_info = vk::DescriptorPoolCreateInfo::default()
            .flags(vk::DescriptorPoolCreateFlags::UPDATE_AFTER_BIND)
            .max_sets(1)
            .pool_sizes(&sizes);
        // SAFETY: valid pool sizes on a live device with descriptor indexing.
        let pool = unsafe { device.create_descriptor_pool(&pool_info, None) }
            .vk("vkCreateDescriptorPool (bindless heap)")?;
        let mut heap = BindlessHeap {
            born: shared.born(),
            shared: shared.clone(),
            uid: heap_uid(),
            pool,
            raw: vk::DescriptorSet::null(),
            index: set,
            pipeline: pipeline.pipeline_name().to_string(),
            arrays: bindings
                .iter()
                .filter(|b| b.count == 0)
                .map(|b| Array {
                    binding: b.binding,
                    slots: Vec::new(),
                    free: Vec::new(),
                    retired: Vec::new(),
                })
                .collect(),
            bindings,
            held: Vec::new(),
            _resources: PhantomData,
        };
        let layouts = [pipeline.set_layout(set)];
        let alloc = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool)
            .set_layouts(&layouts);
        // SAFETY: the pool was sized (and flagged) for this layout.
        heap.raw = unsafe { device.allocate_descriptor_sets(&alloc) }
            .vk("vkAllocateDescriptorSets (bindless heap)")?[0];
        Ok(heap)
    }

    fn fail(&self, why: String) -> Error {
        Error::InvalidInput {
            what: format!(
                "bindless heap (set {} of pipeline '{}')",
                self.index, self.pipeline
            ),
            why,
        }
    }

    /// The binding `slot` names in this set.
    fn binding(&self, slot: Slot<'_>) -> Result<&LayoutBinding> {
        let found = self.bindings.iter().find(|b| match slot {
            Slot::Name(n) => b.name.as_deref() == Some(n),
            Slot::At { set, binding } => set == self.index && b.binding == binding,
        });
        found.ok_or_else(|| {
            let names: Vec<String> = self
                .bindings
                .iter()
                .map(|b| {
                    format!(
                        "{} (binding {})",
                        b.name.as_deref().unwrap_or("-"),
                        b.binding
                    )
                })
                .collect();
            self.fail(format!(
                "its set has no {slot}; it has {}",
                names.join(", ")
            ))
        })
    }

    /// Writes the set's plain (not runtime-sized) buffer binding `slot`.
    /// Write every such binding before the heap is first bound.
    pub fn buffer<'s>(&mut self, slot: impl Into<Slot<'s>>, buffer: &'r Buffer) -> Result<()> {
        self.write_buffer(slot.into(), buffer)
    }

    /// Writes the plain buffer binding `slot` (one uniform or storage
    /// buffer).
    fn write_buffer(&mut self, slot: Slot<'_>, buffer: &Buffer) -> Result<()> {
        let b = self.binding(slot)?.clone();
        let ok = matches!(
            b.kind,
            DescriptorKind::UniformBuffer | DescriptorKind::StorageBuffer
        ) && b.count == 1;
        if !ok {
            return Err(self.fail(format!(
                "binding {} is a {} [{}], not one buffer",
                b.binding,
                b.kind.name(),
                b.count
            )));
        }
        self.write(b.binding, 0, b.kind, Written::Buffer(buffer));
        Ok(())
    }

    /// Adds `image` with `sampler` to the combined image-sampler array
    /// `array`.
    pub fn add_texture<'s>(
        &mut self,
        array: impl Into<Slot<'s>>,
        image: &'r Image,
        sampler: &'r Sampler,
    ) -> Result<HeapIndex> {
        self.add(
            array.into(),
            DescriptorKind::CombinedImageSampler,
            Written::Combined(image, sampler),
        )
    }

    /// Adds `image` (sampled, in `SHADER_READ_ONLY_OPTIMAL`) to the image
    /// array `array`.
    pub fn add_image<'s>(
        &mut self,
        array: impl Into<Slot<'s>>,
        image: &'r Image,
    ) -> Result<HeapIndex> {
        self.add(
            array.into(),
            DescriptorKind::SampledImage,
            Written::Image(image),
        )
    }

    /// Adds `sampler` to the sampler array `array`.
    pub fn add_sampler<'s>(
        &mut self,
        array: impl Into<Slot<'s>>,
        sampler: &'r Sampler,
    ) -> Result<HeapIndex> {
        self.add(
            array.into(),
            DescriptorKind::Sampler,
            Written::Sampler(sampler),
        )
    }

    /// Adds `buffer` to the storage-buffer array `array`.
    pub fn add_buffer<'s>(
        &mut self,
        array: impl Into<Slot<'s>>,
        buffer: &'r Buffer,
    ) -> Result<HeapIndex> {
        self.add(
            array.into(),
            DescriptorKind::StorageBuffer,
            Written::Buffer(buffer),
        )
    }

    /// [`BindlessHeap::add_image`] of an image the heap keeps a share of
    /// until it drops, so that an owner of both (a model with its textures)
    /// needs no borrow between them: the heap can then be
    /// `BindlessHeap<'static>`. Removing the element does not drop it
    /// before the heap.
    pub fn add_image_shared<'s>(
        &mut self,
        array: impl Into<Slot<'s>>,
        image: &Arc<Image>,
    ) -> Result<HeapIndex> {
        let index = self.add(
            array.into(),
            DescriptorKind::SampledImage,
            Written::Image(image),
        )?;
        self.held.push(image.clone());
        Ok(index)
    }

    /// [`BindlessHeap::add_sampler`] of a sampler the heap keeps a share of
    /// (as [`BindlessHeap::add_image_shared`]).
    pub fn add_sampler_shared<'s>(
        &mut self,
        array: impl Into<Slot<'s>>,
        sampler: &Arc<Sampler>,
    ) -> Result<HeapIndex> {
        let index = self.add(
            array.into(),
            DescriptorKind::Sampler,
            Written::Sampler(sampler),
        )?;
        self.held.push(sampler.clone());
        Ok(index)
    }

    /// [`BindlessHeap::buffer`] of a buffer the heap keeps a share of (as
    /// [`BindlessHeap::add_image_shared`]).
    pub fn buffer_shared<'s>(
        &mut self,
        slot: impl Into<Slot<'s>>,
        buffer: &Arc<Buffer>,
    ) -> Result<()> {
        self.write_buffer(slot.into(), buffer)?;
        self.held.push(buffer.clone());
        Ok(())
    }

    /// Removes the element `index`: reused once the frames submitted so far
    /// (which may read it) have finished. An index of another heap, or one
    /// removed already, is an error.
    pub fn remove(&mut self, index: HeapIndex) -> Result<()> {
        let serial = self.shared.born();
        let uid = self.uid;
        let array = self.arrays.iter_mut().find(|a| a.binding == index.binding);
        let slot = array.and_then(|a| {
            let live = a.slots.get(index.index as usize).copied();
            (index.heap == uid && live == Some((index.generation, true))).then_some(a)
        });
        let Some(a) = slot else {
            return Err(self.fail(format!(
                "element {} of binding {} is not live in this heap (removed already, or \
                 another heap's)",
                index.index, index.binding
            )));
        };
        let s = &mut a.slots[index.index as usize];
        *s = (s.0.wrapping_add(1), false);
        a.retired.push((serial, index.index));
        Ok(())
    }

    /// How many elements of `array` are live.
    pub fn live<'s>(&self, array: impl Into<Slot<'s>>) -> usize {
        let Ok(b) = self.binding(array.into()) else {
            return 0;
        };
        self.arrays
            .iter()
            .find(|a| a.binding == b.binding)
            .map_or(0, |a| a.slots.iter().filter(|s| s.1).count())
    }

    fn add(
        &mut self,
        slot: Slot<'_>,
        kind: DescriptorKind,
        what: Written<'_>,
    ) -> Result<HeapIndex> {
        let b = self.binding(slot)?.clone();
        if b.count != 0 || b.kind != kind {
            return Err(self.fail(format!(
                "{slot} is a {} [{}], not a runtime-sized array of {}",
                b.kind.name(),
                b.count,
                kind.name()
            )));
        }
        let done = self.shared.completed();
        let a = self
            .arrays
            .iter_mut()
            .find(|a| a.binding == b.binding)
            .expect("every runtime array has its entry");
        let (free, retired) = (&mut a.free, &mut a.retired);
        retired.retain(|&(serial, i)| {
            let reusable = serial <= done;
            if reusable {
                free.push(i);
            }
            !reusable
        });
        let index = match a.free.pop() {
            Some(i) => i,
            None if (a.slots.len() as u32) < HEAP_CAPACITY => {
                a.slots.push((0, false));
                a.slots.len() as u32 - 1
            }
            None => {
                return Err(self.fail(format!(
                    "{slot} holds {HEAP_CAPACITY} elements already (HEAP_CAPACITY): remove some"
                )))
            }
        };
        a.slots[index as usize].1 = true;
        let generation = a.slots[index as usize].0;
        self.write(b.binding, index, kind, what);
        Ok(HeapIndex {
            index,
            binding: b.binding,
            heap: self.uid,
            generation,
        })
    }

    fn write(&self, binding: u32, element: u32, kind: DescriptorKind, what: Written<'_>) {
        let mut write = vk::WriteDescriptorSet::default()
            .dst_set(self.raw)
            .dst_binding(binding)
            .dst_array_element(element)
            .descriptor_type(kind.to_vk());
        let (view, sampler, buffer) = match what {
            Written::Buffer(b) => (vk::ImageView::null(), vk::Sampler::null(), Some(b)),
            Written::Image(i) => (i.view(), vk::Sampler::null(), None),
            Written::Sampler(s) => (vk::ImageView::null(), s.raw(), None),
            Written::Combined(i, s) => (i.view(), s.raw(), None),
        };
        let buffer_info = buffer.map(|b| {
            [vk::DescriptorBufferInfo {
                buffer: b.raw(),
                offset: 0,
                range: vk::WHOLE_SIZE,
            }]
        });
        let image_info = [vk::DescriptorImageInfo {
            sampler,
            image_view: view,
            image_layout: if view == vk::ImageView::null() {
                vk::ImageLayout::UNDEFINED
            } else {
                vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL
            },
        }];
        write = match &buffer_info {
            Some(info) => write.buffer_info(info),
            None => write.image_info(&image_info),
        };
        // SAFETY: the binding and element lie in this set's layout with
        // this type; the element is not read by a frame in flight (new, or
        // retired until its frames finished: UPDATE_UNUSED_WHILE_PENDING),
        // and the resource is borrowed for the heap's life.
        unsafe { self.shared.device().update_descriptor_sets(&[write], &[]) };
    }
}

/// What one descriptor write holds.
#[derive(Clone, Copy)]
enum Written<'a> {
    Buffer(&'a Buffer),
    Image(&'a Image),
    Sampler(&'a Sampler),
    Combined(&'a Image, &'a Sampler),
}

fn heap_uid() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

impl BindableSet for BindlessHeap<'_> {
    fn index(&self) -> u32 {
        self.index
    }
    fn bindings(&self) -> &[LayoutBinding] {
        &self.bindings
    }
    fn raw(&self) -> vk::DescriptorSet {
        self.raw
    }
}

impl Drop for BindlessHeap<'_> {
    fn drop(&mut self) {
        // Frames submitted since it was made may still use it.
        self.shared.wait_frames_since(self.born);
        // SAFETY: no frame in flight uses the set any more; the pool is ours.
        unsafe {
            self.shared
                .device()
                .destroy_descriptor_pool(self.pool, None)
        };
    }
}
