//! Physical transients: usage derived from the declared uses, the device's
//! memory requirements, and images and buffers bound into the plan's
//! aliasing blocks.

use std::sync::Arc;

use ash::vk;

use crate::context::Context;
use crate::error::{GraphError, Result};
use crate::graph::compile::memory::MemoryNeed;
use crate::graph::compile::plan::Plan;
use crate::graph::declare::desc::{GraphDesc, Origin, Output, ResourceId, ResourceKind};
use crate::memory::{Buffer, BufferDesc, Image, ImageDesc, MemoryBlock, MemoryLocation};

/// Transients of one shape, in one frame slot.
pub(crate) struct Transients {
    pub(crate) shape: u64,
    pub(crate) _blocks: Vec<Arc<MemoryBlock>>,
    pub(crate) resources: Vec<Option<Owned>>,
}

pub(crate) enum Owned {
    Image(Image),
    Buffer(Buffer),
}

/// Usage flags of a resource: every use's, plus readback's copy source.
pub(crate) fn image_usage(desc: &GraphDesc, r: ResourceId) -> vk::ImageUsageFlags {
    let mut usage = vk::ImageUsageFlags::empty();
    for p in &desc.passes {
        for u in p.uses.iter().filter(|u| u.resource == r) {
            usage |= u.access.image_usage();
        }
    }
    if desc.resources[r].output == Some(Output::Readback) {
        usage |= vk::ImageUsageFlags::TRANSFER_SRC;
    }
    usage
}

fn buffer_usage(desc: &GraphDesc, r: ResourceId) -> vk::BufferUsageFlags {
    let mut usage = vk::BufferUsageFlags::empty();
    for p in &desc.passes {
        for u in p.uses.iter().filter(|u| u.resource == r) {
            usage |= u.access.buffer_usage();
        }
    }
    if desc.resources[r].output == Some(Output::Readback) {
        usage |= vk::BufferUsageFlags::TRANSFER_SRC;
    }
    usage
}

fn image_create_info(desc: &GraphDesc, r: ResourceId) -> Option<vk::ImageCreateInfo<'static>> {
    let ResourceKind::Image(info) = desc.resources[r].kind else {
        return None;
    };
    Some(
        vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(info.format)
            .extent(vk::Extent3D {
                width: info.width,
                height: info.height,
                depth: 1,
            })
            .mip_levels(info.mip_levels)
            .array_layers(info.layers)
            .samples(crate::graph::declare::desc::sample_flag(info.samples))
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(image_usage(desc, r))
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED),
    )
}

/// The device's memory requirements of a transient, without creating it.
pub(crate) fn requirements(device: &ash::Device, desc: &GraphDesc, r: ResourceId) -> MemoryNeed {
    let mut req = vk::MemoryRequirements2::default();
    match image_create_info(desc, r) {
        Some(info) => {
            let query = vk::DeviceImageMemoryRequirements::default().create_info(&info);
            // SAFETY: a valid create info; Vulkan 1.3 core.
            unsafe { device.get_device_image_memory_requirements(&query, &mut req) };
        }
        None => {
            let size = match desc.resources[r].kind {
                ResourceKind::Buffer(size) => size,
                ResourceKind::Image(_) => 0,
            };
            let info = vk::BufferCreateInfo::default()
                .size(size.max(1))
                .usage(buffer_usage(desc, r))
                .sharing_mode(vk::SharingMode::EXCLUSIVE);
            let query = vk::DeviceBufferMemoryRequirements::default().create_info(&info);
            // SAFETY: a valid create info; Vulkan 1.3 core.
            unsafe { device.get_device_buffer_memory_requirements(&query, &mut req) };
        }
    }
    let m = req.memory_requirements;
    MemoryNeed {
        size: m.size,
        alignment: m.alignment,
        type_bits: m.memory_type_bits,
        linear: matches!(desc.resources[r].kind, ResourceKind::Buffer(_)),
    }
}

/// Refuses a multisampled transient of more samples than the device
/// renders its kind of attachment with (before any image is created, which
/// the validation layer would flag and a driver may refuse).
pub(crate) fn check_samples(limits: &vk::PhysicalDeviceLimits, desc: &GraphDesc) -> Result<()> {
    for res in &desc.resources {
        let (ResourceKind::Image(info), Origin::Transient) = (res.kind, res.origin) else {
            continue;
        };
        if info.samples <= 1 {
            continue;
        }
        let depth = crate::memory::aspect_of(info.format)
            .intersects(vk::ImageAspectFlags::DEPTH | vk::ImageAspectFlags::STENCIL);
        let (counts, kind) = if depth {
            (limits.framebuffer_depth_sample_counts, "depth attachments")
        } else {
            (limits.framebuffer_color_sample_counts, "colour attachments")
        };
        if !counts.contains(crate::graph::declare::desc::sample_flag(info.samples)) {
            return Err(GraphError::UnsupportedSamples {
                image: res.name.clone(),
                samples: info.samples,
                kind: kind.to_string(),
                supported: (0..7)
                    .map(|k| 1u32 << k)
                    .filter(|&n| counts.contains(crate::graph::declare::desc::sample_flag(n)))
                    .collect(),
            }
            .into());
        }
    }
    Ok(())
}

/// Memory blocks for every aliasing group and the transients bound into
/// them.
pub(crate) fn allocate(
    ctx: &Context,
    desc: &GraphDesc,
    plan: &Plan,
    shape: u64,
) -> Result<Transients> {
    let mut blocks = Vec::new();
    for (g, &(type_bits, _, size)) in plan.memory.groups.iter().enumerate() {
        let alignment = desc
            .resources
            .iter()
            .enumerate()
            .filter(|(r, _)| plan.placements[*r].is_some_and(|p| p.group == g))
            .map(|(r, _)| requirements(ctx.shared.device(), desc, r).alignment)
            .max()
            .unwrap_or(256);
        blocks.push(MemoryBlock::new(
            ctx,
            &format!("graph transients, group {g}"),
            size,
            alignment,
            type_bits,
        )?);
    }
    let mut resources = Vec::with_capacity(desc.resources.len());
    for (r, res) in desc.resources.iter().enumerate() {
        let owned = match (res.origin, plan.placements[r]) {
            (Origin::Transient, Some(place)) => {
                let block = &blocks[place.group];
                Some(match res.kind {
                    ResourceKind::Image(info) => Owned::Image(Image::new_in_block(
                        ctx,
                        &ImageDesc {
                            name: &res.name,
                            format: info.format,
                            width: info.width,
                            height: info.height,
                            mip_levels: info.mip_levels,
                            array_layers: info.layers,
                            usage: image_usage(desc, r),
                            cube: false,
                            samples: crate::graph::declare::desc::sample_flag(info.samples),
                        },
                        block,
                        place.offset,
                    )?),
                    ResourceKind::Buffer(size) => Owned::Buffer(Buffer::new_in_block(
                        ctx,
                        &BufferDesc {
                            name: &res.name,
                            size,
                            usage: buffer_usage(desc, r),
                            location: MemoryLocation::GpuOnly,
                        },
                        block,
                        place.offset,
                    )?),
                })
            }
            _ => None,
        };
        resources.push(owned);
    }
    Ok(Transients {
        shape,
        _blocks: blocks,
        resources,
    })
}
