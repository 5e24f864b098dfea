//! Building acceleration structures at once (issue 31): a bottom level
//! from triangles, a top level from instances of bottom levels, each built
//! on the device in a one-shot submission that ends with the barrier every
//! later trace needs; and what every structure is made with (its sizes,
//! storage and scratch). Builds recorded in graph passes are in
//! `acceleration_record`.

use std::sync::Arc;

use ash::vk;
use glam::Mat4;

pub(crate) use crate::commands::acceleration_geometry::{
    instances_at, triangle_geometry, TriangleAddresses,
};
use crate::context::{Context, Feature};
use crate::error::{Error, Result, VkContext};
use crate::memory::{AccelerationLevel, AccelerationStructure, Buffer, BufferDesc, MemoryLocation};

/// One instance of a bottom level in a top level.
#[derive(Debug, Clone)]
pub struct AccelerationInstance {
    /// The bottom level it places.
    pub blas: Arc<AccelerationStructure>,
    /// Its transform (affine: the last row is ignored).
    pub transform: Mat4,
    /// `gl_InstanceCustomIndexEXT` / the committed instance's custom index
    /// (24 bits).
    pub custom_index: u32,
    /// The mask a ray's cull mask is ANDed with (0xff: every ray).
    pub mask: u8,
    /// The hit group its hits run in a ray-tracing pipeline: its record
    /// offset in the shader binding table's hit region, to which a trace
    /// adds its own offset (and the geometry index times its stride);
    /// 24 bits. Ray queries ignore it.
    pub hit_group: u32,
}

impl AccelerationInstance {
    /// `blas` placed by `transform`, custom index 0, seen by every ray.
    pub fn new(blas: &Arc<AccelerationStructure>, transform: Mat4) -> Self {
        AccelerationInstance {
            blas: blas.clone(),
            transform,
            custom_index: 0,
            mask: 0xff,
            hit_group: 0,
        }
    }
}

/// The most triangles, and the most instances, one build takes (2²⁴, the
/// custom index's width, bounds the instances; triangles share the bound).
pub const MAX_ACCELERATION_PRIMITIVES: usize = 1 << 24;

pub(crate) fn loader(ctx: &Context) -> Result<ash::khr::acceleration_structure::Device> {
    if !ctx.features().contains(Feature::AccelerationStructure) {
        return Err(Error::MissingFeatures {
            device: ctx.device_info().name.clone(),
            missing: Feature::AccelerationStructure.into(),
        });
    }
    let shared = &ctx.shared;
    Ok(ash::khr::acceleration_structure::Device::new(
        &shared.instance.instance,
        shared.device(),
    ))
}

/// A device-local buffer holding `bytes` that a build reads by address.
pub(crate) fn build_input(ctx: &Context, name: &str, bytes: &[u8]) -> Result<Buffer> {
    ctx.upload_buffer(
        name,
        bytes,
        vk::BufferUsageFlags::ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_KHR
            | vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS,
    )
}

impl AccelerationStructure {
    /// A bottom level of the triangles `indices` (three a triangle) make
    /// of `positions`, built now (waited for). `opaque` geometry skips any
    /// any-hit work (what shadows and occlusion want). Errors: no
    /// acceleration-structure support ([`Error::MissingFeatures`]), no
    /// triangles, an index out of range, a coordinate that is not finite.
    pub fn bottom_level(
        ctx: &Context,
        name: &str,
        positions: &[[f32; 3]],
        indices: &[u32],
        opaque: bool,
    ) -> Result<Arc<Self>> {
        // The feature first: no upload for a device that cannot build.
        loader(ctx)?;
        let what = || format!("bottom-level acceleration structure '{name}'");
        let triangles = indices.len() / 3;
        let why = triangles_problem(positions, indices);
        if let Some(why) = why {
            return Err(Error::InvalidInput { what: what(), why });
        }
        let position_bytes: Vec<u8> = positions
            .iter()
            .flatten()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let index_bytes: Vec<u8> = indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let vertices = build_input(ctx, name, &position_bytes)?;
        let index_buffer = build_input(ctx, name, &index_bytes)?;
        build_triangles(
            ctx,
            name,
            Triangles {
                vertices: vertices.device_address(),
                stride: 12,
                max_vertex: positions.len().saturating_sub(1) as u32,
                indices: index_buffer.device_address(),
                count: triangles as u32,
            },
            opaque,
        )
    }

    /// A top level of `instances`, built now (waited for); it keeps its
    /// bottom levels alive. Errors: no acceleration-structure support, no
    /// instance, a transform that is not finite, a custom index past 24
    /// bits.
    pub fn top_level(
        ctx: &Context,
        name: &str,
        instances: &[AccelerationInstance],
    ) -> Result<Arc<Self>> {
        let loader = loader(ctx)?;
        let what = || format!("top-level acceleration structure '{name}'");
        let why = instances_problem(instances);
        if let Some(why) = why {
            return Err(Error::InvalidInput { what: what(), why });
        }
        let template = instance_bytes(instances);
        let instance_buffer = build_input(ctx, name, &template)?;
        let geometry = instances_at(instance_buffer.device_address());
        build(
            ctx,
            loader,
            (name, AccelerationLevel::Top),
            geometry,
            instances.len() as u32,
            (instances.iter().map(|i| i.blas.clone()).collect(), template),
        )
    }
}

/// Triangles a build reads in place: `R32G32B32_SFLOAT` positions every
/// `stride` bytes from `vertices` and `count` triangles of u32 indices
/// from `indices` (device addresses).
pub(crate) struct Triangles {
    pub vertices: u64,
    pub stride: u32,
    pub max_vertex: u32,
    pub indices: u64,
    pub count: u32,
}

/// A bottom level of `triangles`, built now (waited for).
pub(crate) fn build_triangles(
    ctx: &Context,
    name: &str,
    triangles: Triangles,
    opaque: bool,
) -> Result<Arc<AccelerationStructure>> {
    let loader = loader(ctx)?;
    let geometry = triangle_geometry(
        &TriangleAddresses {
            vertices: triangles.vertices,
            stride: triangles.stride,
            max_vertex: triangles.max_vertex,
            indices: triangles.indices,
        },
        opaque,
    );
    build(
        ctx,
        loader,
        (name, AccelerationLevel::Bottom),
        geometry,
        triangles.count,
        (Vec::new(), Vec::new()),
    )
}

/// The instances as `VkAccelerationStructureInstanceKHR`s in a buffer a
/// build reads.
pub(crate) fn instance_buffer(
    ctx: &Context,
    name: &str,
    instances: &[AccelerationInstance],
) -> Result<Buffer> {
    build_input(ctx, name, &instance_bytes(instances))
}

/// The instances as the bytes of `VkAccelerationStructureInstanceKHR`s.
pub(crate) fn instance_bytes(instances: &[AccelerationInstance]) -> Vec<u8> {
    let raw: Vec<vk::AccelerationStructureInstanceKHR> = instances
        .iter()
        .map(|i| {
            // Row-major 3×4: the transform's first three rows.
            let m = i.transform.transpose().to_cols_array();
            let mut matrix = [0.0; 12];
            matrix.copy_from_slice(&m[..12]);
            vk::AccelerationStructureInstanceKHR {
                transform: vk::TransformMatrixKHR { matrix },
                instance_custom_index_and_mask: vk::Packed24_8::new(i.custom_index, i.mask),
                instance_shader_binding_table_record_offset_and_flags: vk::Packed24_8::new(
                    i.hit_group,
                    vk::GeometryInstanceFlagsKHR::TRIANGLE_FACING_CULL_DISABLE.as_raw() as u8,
                ),
                acceleration_structure_reference: vk::AccelerationStructureReferenceKHR {
                    device_handle: i.blas.device_address(),
                },
            }
        })
        .collect();
    // SAFETY: the instance struct is plain data (no padding: 64 bytes of
    // words and addresses), read as bytes for the upload.
    let bytes = unsafe {
        std::slice::from_raw_parts(
            raw.as_ptr().cast::<u8>(),
            std::mem::size_of_val(raw.as_slice()),
        )
    };
    bytes.to_vec()
}

/// What a structure is made of before it is built: its name and level,
/// the geometry its storage is sized for (`capacity` triangles or
/// instances), its build flags and, for a bottom level, its geometry's
/// flags and most vertices.
pub(crate) struct Shape<'g> {
    pub name: &'g str,
    pub level: AccelerationLevel,
    pub geometry: vk::AccelerationStructureGeometryKHR<'g>,
    pub capacity: u32,
    pub flags: vk::BuildAccelerationStructureFlagsKHR,
    pub max_vertices: u32,
    /// Whether recorded builds write its compacted size (a query pool).
    pub compaction_query: bool,
}

/// The Vulkan type of a level.
pub(crate) fn type_of(level: AccelerationLevel) -> vk::AccelerationStructureTypeKHR {
    match level {
        AccelerationLevel::Bottom => vk::AccelerationStructureTypeKHR::BOTTOM_LEVEL,
        AccelerationLevel::Top => vk::AccelerationStructureTypeKHR::TOP_LEVEL,
    }
}

/// Sizes the build of `shape`, allocates and creates the structure (not
/// built: its contents say so).
pub(crate) fn create_sized(
    ctx: &Context,
    loader: &ash::khr::acceleration_structure::Device,
    shape: &Shape<'_>,
) -> Result<Arc<AccelerationStructure>> {
    let geometries = [shape.geometry];
    let info = vk::AccelerationStructureBuildGeometryInfoKHR::default()
        .ty(type_of(shape.level))
        .flags(shape.flags)
        .mode(vk::BuildAccelerationStructureModeKHR::BUILD)
        .geometries(&geometries);
    let mut sizes = vk::AccelerationStructureBuildSizesInfoKHR::default();
    // SAFETY: the build info describes valid geometry on a device with
    // acceleration structures; `sizes` is written.
    unsafe {
        loader.get_acceleration_structure_build_sizes(
            vk::AccelerationStructureBuildTypeKHR::DEVICE,
            &info,
            &[shape.capacity],
            &mut sizes,
        )
    };
    create_with_sizes(ctx, loader, shape, &sizes)
}

/// Allocates and creates a structure of `shape` with the sizes given (a
/// build's, or a compacted copy's), not built.
pub(crate) fn create_with_sizes(
    ctx: &Context,
    loader: &ash::khr::acceleration_structure::Device,
    shape: &Shape<'_>,
    sizes: &vk::AccelerationStructureBuildSizesInfoKHR<'_>,
) -> Result<Arc<AccelerationStructure>> {
    let ty = type_of(shape.level);
    let (raw, storage, address) = create(
        ctx,
        loader,
        shape.name,
        ty,
        sizes.acceleration_structure_size,
    )?;
    let refit = shape.level == AccelerationLevel::Top
        && shape
            .flags
            .contains(vk::BuildAccelerationStructureFlagsKHR::ALLOW_UPDATE);
    let refit_scratch = if refit {
        Some(scratch(ctx, sizes.update_scratch_size)?)
    } else {
        None
    };
    let compaction = if shape.compaction_query {
        Some(compaction_query(ctx)?)
    } else {
        None
    };
    Ok(Arc::new(AccelerationStructure {
        shared: ctx.shared.clone(),
        loader: loader.clone(),
        raw,
        _storage: storage,
        address,
        level: shape.level,
        name: shape.name.to_string(),
        flags: shape.flags,
        capacity: shape.capacity,
        opaque: shape.geometry.flags.contains(vk::GeometryFlagsKHR::OPAQUE),
        max_vertices: shape.max_vertices,
        contents: Default::default(),
        build_scratch: sizes.build_scratch_size,
        update_scratch: sizes.update_scratch_size,
        scratch_alignment: u64::from(scratch_alignment(ctx).max(1)),
        refit_scratch,
        compaction,
        born: ctx.shared.born(),
        uid: crate::memory::next_uid(),
    }))
}

/// A one-query pool for a compacted size.
fn compaction_query(ctx: &Context) -> Result<crate::memory::CompactionQuery> {
    let info = vk::QueryPoolCreateInfo::default()
        .query_type(vk::QueryType::ACCELERATION_STRUCTURE_COMPACTED_SIZE_KHR)
        .query_count(1);
    // SAFETY: a plain query pool on a device with acceleration structures.
    let pool = unsafe { ctx.shared.device().create_query_pool(&info, None) }
        .vk("vkCreateQueryPool (compacted size)")?;
    Ok(crate::memory::CompactionQuery {
        pool,
        written_at: Default::default(),
    })
}

/// Sizes, allocates, creates and builds one structure of `geometry`
/// (`count` triangles or instances), waiting for the build.
fn build(
    ctx: &Context,
    loader: ash::khr::acceleration_structure::Device,
    (name, level): (&str, AccelerationLevel),
    geometry: vk::AccelerationStructureGeometryKHR<'_>,
    count: u32,
    (keep, template): (Vec<Arc<AccelerationStructure>>, Vec<u8>),
) -> Result<Arc<AccelerationStructure>> {
    let flags = flags_of(level);
    let structure = create_sized(
        ctx,
        &loader,
        &Shape {
            name,
            level,
            geometry,
            capacity: count,
            flags,
            max_vertices: 0,
            compaction_query: false,
        },
    )?;
    let (_scratch, scratch_address) = scratch(ctx, structure.build_scratch)?;
    let geometries = [geometry];
    let info = vk::AccelerationStructureBuildGeometryInfoKHR::default()
        .ty(type_of(level))
        .flags(flags)
        .mode(vk::BuildAccelerationStructureModeKHR::BUILD)
        .geometries(&geometries)
        .dst_acceleration_structure(structure.raw)
        .scratch_data(vk::DeviceOrHostAddressKHR {
            device_address: scratch_address,
        });
    submit_build(ctx, &loader, &info, count)?;
    *structure.contents() = crate::memory::Contents {
        built: true,
        count,
        instances: keep,
        template: Arc::new(template),
    };
    Ok(structure)
}

/// Records the build (or refit) `info` of `count` triangles or instances
/// and the barrier after it, submits and waits. The caller keeps what
/// `info` names alive until this returns.
pub(crate) fn submit_build(
    ctx: &Context,
    loader: &ash::khr::acceleration_structure::Device,
    info: &vk::AccelerationStructureBuildGeometryInfoKHR<'_>,
    count: u32,
) -> Result<()> {
    let range = [vk::AccelerationStructureBuildRangeInfoKHR::default().primitive_count(count)];
    ctx.submit(|rec| {
        // SAFETY: the destination, scratch and inputs are live until the
        // submission is waited for (the caller's).
        unsafe {
            loader.cmd_build_acceleration_structures(
                rec.raw(),
                std::slice::from_ref(info),
                &[&range[..]],
            )
        };
        after_build(rec);
        Ok(())
    })
}

/// A structure of type `ty` in a storage buffer of `size` bytes, created
/// (not built): its handle, its storage and its device address.
pub(crate) fn create(
    ctx: &Context,
    loader: &ash::khr::acceleration_structure::Device,
    name: &str,
    ty: vk::AccelerationStructureTypeKHR,
    size: u64,
) -> Result<(vk::AccelerationStructureKHR, Buffer, u64)> {
    let storage = Buffer::new(
        ctx,
        &BufferDesc {
            name,
            size: size.max(1),
            usage: vk::BufferUsageFlags::ACCELERATION_STRUCTURE_STORAGE_KHR
                | vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS,
            location: MemoryLocation::GpuOnly,
        },
    )?;
    let info = vk::AccelerationStructureCreateInfoKHR::default()
        .buffer(storage.raw())
        .size(size)
        .ty(ty);
    // SAFETY: the buffer is live, of the size the device asked for.
    let raw = unsafe { loader.create_acceleration_structure(&info, None) }
        .vk("vkCreateAccelerationStructureKHR")?;
    // SAFETY: `raw` was just created on this device.
    let address = unsafe {
        loader.get_acceleration_structure_device_address(
            &vk::AccelerationStructureDeviceAddressInfoKHR::default().acceleration_structure(raw),
        )
    };
    Ok((raw, storage, address))
}

/// A scratch buffer of at least `size` bytes and its address, aligned as
/// builds need.
pub(crate) fn scratch(ctx: &Context, size: u64) -> Result<(Buffer, u64)> {
    let align = u64::from(scratch_alignment(ctx).max(1));
    let buffer = Buffer::new(
        ctx,
        &BufferDesc {
            name: "acceleration structure scratch",
            size: size.max(1) + align,
            usage: vk::BufferUsageFlags::STORAGE_BUFFER
                | vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS,
            location: MemoryLocation::GpuOnly,
        },
    )?;
    let address = buffer.device_address().div_ceil(align) * align;
    Ok((buffer, address))
}

/// The barrier after a build, refit or copy: what later traces and builds
/// need.
pub(crate) fn after_build(rec: &mut crate::commands::Recorder<'_>) {
    rec.memory_barrier(
        vk::PipelineStageFlags2::ACCELERATION_STRUCTURE_BUILD_KHR
            | vk::PipelineStageFlags2::ACCELERATION_STRUCTURE_COPY_KHR,
        vk::AccessFlags2::ACCELERATION_STRUCTURE_WRITE_KHR,
        vk::PipelineStageFlags2::ALL_COMMANDS,
        vk::AccessFlags2::ACCELERATION_STRUCTURE_READ_KHR | vk::AccessFlags2::SHADER_READ,
    );
}

/// `minAccelerationStructureScratchOffsetAlignment`.
pub(crate) fn scratch_alignment(ctx: &Context) -> u32 {
    let shared = &ctx.shared;
    let mut accel = vk::PhysicalDeviceAccelerationStructurePropertiesKHR::default();
    let mut props = vk::PhysicalDeviceProperties2::default().push_next(&mut accel);
    // SAFETY: the physical device is this context's; the chain is valid.
    unsafe {
        shared
            .instance
            .instance
            .get_physical_device_properties2(shared.physical, &mut props)
    };
    accel.min_acceleration_structure_scratch_offset_alignment
}

/// What is wrong with triangles `indices` of `positions`, if anything.
fn triangles_problem(positions: &[[f32; 3]], indices: &[u32]) -> Option<String> {
    let triangles = indices.len() / 3;
    if triangles == 0 || !indices.len().is_multiple_of(3) {
        return Some(format!(
            "it has {} indices: give three a triangle, at least one triangle",
            indices.len()
        ));
    }
    if triangles > MAX_ACCELERATION_PRIMITIVES {
        return Some(format!(
            "{triangles} triangles, more than {MAX_ACCELERATION_PRIMITIVES}"
        ));
    }
    if let Some(i) = indices.iter().find(|&&i| i as usize >= positions.len()) {
        return Some(format!(
            "index {i} is past its {} positions",
            positions.len()
        ));
    }
    positions
        .iter()
        .find(|p| p.iter().any(|c| !c.is_finite()))
        .map(|p| format!("position {p:?} is not finite"))
}

/// What is wrong with a top level's `instances`, if anything.
pub(crate) fn instances_problem(instances: &[AccelerationInstance]) -> Option<String> {
    if instances.is_empty() || instances.len() > MAX_ACCELERATION_PRIMITIVES {
        return Some(format!(
            "it has {} instances: give 1 to {MAX_ACCELERATION_PRIMITIVES}",
            instances.len()
        ));
    }
    for (k, i) in instances.iter().enumerate() {
        if !i.transform.is_finite() {
            return Some(format!("instance {k}'s transform is not finite"));
        }
        if i.custom_index >= 1 << 24 {
            return Some(format!("instance {k}'s custom index is past 24 bits"));
        }
        if i.hit_group >= 1 << 24 {
            return Some(format!("instance {k}'s hit group is past 24 bits"));
        }
        if i.blas.level() != AccelerationLevel::Bottom {
            return Some(format!(
                "instance {k} names a top level: instances place bottom levels"
            ));
        }
    }
    None
}

/// How a level is built: fast to trace; a bottom level can be compacted
/// ([`AccelerationStructure::compacted`]), a top level refitted
/// ([`AccelerationStructure::refit`]).
pub(crate) fn flags_of(level: AccelerationLevel) -> vk::BuildAccelerationStructureFlagsKHR {
    use vk::BuildAccelerationStructureFlagsKHR as F;
    match level {
        AccelerationLevel::Bottom => F::PREFER_FAST_TRACE | F::ALLOW_COMPACTION,
        AccelerationLevel::Top => F::PREFER_FAST_TRACE | F::ALLOW_UPDATE,
    }
}
