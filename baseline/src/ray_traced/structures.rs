//! The twin's acceleration structures: buffers read by device address,
//! builds and refits recorded by hand, one command buffer submitted and
//! waited for at a time.

use ash::vk;
use glam::Mat4;

use crate::gpu::{vkr, Gpu, R};

/// A buffer whose device address shaders and builds read, with its memory
/// (host-visible and coherent when `host`).
pub(super) struct Addressed {
    pub(super) buffer: vk::Buffer,
    pub(super) memory: vk::DeviceMemory,
    pub(super) address: u64,
}

fn memory_type(gpu: &Gpu, bits: u32, flags: vk::MemoryPropertyFlags) -> R<u32> {
    // SAFETY: a live physical device of this instance.
    let memory = unsafe {
        gpu.instance
            .get_physical_device_memory_properties(gpu.physical)
    };
    (0..memory.memory_type_count)
        .find(|&i| {
            bits & (1 << i) != 0
                && memory.memory_types[i as usize]
                    .property_flags
                    .contains(flags)
        })
        .ok_or_else(|| format!("no memory type for {flags:?}"))
}

impl Addressed {
    pub(super) fn new(gpu: &Gpu, usage: vk::BufferUsageFlags, size: u64, data: &[u8]) -> R<Self> {
        let d = &gpu.device;
        // SAFETY: plain creation, allocation (with the device-address flag
        // the usage needs) and mapping; the mapped range covers `data`.
        unsafe {
            let buffer = d
                .create_buffer(
                    &vk::BufferCreateInfo::default()
                        .size(size.max(data.len() as u64).max(4))
                        .usage(usage | vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS),
                    None,
                )
                .map_err(vkr("vkCreateBuffer"))?;
            let req = d.get_buffer_memory_requirements(buffer);
            let flags =
                vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
            let mut address_flag = vk::MemoryAllocateFlagsInfo::default()
                .flags(vk::MemoryAllocateFlags::DEVICE_ADDRESS);
            let memory = d
                .allocate_memory(
                    &vk::MemoryAllocateInfo::default()
                        .allocation_size(req.size)
                        .memory_type_index(memory_type(gpu, req.memory_type_bits, flags)?)
                        .push_next(&mut address_flag),
                    None,
                )
                .map_err(vkr("vkAllocateMemory"))?;
            d.bind_buffer_memory(buffer, memory, 0)
                .map_err(vkr("vkBindBufferMemory"))?;
            let address =
                d.get_buffer_device_address(&vk::BufferDeviceAddressInfo::default().buffer(buffer));
            let out = Addressed {
                buffer,
                memory,
                address,
            };
            out.write(gpu, data)?;
            Ok(out)
        }
    }

    pub(super) fn write(&self, gpu: &Gpu, data: &[u8]) -> R<()> {
        if data.is_empty() {
            return Ok(());
        }
        // SAFETY: host-visible coherent memory at least `data` long, not in
        // use by the device (every submission is waited for).
        unsafe {
            let ptr = gpu
                .device
                .map_memory(self.memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
                .map_err(vkr("vkMapMemory"))?;
            std::ptr::copy_nonoverlapping(data.as_ptr(), ptr as *mut u8, data.len());
            gpu.device.unmap_memory(self.memory);
        }
        Ok(())
    }

    pub(super) fn destroy(&self, d: &ash::Device) {
        // SAFETY: the device is idle; nothing uses the buffer.
        unsafe {
            d.destroy_buffer(self.buffer, None);
            d.free_memory(self.memory, None);
        }
    }
}

/// `VkAccelerationStructureInstanceKHR`s of `transforms` placing the
/// structure at `blas` (the plane's first, at `plane`).
pub(super) fn instance_bytes(transforms: &[Mat4], blas: u64, plane: u64) -> Vec<u8> {
    let one = |m: Mat4, address: u64| {
        let rows = m.transpose().to_cols_array();
        let mut matrix = [0.0; 12];
        matrix.copy_from_slice(&rows[..12]);
        vk::AccelerationStructureInstanceKHR {
            transform: vk::TransformMatrixKHR { matrix },
            instance_custom_index_and_mask: vk::Packed24_8::new(0, 0xff),
            instance_shader_binding_table_record_offset_and_flags: vk::Packed24_8::new(
                0,
                vk::GeometryInstanceFlagsKHR::TRIANGLE_FACING_CULL_DISABLE.as_raw() as u8,
            ),
            acceleration_structure_reference: vk::AccelerationStructureReferenceKHR {
                device_handle: address,
            },
        }
    };
    let mut all = vec![one(Mat4::IDENTITY, plane)];
    all.extend(transforms.iter().map(|&m| one(m, blas)));
    // SAFETY: the instance struct is plain data (64 bytes, no padding).
    unsafe {
        std::slice::from_raw_parts(
            all.as_ptr().cast::<u8>(),
            std::mem::size_of_val(all.as_slice()),
        )
    }
    .to_vec()
}

/// One acceleration structure with its storage.
pub(super) struct Structure {
    pub(super) raw: vk::AccelerationStructureKHR,
    pub(super) storage: Addressed,
    pub(super) address: u64,
    pub(super) update_scratch: u64,
}

/// The state the twin's commands run in.
pub(super) struct Twin<'g> {
    pub(super) gpu: &'g Gpu,
    pub(super) loader: ash::khr::acceleration_structure::Device,
    pub(super) cmd: vk::CommandBuffer,
    pub(super) fence: vk::Fence,
    pub(super) align: u64,
}

impl Twin<'_> {
    /// Records `record` into the command buffer, submits, waits.
    pub(super) fn submit(&self, record: impl FnOnce(vk::CommandBuffer)) -> R<()> {
        let d = &self.gpu.device;
        // SAFETY: the buffer is not pending (every submission is waited
        // for); the fence is unsignalled.
        unsafe {
            d.begin_command_buffer(
                self.cmd,
                &vk::CommandBufferBeginInfo::default()
                    .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
            )
            .map_err(vkr("vkBeginCommandBuffer"))?;
            record(self.cmd);
            d.end_command_buffer(self.cmd)
                .map_err(vkr("vkEndCommandBuffer"))?;
            let cmds = [self.cmd];
            d.queue_submit(
                self.gpu.queue,
                &[vk::SubmitInfo::default().command_buffers(&cmds)],
                self.fence,
            )
            .map_err(vkr("vkQueueSubmit"))?;
            d.wait_for_fences(&[self.fence], true, u64::MAX)
                .map_err(vkr("vkWaitForFences"))?;
            d.reset_fences(&[self.fence])
                .map_err(vkr("vkResetFences"))?;
        }
        Ok(())
    }

    /// The barrier after a build: later builds and traces see it.
    pub(super) fn after_build(&self, cmd: vk::CommandBuffer) {
        let b = [vk::MemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::ACCELERATION_STRUCTURE_BUILD_KHR)
            .src_access_mask(vk::AccessFlags2::ACCELERATION_STRUCTURE_WRITE_KHR)
            .dst_stage_mask(
                vk::PipelineStageFlags2::ACCELERATION_STRUCTURE_BUILD_KHR
                    | vk::PipelineStageFlags2::COMPUTE_SHADER,
            )
            .dst_access_mask(vk::AccessFlags2::ACCELERATION_STRUCTURE_READ_KHR)];
        // SAFETY: recording outside a rendering scope.
        unsafe {
            self.gpu
                .device
                .cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().memory_barriers(&b))
        };
    }

    /// Builds a structure of `geometry` (`count` primitives) with `flags`.
    pub(super) fn build(
        &self,
        ty: vk::AccelerationStructureTypeKHR,
        flags: vk::BuildAccelerationStructureFlagsKHR,
        geometry: vk::AccelerationStructureGeometryKHR<'_>,
        count: u32,
    ) -> R<Structure> {
        let geometries = [geometry];
        let mut info = vk::AccelerationStructureBuildGeometryInfoKHR::default()
            .ty(ty)
            .flags(flags)
            .mode(vk::BuildAccelerationStructureModeKHR::BUILD)
            .geometries(&geometries);
        let mut sizes = vk::AccelerationStructureBuildSizesInfoKHR::default();
        // SAFETY: valid geometry on a device with acceleration structures.
        unsafe {
            self.loader.get_acceleration_structure_build_sizes(
                vk::AccelerationStructureBuildTypeKHR::DEVICE,
                &info,
                &[count],
                &mut sizes,
            )
        };
        let storage = Addressed::new(
            self.gpu,
            vk::BufferUsageFlags::ACCELERATION_STRUCTURE_STORAGE_KHR,
            sizes.acceleration_structure_size,
            &[],
        )?;
        // SAFETY: the storage buffer is live and large enough.
        let raw = unsafe {
            self.loader.create_acceleration_structure(
                &vk::AccelerationStructureCreateInfoKHR::default()
                    .buffer(storage.buffer)
                    .size(sizes.acceleration_structure_size)
                    .ty(ty),
                None,
            )
        }
        .map_err(vkr("vkCreateAccelerationStructureKHR"))?;
        // SAFETY: `raw` was just created.
        let address = unsafe {
            self.loader.get_acceleration_structure_device_address(
                &vk::AccelerationStructureDeviceAddressInfoKHR::default()
                    .acceleration_structure(raw),
            )
        };
        let scratch = self.scratch(sizes.build_scratch_size)?;
        info = info
            .dst_acceleration_structure(raw)
            .scratch_data(vk::DeviceOrHostAddressKHR {
                device_address: scratch.1,
            });
        let range = [vk::AccelerationStructureBuildRangeInfoKHR::default().primitive_count(count)];
        self.submit(|cmd| {
            // SAFETY: destination, scratch and inputs live until the wait.
            unsafe {
                self.loader
                    .cmd_build_acceleration_structures(cmd, &[info], &[&range[..]])
            };
            self.after_build(cmd);
        })?;
        scratch.0.destroy(&self.gpu.device);
        Ok(Structure {
            raw,
            storage,
            address,
            update_scratch: sizes.update_scratch_size,
        })
    }

    /// A scratch buffer of `size` bytes and its aligned address.
    pub(super) fn scratch(&self, size: u64) -> R<(Addressed, u64)> {
        let b = Addressed::new(
            self.gpu,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            size + self.align,
            &[],
        )?;
        let address = b.address.div_ceil(self.align) * self.align;
        Ok((b, address))
    }

    /// A bottom level of `triangles`.
    pub(super) fn bottom(
        &self,
        (positions, indices): &(Vec<[f32; 3]>, Vec<u32>),
    ) -> R<(Structure, Vec<Addressed>)> {
        let input = vk::BufferUsageFlags::ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_KHR;
        let vertices: Vec<u8> = positions
            .iter()
            .flatten()
            .flat_map(|f| f.to_le_bytes())
            .collect();
        let index_bytes: Vec<u8> = indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let vb = Addressed::new(self.gpu, input, 0, &vertices)?;
        let ib = Addressed::new(self.gpu, input, 0, &index_bytes)?;
        let triangles = vk::AccelerationStructureGeometryTrianglesDataKHR::default()
            .vertex_format(vk::Format::R32G32B32_SFLOAT)
            .vertex_data(vk::DeviceOrHostAddressConstKHR {
                device_address: vb.address,
            })
            .vertex_stride(12)
            .max_vertex(positions.len().saturating_sub(1) as u32)
            .index_type(vk::IndexType::UINT32)
            .index_data(vk::DeviceOrHostAddressConstKHR {
                device_address: ib.address,
            });
        let geometry = vk::AccelerationStructureGeometryKHR::default()
            .geometry_type(vk::GeometryTypeKHR::TRIANGLES)
            .flags(vk::GeometryFlagsKHR::OPAQUE)
            .geometry(vk::AccelerationStructureGeometryDataKHR { triangles });
        let s = self.build(
            vk::AccelerationStructureTypeKHR::BOTTOM_LEVEL,
            vk::BuildAccelerationStructureFlagsKHR::PREFER_FAST_TRACE
                | vk::BuildAccelerationStructureFlagsKHR::ALLOW_COMPACTION,
            geometry,
            (indices.len() / 3) as u32,
        )?;
        Ok((s, vec![vb, ib]))
    }

    pub(super) fn destroy(&self, s: &Structure) {
        // SAFETY: the device is idle; nothing traces it.
        unsafe { self.loader.destroy_acceleration_structure(s.raw, None) };
        s.storage.destroy(&self.gpu.device);
    }
}

/// The instances' geometry in `buffer`.
pub(super) fn instances_geometry(address: u64) -> vk::AccelerationStructureGeometryKHR<'static> {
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
