//! The pipeline layout derived from reflection: descriptor bindings and
//! push-constant ranges merged over every stage, as plain data.

use ash::vk;

use crate::error::{InterfaceError, Result};
use crate::reflect::{DescriptorKind, Reflection};
use crate::shader::Stage;

/// Elements of each runtime-sized array of a heap (the Vulkan minimum of
/// the update-after-bind limits of a device with descriptor indexing is
/// 500,000; this keeps the pool small).
pub const HEAP_CAPACITY: u32 = 4096;

/// The flags of a heap's runtime-sized arrays.
pub(crate) const HEAP_BINDING_FLAGS: vk::DescriptorBindingFlags =
    vk::DescriptorBindingFlags::from_raw(
        vk::DescriptorBindingFlags::PARTIALLY_BOUND.as_raw()
            | vk::DescriptorBindingFlags::UPDATE_AFTER_BIND.as_raw()
            | vk::DescriptorBindingFlags::UPDATE_UNUSED_WHILE_PENDING.as_raw(),
    );

/// One binding of a descriptor set, merged over stages.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LayoutBinding {
    /// `layout(binding = N)`.
    pub binding: u32,
    /// The descriptor type.
    pub kind: DescriptorKind,
    /// Array count.
    pub count: u32,
    /// Every stage that declares it.
    pub stages: vk::ShaderStageFlags,
    /// The name stages know it by (variable or block name).
    pub name: Option<String>,
    /// Block size in bytes, for buffers.
    pub block_size: Option<u32>,
    /// A storage image's declared format, if a stage declares one.
    pub format: Option<vk::Format>,
}

/// A push-constant range: offset, size and the stages that see it.
pub type PushRange = (u32, u32, vk::ShaderStageFlags);

/// The merged layout: sets 0..N (gaps are empty sets) and one push-constant
/// range covering every stage's block.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ResourceLayout {
    /// `sets[s]` lists set s's bindings by binding number.
    pub sets: Vec<Vec<LayoutBinding>>,
    /// Offset, size and stages of the push constants, if any stage has them.
    pub push_constants: Option<PushRange>,
}

impl ResourceLayout {
    /// The stages that see the push constants, when `len` bytes are all of
    /// the block (pushed at offset 0, a whole number of words); otherwise
    /// an error naming `what` (the draw or dispatch) and `pipeline`: a
    /// shorter push would leave the rest of the block undefined, a longer
    /// one does not fit.
    pub(crate) fn whole_push(
        &self,
        len: usize,
        what: impl FnOnce() -> String,
        pipeline: &str,
    ) -> Result<vk::ShaderStageFlags> {
        let fits = self
            .push_constants
            .filter(|&(lo, size, _)| lo == 0 && len == size as usize && len.is_multiple_of(4));
        if let Some((_, _, stages)) = fits {
            return Ok(stages);
        }
        Err(crate::error::Error::InvalidInput {
            what: format!("{len} bytes of push constants for {}", what()),
            why: match self.push_constants {
                Some((lo, size, _)) => format!(
                    "pipeline '{pipeline}' declares the push-constant range {lo}..{}: give all \
                     {size} bytes of the block (they are pushed at offset 0; fewer would leave \
                     the rest undefined)",
                    lo + size
                ),
                None => format!("pipeline '{pipeline}' declares no push constants"),
            },
        })
    }

    /// Merges the resources of every stage. A binding declared with
    /// different types (or counts) in two stages is an error naming both.
    pub fn merge(pipeline: &str, stages: &[&Reflection]) -> Result<Self> {
        let mut layout = ResourceLayout::default();
        // Which stage (and module) first declared each (set, binding).
        let mut first: Vec<((u32, u32), Stage, String)> = Vec::new();
        for r in stages {
            for d in &r.descriptors {
                let set = d.set as usize;
                if layout.sets.len() <= set {
                    layout.sets.resize(set + 1, Vec::new());
                }
                let bindings = &mut layout.sets[set];
                match bindings.iter_mut().find(|b| b.binding == d.binding) {
                    Some(b) => {
                        let (_, other_stage, other_module) = first
                            .iter()
                            .find(|(k, _, _)| *k == (d.set, d.binding))
                            .cloned()
                            .unwrap_or(((0, 0), r.stage, String::new()));
                        if b.kind != d.kind || b.count != d.count {
                            return Err(InterfaceError::BindingConflict {
                                pipeline: pipeline.to_string(),
                                set: d.set,
                                binding: d.binding,
                                first: format!("{} [{}]", b.kind.name(), b.count),
                                first_stage: other_stage,
                                first_shader: other_module,
                                second: format!("{} [{}]", d.kind.name(), d.count),
                                second_stage: r.stage,
                                second_shader: r.module.clone(),
                            }
                            .into());
                        }
                        b.stages |= r.stage.to_vk();
                        if b.name.is_none() {
                            b.name = d.name.clone();
                        }
                        b.block_size = b.block_size.max(d.block_size);
                        b.format = b.format.or(d.format);
                    }
                    None => {
                        first.push(((d.set, d.binding), r.stage, r.module.clone()));
                        bindings.push(LayoutBinding {
                            binding: d.binding,
                            kind: d.kind,
                            count: d.count,
                            stages: r.stage.to_vk(),
                            name: d.name.clone(),
                            block_size: d.block_size,
                            format: d.format,
                        });
                    }
                }
            }
            for pc in &r.push_constants {
                let (lo, hi, stages) =
                    layout
                        .push_constants
                        .unwrap_or((u32::MAX, 0, vk::ShaderStageFlags::empty()));
                let lo = lo.min(pc.offset);
                let hi = hi.max(pc.offset + pc.size);
                layout.push_constants = Some((lo, hi, stages | r.stage.to_vk()));
            }
        }
        if let Some((lo, hi, stages)) = layout.push_constants {
            // Vulkan wants 4-byte multiples: round the range outwards.
            let lo = lo / 4 * 4;
            let hi = hi.div_ceil(4) * 4;
            layout.push_constants = Some((lo, hi - lo, stages));
        }
        for set in &mut layout.sets {
            set.sort_by_key(|b| b.binding);
        }
        Ok(layout)
    }

    /// Turns the uniform blocks named in `names` into dynamic uniform
    /// buffers. A name that is not a uniform block is an error.
    pub(crate) fn make_dynamic(&mut self, pipeline: &str, names: &[String]) -> Result<()> {
        for name in names {
            let found = self
                .sets
                .iter_mut()
                .flatten()
                .find(|b| b.name.as_deref() == Some(name.as_str()));
            match found {
                Some(b) if b.kind == DescriptorKind::UniformBuffer && b.count == 1 => {
                    b.kind = DescriptorKind::UniformBufferDynamic
                }
                Some(b) if b.kind == DescriptorKind::UniformBufferDynamic => {}
                other => {
                    return Err(InterfaceError::NotDynamic {
                        pipeline: pipeline.to_string(),
                        name: name.clone(),
                        found: other.map(|b| b.kind.name()),
                    }
                    .into())
                }
            }
        }
        Ok(())
    }

    /// The set and binding of the resource named `name`.
    pub fn find(&self, name: &str) -> Option<(u32, &LayoutBinding)> {
        self.sets.iter().enumerate().find_map(|(s, bindings)| {
            bindings
                .iter()
                .find(|b| b.name.as_deref() == Some(name))
                .map(|b| (s as u32, b))
        })
    }
}
