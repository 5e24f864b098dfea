//! A pipeline layout and its descriptor set layouts, made from a merged
//! resource layout and destroyed together, and a pipeline's destruction
//! once its frames are done: what graphics, compute and ray-tracing
//! pipelines share.

use std::sync::Arc;

use ash::vk;

use super::layout::ResourceLayout;
use crate::context::Shared;
use crate::error::{Error, Result};

/// Destroys pipeline `raw` (made at frame serial `born`) after the frames
/// submitted since, which may still use it.
pub(crate) fn destroy_pipeline(shared: &Shared, born: u64, raw: vk::Pipeline) {
    shared.wait_frames_since(born);
    if raw != vk::Pipeline::null() {
        // SAFETY: one-shot submissions complete before `submit` returns and
        // the frames that could use it were waited for above, so no command
        // buffer in flight uses the pipeline (its layouts go with its
        // `LayoutObjects`, after it).
        unsafe { shared.device().destroy_pipeline(raw, None) };
    }
}

/// `LayoutSource` for a pipeline type with `resources`, `objects` and
/// `name` fields.
macro_rules! layout_source {
    ($pipeline:ty) => {
        impl $crate::pipeline::LayoutSource for $pipeline {
            fn resources(&self) -> &$crate::pipeline::ResourceLayout {
                &self.resources
            }
            fn set_layout(&self, set: u32) -> ash::vk::DescriptorSetLayout {
                self.objects.set_layout(set)
            }
            fn pipeline_name(&self) -> &str {
                &self.name
            }
            fn raw_layout(&self) -> ash::vk::PipelineLayout {
                self.objects.layout
            }
        }
    };
}
pub(crate) use layout_source;

/// The Vulkan layout objects of one pipeline.
pub(crate) struct LayoutObjects {
    shared: Arc<Shared>,
    pub layout: vk::PipelineLayout,
    pub set_layouts: Vec<vk::DescriptorSetLayout>,
}

impl LayoutObjects {
    /// One descriptor set layout per set (gaps are empty sets) and the
    /// pipeline layout with the push-constant range. On error, whatever was
    /// made is destroyed (by Drop).
    pub fn new(shared: &Arc<Shared>, resources: &ResourceLayout) -> Result<Self> {
        let mut objects = LayoutObjects {
            shared: shared.clone(),
            layout: vk::PipelineLayout::null(),
            set_layouts: Vec::new(),
        };
        let device = shared.device();
        for set in &resources.sets {
            let bindings: Vec<_> = set
                .iter()
                .map(|b| {
                    vk::DescriptorSetLayoutBinding::default()
                        .binding(b.binding)
                        .descriptor_type(b.kind.to_vk())
                        .descriptor_count(if b.count == 0 {
                            super::layout::HEAP_CAPACITY
                        } else {
                            b.count
                        })
                        .stage_flags(b.stages)
                })
                .collect();
            // A set with a runtime-sized array is a bindless heap's: its
            // arrays are partially bound and written after binding (while
            // frames in flight read other elements).
            let bindless = set.iter().any(|b| b.count == 0);
            let flags: Vec<_> = set
                .iter()
                .map(|b| {
                    if b.count == 0 {
                        super::layout::HEAP_BINDING_FLAGS
                    } else {
                        vk::DescriptorBindingFlags::empty()
                    }
                })
                .collect();
            let mut binding_flags =
                vk::DescriptorSetLayoutBindingFlagsCreateInfo::default().binding_flags(&flags);
            let mut info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
            if bindless {
                info = info
                    .flags(vk::DescriptorSetLayoutCreateFlags::UPDATE_AFTER_BIND_POOL)
                    .push_next(&mut binding_flags);
            }
            // SAFETY: valid bindings on a live device.
            let set_layout =
                unsafe { device.create_descriptor_set_layout(&info, None) }.map_err(|result| {
                    Error::Vulkan {
                        call: "vkCreateDescriptorSetLayout",
                        result,
                    }
                })?;
            objects.set_layouts.push(set_layout);
        }
        let ranges: Vec<_> = resources
            .push_constants
            .iter()
            .map(|&(offset, size, stages)| vk::PushConstantRange {
                stage_flags: stages,
                offset,
                size,
            })
            .collect();
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&objects.set_layouts)
            .push_constant_ranges(&ranges);
        // SAFETY: the set layouts are live objects of this device.
        objects.layout =
            unsafe { device.create_pipeline_layout(&info, None) }.map_err(|result| {
                Error::Vulkan {
                    call: "vkCreatePipelineLayout",
                    result,
                }
            })?;
        Ok(objects)
    }

    /// The layout of set `set` (null past the last).
    pub fn set_layout(&self, set: u32) -> vk::DescriptorSetLayout {
        self.set_layouts
            .get(set as usize)
            .copied()
            .unwrap_or(vk::DescriptorSetLayout::null())
    }
}

impl Drop for LayoutObjects {
    fn drop(&mut self) {
        let device = self.shared.device();
        // SAFETY: the pipelines made with these layouts are gone or are being
        // dropped, and no command buffer in flight uses them.
        unsafe {
            if self.layout != vk::PipelineLayout::null() {
                device.destroy_pipeline_layout(self.layout, None);
            }
            for &s in &self.set_layouts {
                device.destroy_descriptor_set_layout(s, None);
            }
        }
    }
}
