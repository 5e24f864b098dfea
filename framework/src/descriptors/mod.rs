//! Descriptor sets written by resource name (or set and binding), checked
//! against the pipeline's reflected layout.
//!
//! ```no_run
//! # use lanterna::*;
//! # fn f(ctx: &Context, pipeline: &GraphicsPipeline, ubo: &Buffer, albedo: &Image, s: &Sampler) -> Result<()> {
//! let set = pipeline
//!     .descriptor_set(ctx, 0)
//!     .buffer("scene", ubo)?          // a uniform block, by name
//!     .image("albedo", albedo)?       // a texture2D
//!     .sampler((0, 3), s)?            // or by set and binding
//!     .build()?;
//! # Ok(()) }
//! ```

use std::marker::PhantomData;
use std::sync::Arc;

use ash::vk;

use crate::context::{Context, Shared};
use crate::error::{Error, Result, VkContext};
use crate::memory::{AccelerationLevel, AccelerationStructure, Buffer, Image, Sampler};
use crate::pipeline::{ComputePipeline, GraphicsPipeline, LayoutBinding, LayoutSource};
use crate::reflect::DescriptorKind;

mod heap;
mod slot;
mod write;

pub use crate::pipeline::HEAP_CAPACITY;
pub use heap::{BindlessHeap, HeapIndex};
pub use slot::Slot;

enum Entry<'a> {
    Buffer(&'a Buffer),
    /// A dynamic uniform buffer: the window of `range` bytes that each
    /// draw's dynamic offset moves.
    Dynamic(&'a Buffer, u64),
    Image(&'a Image),
    View(vk::ImageView),
    StorageView(vk::ImageView),
    Sampler(&'a Sampler),
    Combined(&'a Image, &'a Sampler),
    Acceleration(&'a AccelerationStructure),
}

/// Collects the resources of one descriptor set; see the module example.
pub struct DescriptorSetBuilder<'a> {
    ctx: &'a Context,
    pipeline: &'a dyn LayoutSource,
    set: u32,
    entries: Vec<(LayoutBinding, Entry<'a>)>,
}

impl GraphicsPipeline {
    /// Starts writing descriptor set `set` of this pipeline's layout.
    pub fn descriptor_set<'a>(&'a self, ctx: &'a Context, set: u32) -> DescriptorSetBuilder<'a> {
        DescriptorSetBuilder::new(ctx, self, set)
    }
}

impl ComputePipeline {
    /// Starts writing descriptor set `set` of this pipeline's layout.
    pub fn descriptor_set<'a>(&'a self, ctx: &'a Context, set: u32) -> DescriptorSetBuilder<'a> {
        DescriptorSetBuilder::new(ctx, self, set)
    }
}

impl<'a> DescriptorSetBuilder<'a> {
    /// Starts writing set `set` of `pipeline`'s layout.
    pub fn new(ctx: &'a Context, pipeline: &'a dyn LayoutSource, set: u32) -> Self {
        DescriptorSetBuilder {
            ctx,
            pipeline,
            set,
            entries: Vec::new(),
        }
    }

    fn fail(&self, why: String) -> Error {
        Error::InvalidInput {
            what: format!(
                "descriptor set {} of pipeline '{}'",
                self.set,
                self.pipeline.pipeline_name()
            ),
            why,
        }
    }

    /// The binding `slot` names, checked to be in this set and of one of
    /// `kinds`.
    fn resolve(
        &self,
        slot: Slot<'_>,
        kinds: &[DescriptorKind],
        what: &str,
    ) -> Result<LayoutBinding> {
        let layout = self.pipeline.resources();
        let found = match slot {
            Slot::Name(name) => layout.find(name).map(|(s, b)| (s, b.clone())),
            Slot::At { set, binding } => layout
                .sets
                .get(set as usize)
                .and_then(|bs| bs.iter().find(|b| b.binding == binding))
                .map(|b| (set, b.clone())),
        };
        let Some((set, binding)) = found else {
            let names: Vec<String> = layout
                .sets
                .iter()
                .enumerate()
                .flat_map(|(s, bs)| {
                    bs.iter().map(move |b| {
                        format!(
                            "{} (set {s} binding {})",
                            b.name.as_deref().unwrap_or("-"),
                            b.binding
                        )
                    })
                })
                .collect();
            return Err(self.fail(format!(
                "no shader of the pipeline declares {slot}; it declares {}",
                if names.is_empty() {
                    "no resources".to_string()
                } else {
                    names.join(", ")
                }
            )));
        };
        if set != self.set {
            return Err(self.fail(format!("{slot} is in set {set}, not set {}", self.set)));
        }
        if binding.count == 0 {
            return Err(self.fail(format!(
                "{slot} is a runtime-sized array: its set is a bindless heap's (make a \
                 BindlessHeap for set {} of the pipeline)",
                self.set
            )));
        }
        if !kinds.contains(&binding.kind) {
            return Err(self.fail(format!(
                "{slot} is a {} in the shaders, but {what} was given",
                binding.kind.name()
            )));
        }
        if binding.count != 1 {
            return Err(self.fail(format!(
                "{slot} is an array of {}; arrays of descriptors are not supported yet",
                binding.count
            )));
        }
        if self
            .entries
            .iter()
            .any(|(b, _)| b.binding == binding.binding)
        {
            return Err(self.fail(format!("{slot} is given twice")));
        }
        Ok(binding)
    }

    /// A top-level acceleration structure (`accelerationStructureEXT`,
    /// WGSL's `acceleration_structure`): what the shader's ray queries
    /// trace.
    pub fn acceleration_structure(
        mut self,
        slot: impl Into<Slot<'a>>,
        structure: &'a AccelerationStructure,
    ) -> Result<Self> {
        let kinds = [DescriptorKind::AccelerationStructure];
        let b = self.resolve(slot.into(), &kinds, "an acceleration structure")?;
        if structure.level() != AccelerationLevel::Top {
            return Err(self.fail(format!(
                "'{}' is a bottom level: shaders trace top levels (AccelerationStructure::top_level)",
                structure.name()
            )));
        }
        self.entries.push((b, Entry::Acceleration(structure)));
        Ok(self)
    }

    /// A uniform or storage buffer.
    pub fn buffer(mut self, slot: impl Into<Slot<'a>>, buffer: &'a Buffer) -> Result<Self> {
        let kinds = [DescriptorKind::UniformBuffer, DescriptorKind::StorageBuffer];
        let b = self.resolve(slot.into(), &kinds, "a buffer")?;
        if let Some(size) = b.block_size {
            if buffer.size() < size as u64 {
                return Err(self.fail(format!(
                    "buffer '{}' holds {} bytes, the block needs {size}",
                    buffer.name(),
                    buffer.size()
                )));
            }
        }
        self.entries.push((b, Entry::Buffer(buffer)));
        Ok(self)
    }

    /// A dynamic uniform buffer (a block the pipeline was told to bind
    /// with a dynamic offset): `range` bytes from the offset given when the
    /// set is bound.
    pub fn dynamic_buffer(
        mut self,
        slot: impl Into<Slot<'a>>,
        buffer: &'a Buffer,
        range: u64,
    ) -> Result<Self> {
        let kinds = [DescriptorKind::UniformBufferDynamic];
        let b = self.resolve(slot.into(), &kinds, "a dynamic uniform buffer")?;
        let need = b.block_size.map_or(1, u64::from).max(1);
        if range < need || range > buffer.size() {
            return Err(self.fail(format!(
                "a window of {range} bytes of buffer '{}' ({} bytes) cannot hold the block of \
                 {need} bytes",
                buffer.name(),
                buffer.size()
            )));
        }
        self.entries.push((b, Entry::Dynamic(buffer, range)));
        Ok(self)
    }

    /// A sampled image (`texture2D`, layout `SHADER_READ_ONLY_OPTIMAL`) or a
    /// storage image (`image2D`, layout `GENERAL`).
    pub fn image(mut self, slot: impl Into<Slot<'a>>, image: &'a Image) -> Result<Self> {
        let kinds = [DescriptorKind::SampledImage, DescriptorKind::StorageImage];
        let b = self.resolve(slot.into(), &kinds, "an image")?;
        self.check_format(&b, image)?;
        self.entries.push((b, Entry::Image(image)));
        Ok(self)
    }

    /// A storage image whose shader declares its format (`layout(rgba8)`)
    /// takes an image of that format: another is read and written as the
    /// declared one, reinterpreted.
    fn check_format(&self, b: &LayoutBinding, image: &Image) -> Result<()> {
        match b.format {
            Some(declared)
                if b.kind == DescriptorKind::StorageImage && declared != image.format() =>
            {
                Err(self.fail(format!(
                    "storage image '{}' is declared {declared:?} by the shader, but image '{}' \
                     is {:?}: make the image {declared:?}, or change the shader's layout format",
                    b.name.as_deref().unwrap_or("-"),
                    image.name(),
                    image.format()
                )))
            }
            _ => Ok(()),
        }
    }

    /// One mip level (every layer: a cube is written as a 2D array) of a
    /// storage image (layout `GENERAL`): what a dispatch that fills a mip
    /// chain level by level binds.
    pub fn storage_level(
        self,
        slot: impl Into<Slot<'a>>,
        image: &'a Image,
        level: u32,
    ) -> Result<Self> {
        self.level(slot.into(), image, level, DescriptorKind::StorageImage)
    }

    /// One mip level of `image` bound as `kind` (a sampled or a storage
    /// image), through a view of that level alone.
    fn level(
        mut self,
        slot: Slot<'a>,
        image: &'a Image,
        level: u32,
        kind: DescriptorKind,
    ) -> Result<Self> {
        let what = if kind == DescriptorKind::StorageImage {
            "a storage image level"
        } else {
            "an image level"
        };
        let b = self.resolve(slot, &[kind], what)?;
        self.check_format(&b, image)?;
        if level >= image.full_range().level_count {
            return Err(self.fail(format!("image '{}' has no mip level {level}", image.name())));
        }
        let range = vk::ImageSubresourceRange {
            base_mip_level: level,
            level_count: 1,
            ..image.full_range()
        };
        let view = image.range_view(range)?;
        let entry = if kind == DescriptorKind::StorageImage {
            Entry::StorageView(view)
        } else {
            Entry::View(view)
        };
        self.entries.push((b, entry));
        Ok(self)
    }

    /// One mip level of a sampled image (layout `SHADER_READ_ONLY_OPTIMAL`):
    /// what a pass that reads level k while rendering level k+1 binds.
    pub fn image_level(
        self,
        slot: impl Into<Slot<'a>>,
        image: &'a Image,
        level: u32,
    ) -> Result<Self> {
        self.level(slot.into(), image, level, DescriptorKind::SampledImage)
    }

    /// A sampler.
    pub fn sampler(mut self, slot: impl Into<Slot<'a>>, sampler: &'a Sampler) -> Result<Self> {
        let b = self.resolve(slot.into(), &[DescriptorKind::Sampler], "a sampler")?;
        self.entries.push((b, Entry::Sampler(sampler)));
        Ok(self)
    }

    /// A combined image and sampler (`sampler2D`).
    pub fn combined(
        mut self,
        slot: impl Into<Slot<'a>>,
        image: &'a Image,
        sampler: &'a Sampler,
    ) -> Result<Self> {
        let kinds = [DescriptorKind::CombinedImageSampler];
        let b = self.resolve(slot.into(), &kinds, "an image with a sampler")?;
        self.entries.push((b, Entry::Combined(image, sampler)));
        Ok(self)
    }

    /// Allocates the set and writes every resource. Every binding of the set
    /// must have been given.
    pub fn build(self) -> Result<DescriptorSet<'a>> {
        let declared = self.complete()?;
        let shared = self.ctx.shared.clone();
        let device = shared.device();
        let mut sizes: Vec<vk::DescriptorPoolSize> = Vec::new();
        for d in &declared {
            match sizes.iter_mut().find(|s| s.ty == d.kind.to_vk()) {
                Some(s) => s.descriptor_count += 1,
                None => sizes.push(vk::DescriptorPoolSize {
                    ty: d.kind.to_vk(),
                    descriptor_count: 1,
                }),
            }
        }
        let pool_info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(1)
            .pool_sizes(&sizes);
        // SAFETY: valid pool sizes on a live device.
        let pool = unsafe { device.create_descriptor_pool(&pool_info, None) }
            .vk("vkCreateDescriptorPool")?;
        let mut set = DescriptorSet {
            born: shared.born(),
            shared: shared.clone(),
            pool,
            raw: vk::DescriptorSet::null(),
            index: self.set,
            bindings: declared,
            _resources: PhantomData,
        };
        let set_layouts = [self.pipeline.set_layout(self.set)];
        let alloc = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool)
            .set_layouts(&set_layouts);
        // SAFETY: the pool was sized for exactly this layout.
        set.raw =
            unsafe { device.allocate_descriptor_sets(&alloc) }.vk("vkAllocateDescriptorSets")?[0];
        self.write(set.raw)?;
        Ok(set)
    }

    /// Checks that every binding of the set was given, allocates the set
    /// with `allocate` (given the set's layout and bindings) and writes it:
    /// what the render graph's persistent sets are made with. The set is
    /// the caller's to free.
    pub(crate) fn build_with(
        self,
        allocate: impl FnOnce(vk::DescriptorSetLayout, &[LayoutBinding]) -> Result<vk::DescriptorSet>,
    ) -> Result<vk::DescriptorSet> {
        let declared = self.complete()?;
        let raw = allocate(self.pipeline.set_layout(self.set), &declared)?;
        self.write(raw)?;
        Ok(raw)
    }

    /// The set's declared bindings, once every one of them was given.
    fn complete(&self) -> Result<Vec<LayoutBinding>> {
        let layout = self.pipeline.resources();
        let declared = layout
            .sets
            .get(self.set as usize)
            .cloned()
            .unwrap_or_default();
        if declared.is_empty() {
            return Err(self.fail("the pipeline's shaders declare nothing in this set".to_string()));
        }
        let missing: Vec<String> = declared
            .iter()
            .filter(|d| !self.entries.iter().any(|(b, _)| b.binding == d.binding))
            .map(|d| {
                format!(
                    "{} (binding {}, {})",
                    d.name.as_deref().unwrap_or("-"),
                    d.binding,
                    d.kind.name()
                )
            })
            .collect();
        if !missing.is_empty() {
            return Err(self.fail(format!("nothing was given for {}", missing.join(", "))));
        }
        Ok(declared)
    }
}

/// A written descriptor set; it borrows the resources written into it, so
/// they outlive every use. Destroyed (with its pool) when dropped.
pub struct DescriptorSet<'a> {
    shared: Arc<Shared>,
    /// The frame serial when it was made (see `context::frames`).
    born: u64,
    pool: vk::DescriptorPool,
    raw: vk::DescriptorSet,
    index: u32,
    bindings: Vec<LayoutBinding>,
    _resources: PhantomData<&'a ()>,
}

impl std::fmt::Debug for DescriptorSet<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DescriptorSet")
            .field("set", &self.index)
            .field("bindings", &self.bindings)
            .finish()
    }
}

/// A descriptor set that can be bound: a [`DescriptorSet`], or a
/// [`FrameSet`] the render graph keeps until its frame completes.
pub trait BindableSet {
    /// The set number it fills.
    fn index(&self) -> u32;
    /// The bindings it was written for.
    fn bindings(&self) -> &[LayoutBinding];
    #[doc(hidden)]
    fn raw(&self) -> vk::DescriptorSet;
}

impl BindableSet for DescriptorSet<'_> {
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

/// A descriptor set handed to the render graph with
/// [`PassContext::retain`](crate::graph::PassContext::retain): the graph
/// frees it once its frame has finished on the device.
#[derive(Debug, Clone)]
pub struct FrameSet {
    raw: vk::DescriptorSet,
    index: u32,
    bindings: Vec<LayoutBinding>,
}

impl FrameSet {
    /// A set the render graph keeps (its persistent cache's).
    pub(crate) fn new(raw: vk::DescriptorSet, index: u32, bindings: Vec<LayoutBinding>) -> Self {
        FrameSet {
            raw,
            index,
            bindings,
        }
    }
}

impl BindableSet for FrameSet {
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

impl DescriptorSet<'_> {
    /// Splits off the pool (to be destroyed later by its new owner) and a
    /// handle to bind the set with.
    pub(crate) fn detach(mut self) -> (vk::DescriptorPool, FrameSet) {
        let pool = std::mem::replace(&mut self.pool, vk::DescriptorPool::null());
        let set = FrameSet {
            raw: self.raw,
            index: self.index,
            bindings: std::mem::take(&mut self.bindings),
        };
        (pool, set)
    }

    /// The set number it fills.
    pub fn index(&self) -> u32 {
        self.index
    }

    /// The bindings it was written for.
    pub fn bindings(&self) -> &[LayoutBinding] {
        &self.bindings
    }
}

impl Drop for DescriptorSet<'_> {
    fn drop(&mut self) {
        // Frames submitted since it was made may still use it.
        self.shared.wait_frames_since(self.born);
        // SAFETY: one-shot submissions complete before `submit` returns, the
        // frames that could use it were waited for above; destroying
        // the pool frees the set.
        unsafe {
            self.shared
                .device()
                .destroy_descriptor_pool(self.pool, None)
        };
    }
}
