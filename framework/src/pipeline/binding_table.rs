//! The shader binding table of a ray-tracing pipeline: its group handles
//! laid out in four regions (ray generation, miss, hit, callable) with the
//! device's handle and base alignments, in a buffer traces read by address.

use ash::vk;

use crate::context::Context;
use crate::error::{Result, VkContext};
use crate::memory::{Buffer, BufferDesc, MemoryLocation};

/// The device's ray-tracing pipeline properties the framework lays tables
/// out and checks traces by (`VkPhysicalDeviceRayTracingPipelinePropertiesKHR`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RayTracingProperties {
    /// `shaderGroupHandleSize`: bytes of one group's handle.
    pub handle_size: u32,
    /// `shaderGroupHandleAlignment`: a record's stride is a multiple of it.
    pub handle_alignment: u32,
    /// `shaderGroupBaseAlignment`: each region starts at a multiple of it.
    pub base_alignment: u32,
    /// `maxRayRecursionDepth`.
    pub max_recursion_depth: u32,
    /// `maxRayDispatchInvocationCount`: the most rays one trace launches.
    pub max_dispatch_invocations: u32,
    /// `maxShaderGroupStride`.
    pub max_stride: u32,
}

impl RayTracingProperties {
    /// What `ctx`'s device reports (zeros when it has no ray-tracing
    /// pipelines).
    pub fn of(ctx: &Context) -> Self {
        let shared = &ctx.shared;
        let mut rt = vk::PhysicalDeviceRayTracingPipelinePropertiesKHR::default();
        let mut props = vk::PhysicalDeviceProperties2::default().push_next(&mut rt);
        // SAFETY: the physical device is this context's; the chain is valid
        // (an extension's properties struct is ignored by a device without
        // it: its fields stay zero).
        unsafe {
            shared
                .instance
                .instance
                .get_physical_device_properties2(shared.physical, &mut props)
        };
        RayTracingProperties {
            handle_size: rt.shader_group_handle_size,
            handle_alignment: rt.shader_group_handle_alignment,
            base_alignment: rt.shader_group_base_alignment,
            max_recursion_depth: rt.max_ray_recursion_depth,
            max_dispatch_invocations: rt.max_ray_dispatch_invocation_count,
            max_stride: rt.max_shader_group_stride,
        }
    }
}

/// One region of a table: where its first record starts (bytes from the
/// table's start), the bytes between records, the bytes it spans and how
/// many records it holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TableRegion {
    /// Offset of the first record from the table's start.
    pub offset: u64,
    /// Bytes from one record to the next.
    pub stride: u64,
    /// Bytes the region spans (0: no records).
    pub size: u64,
    /// Records: shader groups.
    pub count: u32,
}

/// Where a table's records lie: plain data, compared whole in tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TableLayout {
    /// Bytes of one handle.
    pub handle_size: u32,
    /// The ray-generation record (its stride equals its size, as Vulkan
    /// asks).
    pub ray_generation: TableRegion,
    /// The miss records, by miss index.
    pub miss: TableRegion,
    /// The hit-group records, by hit-group index.
    pub hit: TableRegion,
    /// The callable records, by callable index.
    pub callable: TableRegion,
}

impl TableLayout {
    /// The layout of `counts` groups (ray generation, miss, hit, callable)
    /// under `p`'s alignments.
    pub fn new(counts: [usize; 4], p: &RayTracingProperties) -> Self {
        let align = |n: u64, a: u32| n.div_ceil(u64::from(a.max(1))) * u64::from(a.max(1));
        let stride = align(u64::from(p.handle_size), p.handle_alignment);
        let mut offset = 0;
        let mut region = |count: usize, own_stride: Option<u64>| {
            let count = count as u32;
            let stride = own_stride.unwrap_or(stride);
            let size = align(u64::from(count) * stride, p.base_alignment);
            let r = TableRegion {
                offset,
                stride: if count == 0 { 0 } else { stride },
                size,
                count,
            };
            offset += size;
            r
        };
        let ray_generation = region(counts[0], Some(align(stride, p.base_alignment)));
        TableLayout {
            handle_size: p.handle_size,
            ray_generation,
            miss: region(counts[1], None),
            hit: region(counts[2], None),
            callable: region(counts[3], None),
        }
    }

    /// The bytes all regions span.
    pub fn size(&self) -> u64 {
        self.callable.offset + self.callable.size
    }

    fn regions(&self) -> [TableRegion; 4] {
        [self.ray_generation, self.miss, self.hit, self.callable]
    }
}

/// A pipeline's shader binding table: the handles of its groups in a
/// host-visible buffer, each region at the device's base alignment.
pub struct ShaderBindingTable {
    buffer: Option<Buffer>,
    layout: TableLayout,
    /// Device address of the table's start (aligned).
    address: u64,
    /// The handles as the device gave them, group after group.
    handles: Vec<u8>,
}

impl ShaderBindingTable {
    pub(crate) fn empty() -> Self {
        ShaderBindingTable {
            buffer: None,
            layout: TableLayout::default(),
            address: 0,
            handles: Vec::new(),
        }
    }

    /// Queries the handles of `pipeline`'s groups (`counts` of each kind, in
    /// that order) and writes them into a new table.
    pub(crate) fn new(
        ctx: &Context,
        loader: &ash::khr::ray_tracing_pipeline::Device,
        name: &str,
        pipeline: vk::Pipeline,
        counts: [usize; 4],
        properties: &RayTracingProperties,
    ) -> Result<Self> {
        let layout = TableLayout::new(counts, properties);
        let groups: usize = counts.iter().sum();
        let handle = properties.handle_size as usize;
        // SAFETY: the pipeline was made on this device with `groups` groups;
        // the data size is groups × handle size, as the call asks.
        let handles = unsafe {
            loader.get_ray_tracing_shader_group_handles(pipeline, 0, groups as u32, groups * handle)
        }
        .vk("vkGetRayTracingShaderGroupHandlesKHR")?;
        let base = u64::from(properties.base_alignment.max(1));
        let buffer = Buffer::new(
            ctx,
            &BufferDesc {
                name: &format!("{name} shader binding table"),
                size: layout.size().max(1) + base,
                usage: vk::BufferUsageFlags::SHADER_BINDING_TABLE_KHR
                    | vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS,
                location: MemoryLocation::CpuToGpu,
            },
        )?;
        let start = buffer.device_address();
        let address = start.div_ceil(base) * base;
        let pad = address - start;
        let mut bytes = vec![0u8; (pad + layout.size()) as usize];
        let mut group = 0;
        for region in layout.regions() {
            for k in 0..region.count as u64 {
                let at = (pad + region.offset + k * region.stride) as usize;
                bytes[at..at + handle].copy_from_slice(&handles[group * handle..][..handle]);
                group += 1;
            }
        }
        buffer.update(0, &bytes)?;
        Ok(ShaderBindingTable {
            buffer: Some(buffer),
            layout,
            address,
            handles,
        })
    }

    /// Where its records lie.
    pub fn layout(&self) -> TableLayout {
        self.layout
    }

    /// The group handles as the device gave them (ray generation, misses,
    /// hit groups, callables; `handle_size` bytes each).
    pub fn handles(&self) -> &[u8] {
        &self.handles
    }

    /// The table's bytes as the device reads them, from its aligned start.
    pub fn bytes(&self) -> Result<Vec<u8>> {
        let Some(buffer) = &self.buffer else {
            return Ok(Vec::new());
        };
        let pad = (self.address - buffer.device_address()) as usize;
        let mut all = buffer.read()?;
        all.drain(..pad);
        all.truncate(self.layout.size() as usize);
        Ok(all)
    }

    /// The four regions as `vkCmdTraceRaysKHR` takes them.
    pub(crate) fn regions(&self) -> [vk::StridedDeviceAddressRegionKHR; 4] {
        self.layout.regions().map(|r| {
            if r.count == 0 {
                vk::StridedDeviceAddressRegionKHR::default()
            } else {
                vk::StridedDeviceAddressRegionKHR {
                    device_address: self.address + r.offset,
                    stride: r.stride,
                    size: r.size,
                }
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regions_start_at_the_base_alignment_and_records_at_the_handle_alignment() {
        // NVIDIA's values: 32-byte handles, 32-byte handle and 64-byte
        // base alignment.
        let p = RayTracingProperties {
            handle_size: 32,
            handle_alignment: 32,
            base_alignment: 64,
            max_recursion_depth: 31,
            max_dispatch_invocations: 1 << 30,
            max_stride: 4096,
        };
        let r = |offset, stride, size, count| TableRegion {
            offset,
            stride,
            size,
            count,
        };
        assert_eq!(
            TableLayout::new([1, 2, 3, 0], &p),
            TableLayout {
                handle_size: 32,
                ray_generation: r(0, 64, 64, 1),
                miss: r(64, 32, 64, 2),
                hit: r(128, 32, 128, 3),
                callable: r(256, 0, 0, 0),
            }
        );
        // A handle smaller than its alignment still takes a whole stride.
        let odd = RayTracingProperties {
            handle_size: 20,
            handle_alignment: 8,
            base_alignment: 16,
            ..p
        };
        let l = TableLayout::new([1, 1, 1, 1], &odd);
        assert_eq!(l.ray_generation, r(0, 32, 32, 1));
        assert_eq!(l.miss, r(32, 24, 32, 1));
        assert_eq!(l.callable, r(96, 24, 32, 1));
        assert_eq!(l.size(), 128);
    }
}
