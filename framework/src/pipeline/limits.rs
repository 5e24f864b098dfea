//! A pipeline layout against the device's per-stage descriptor limits:
//! a layout past one is refused with the stage, the kind and both counts,
//! before Vulkan is asked for it (which the validation layer would flag and
//! a driver may refuse without saying why).

use ash::vk;

use super::layout::ResourceLayout;
use crate::error::{InterfaceError, Result};
use crate::reflect::DescriptorKind;

/// The stages a limit is counted in.
const STAGES: [(vk::ShaderStageFlags, &str); 6] = [
    (vk::ShaderStageFlags::VERTEX, "vertex"),
    (vk::ShaderStageFlags::FRAGMENT, "fragment"),
    (vk::ShaderStageFlags::COMPUTE, "compute"),
    (vk::ShaderStageFlags::GEOMETRY, "geometry"),
    (
        vk::ShaderStageFlags::TESSELLATION_CONTROL,
        "tessellation control",
    ),
    (
        vk::ShaderStageFlags::TESSELLATION_EVALUATION,
        "tessellation evaluation",
    ),
];

/// The per-stage limit kinds a descriptor kind counts toward.
fn counted(kind: DescriptorKind) -> &'static [usize] {
    use DescriptorKind as K;
    match kind {
        K::UniformBuffer | K::UniformBufferDynamic => &[0],
        K::StorageBuffer => &[1],
        K::SampledImage | K::UniformTexelBuffer => &[2],
        K::CombinedImageSampler => &[2, 3],
        K::Sampler => &[3],
        K::StorageImage | K::StorageTexelBuffer => &[4],
        _ => &[],
    }
}

/// Refuses `layout` (of pipeline `pipeline`) when a stage declares more of
/// a kind of descriptor than `limits` allow, or more sets than can be
/// bound.
pub(crate) fn check(
    pipeline: &str,
    layout: &ResourceLayout,
    limits: &vk::PhysicalDeviceLimits,
) -> Result<()> {
    let caps = [
        (
            "uniform buffers",
            limits.max_per_stage_descriptor_uniform_buffers,
        ),
        (
            "storage buffers",
            limits.max_per_stage_descriptor_storage_buffers,
        ),
        (
            "sampled images",
            limits.max_per_stage_descriptor_sampled_images,
        ),
        ("samplers", limits.max_per_stage_descriptor_samplers),
        (
            "storage images",
            limits.max_per_stage_descriptor_storage_images,
        ),
    ];
    let too_many =
        |stage: &str, kind: &str, count: u32, limit: u32| InterfaceError::TooManyDescriptors {
            pipeline: pipeline.to_string(),
            stage: stage.to_string(),
            kind: kind.to_string(),
            count,
            limit,
        };
    if layout.sets.len() as u32 > limits.max_bound_descriptor_sets {
        return Err(too_many(
            "every",
            "descriptor sets",
            layout.sets.len() as u32,
            limits.max_bound_descriptor_sets,
        )
        .into());
    }
    for (flag, stage) in STAGES {
        let mut counts = [0u32; 5];
        for binding in layout.sets.iter().flatten() {
            if binding.stages.contains(flag) {
                for &k in counted(binding.kind) {
                    counts[k] += binding.count.max(1);
                }
            }
        }
        for (k, &(kind, limit)) in caps.iter().enumerate() {
            if counts[k] > limit {
                return Err(too_many(stage, kind, counts[k], limit).into());
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::layout::LayoutBinding;

    fn binding(binding: u32, kind: DescriptorKind) -> LayoutBinding {
        LayoutBinding {
            binding,
            kind,
            count: 1,
            stages: vk::ShaderStageFlags::FRAGMENT,
            name: None,
            block_size: None,
            format: None,
        }
    }

    #[test]
    fn a_stage_past_the_sampled_image_limit_is_named_with_both_counts() {
        let mut limits = vk::PhysicalDeviceLimits {
            max_bound_descriptor_sets: 4,
            max_per_stage_descriptor_uniform_buffers: 12,
            max_per_stage_descriptor_storage_buffers: 4,
            max_per_stage_descriptor_sampled_images: 16,
            max_per_stage_descriptor_samplers: 16,
            max_per_stage_descriptor_storage_images: 4,
            ..Default::default()
        };
        let layout = ResourceLayout {
            sets: vec![(0..20)
                .map(|b| binding(b, DescriptorKind::SampledImage))
                .collect()],
            push_constants: None,
        };
        let e = check("gltf", &layout, &limits).unwrap_err().to_string();
        assert!(
            e.contains("'gltf'")
                && e.contains("fragment")
                && e.contains("20 sampled images")
                && e.contains("16"),
            "{e}"
        );
        limits.max_per_stage_descriptor_sampled_images = 1 << 20;
        check("gltf", &layout, &limits).unwrap();
        // Combined image samplers count as both.
        let combined = ResourceLayout {
            sets: vec![(0..17)
                .map(|b| binding(b, DescriptorKind::CombinedImageSampler))
                .collect()],
            push_constants: None,
        };
        let e = check("c", &combined, &limits).unwrap_err().to_string();
        assert!(e.contains("17 samplers"), "{e}");
    }
}
