//! The geometry an acceleration-structure build describes: triangles by
//! their device addresses, or a top level's instances at one, shared by
//! the builds done at once, recorded in passes, sized and compacted.

use ash::vk;

/// Triangles' device addresses, for a build or a sizing.
pub(crate) struct TriangleAddresses {
    pub vertices: u64,
    pub stride: u32,
    pub max_vertex: u32,
    pub indices: u64,
}

/// The geometry of triangles at `at`.
pub(crate) fn triangle_geometry(
    at: &TriangleAddresses,
    opaque: bool,
) -> vk::AccelerationStructureGeometryKHR<'static> {
    let data = vk::AccelerationStructureGeometryTrianglesDataKHR::default()
        .vertex_format(vk::Format::R32G32B32_SFLOAT)
        .vertex_data(vk::DeviceOrHostAddressConstKHR {
            device_address: at.vertices,
        })
        .vertex_stride(u64::from(at.stride))
        .max_vertex(at.max_vertex)
        .index_type(vk::IndexType::UINT32)
        .index_data(vk::DeviceOrHostAddressConstKHR {
            device_address: at.indices,
        });
    vk::AccelerationStructureGeometryKHR::default()
        .geometry_type(vk::GeometryTypeKHR::TRIANGLES)
        .geometry(vk::AccelerationStructureGeometryDataKHR { triangles: data })
        .flags(if opaque {
            vk::GeometryFlagsKHR::OPAQUE
        } else {
            vk::GeometryFlagsKHR::empty()
        })
}

/// The geometry of a top level whose instances are at `address`.
pub(crate) fn instances_at(address: u64) -> vk::AccelerationStructureGeometryKHR<'static> {
    vk::AccelerationStructureGeometryKHR::default()
        .geometry_type(vk::GeometryTypeKHR::INSTANCES)
        .geometry(vk::AccelerationStructureGeometryDataKHR {
            instances: vk::AccelerationStructureGeometryInstancesDataKHR::default().data(
                vk::DeviceOrHostAddressConstKHR {
                    device_address: address,
                },
            ),
        })
}
