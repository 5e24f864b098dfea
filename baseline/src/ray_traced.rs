//! The raw-ash twin of Lanterna's ray-traced passes (issue 31's `ci/bench
//! rt`): the same spheres on a plane in the same bottom and top levels,
//! the top level refitted as a frame would (its instances written into a
//! host-visible buffer, an update build, waited for), and the ambient
//! occlusion pass's frame (the same SPIR-V, `lanterna_shaders`'
//! ray_traced_occlusion.comp.wgsl, over the same G-buffer), each frame
//! submitted and waited for.

use std::time::{Duration, Instant};

use ash::vk;
use glam::{Mat4, Vec3};
use lanterna_passes::shapes::{plane, uv_sphere};

use crate::gpu::{barrier, vkr, Gpu, R};

/// One run of the twin.
#[derive(Debug, Clone, Copy)]
pub struct RtRun {
    /// Spheres in the top level (with the plane).
    pub instances: usize,
    /// Timed refits after one warm-up refit (0: none at all).
    pub refits: usize,
    /// Timed occlusion frames after one warm-up frame (0: none at all).
    pub frames: usize,
    /// The occlusion image's side.
    pub size: u32,
    /// Occlusion rays a pixel: `strata`².
    pub strata: u32,
}

/// What a run measured.
#[derive(Debug, Clone, Default)]
pub struct RtMeasured {
    /// Device name.
    pub device: String,
    /// Each timed refit, from writing the instances to the wait's end.
    pub refits: Vec<Duration>,
    /// Each timed occlusion frame, from recording to the wait's end.
    pub frames: Vec<Duration>,
    /// The last frame's occlusion, row by row.
    pub occlusion: Vec<f32>,
}

/// The bench's scene, the same bytes for Lanterna and the twin.
pub struct RtScene {
    /// The sphere's triangles.
    pub sphere: (Vec<[f32; 3]>, Vec<u32>),
    /// The plane's triangles.
    pub plane: (Vec<[f32; 3]>, Vec<u32>),
    /// Where each sphere is (the plane is at the identity).
    pub spheres: Vec<Mat4>,
    /// The G-buffer the occlusion is traced from: world positions (w = 1)
    /// and normals, `size`² texels row by row, seen from above.
    pub gbuffer: (Vec<[f32; 4]>, Vec<[f32; 4]>),
}

/// Spheres of radius 0.4 in a square grid (one a unit cell) on a plane,
/// and the G-buffer of its middle `size`² cells... seen straight down: a
/// texel's surface is the sphere over it, else the plane.
pub fn rt_scene(instances: usize, size: u32) -> RtScene {
    let side = (instances as f32).sqrt().ceil().max(1.0) as usize;
    let radius = 0.4;
    let centre = |k: usize| {
        let (i, j) = (k % side, k / side);
        Vec3::new(
            i as f32 - side as f32 / 2.0,
            radius,
            j as f32 - side as f32 / 2.0,
        )
    };
    let spheres: Vec<Mat4> = (0..instances)
        .map(|k| Mat4::from_translation(centre(k)))
        .collect();
    let (sv, si) = uv_sphere(radius, 24, 16);
    let (pv, pi) = plane(side as f32 + 2.0, 0.0);
    let positions = |v: &[lanterna_passes::shapes::LitVertex]| -> Vec<[f32; 3]> {
        v.iter().map(|v| v.position.to_array()).collect()
    };
    // The G-buffer covers 8 × 8 cells about the grid's middle.
    let (mut pos, mut nor) = (Vec::new(), Vec::new());
    let span = 8.0f32.min(side as f32);
    for y in 0..size {
        for x in 0..size {
            let px = (x as f32 + 0.5) / size as f32 * span - span / 2.0;
            let pz = (y as f32 + 0.5) / size as f32 * span - span / 2.0;
            // The nearest cell's sphere, if it covers the texel.
            let (i, j) = (
                (px + side as f32 / 2.0).round() as isize,
                (pz + side as f32 / 2.0).round() as isize,
            );
            let k = j * side as isize + i;
            let over = (i >= 0 && j >= 0 && (i as usize) < side && (k as usize) < instances)
                .then(|| centre(k as usize))
                .filter(|c| (px - c.x).powi(2) + (pz - c.z).powi(2) < radius * radius);
            match over {
                Some(c) => {
                    let dy = (radius * radius - (px - c.x).powi(2) - (pz - c.z).powi(2)).sqrt();
                    let p = Vec3::new(px, c.y + dy, pz);
                    let n = (p - c).normalize();
                    pos.push([p.x, p.y, p.z, 1.0]);
                    nor.push([n.x, n.y, n.z, 0.0]);
                }
                None => {
                    pos.push([px, 0.0, pz, 1.0]);
                    nor.push([0.0, 1.0, 0.0, 0.0]);
                }
            }
        }
    }
    RtScene {
        sphere: (positions(&sv), si),
        plane: (positions(&pv), pi),
        spheres,
        gbuffer: (pos, nor),
    }
}

/// The sphere transforms of refit `k`: each moved a little up and down.
pub fn refit_pose(scene: &RtScene, k: usize) -> Vec<Mat4> {
    let lift = 0.05 * ((k % 4) as f32);
    scene
        .spheres
        .iter()
        .map(|m| Mat4::from_translation(Vec3::new(0.0, lift, 0.0)) * *m)
        .collect()
}

/// A buffer whose device address shaders and builds read, with its memory
/// (host-visible and coherent when `host`).
struct Addressed {
    buffer: vk::Buffer,
    memory: vk::DeviceMemory,
    address: u64,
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
    fn new(gpu: &Gpu, usage: vk::BufferUsageFlags, size: u64, data: &[u8]) -> R<Self> {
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

    fn write(&self, gpu: &Gpu, data: &[u8]) -> R<()> {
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

    fn destroy(&self, d: &ash::Device) {
        // SAFETY: the device is idle; nothing uses the buffer.
        unsafe {
            d.destroy_buffer(self.buffer, None);
            d.free_memory(self.memory, None);
        }
    }
}

/// `VkAccelerationStructureInstanceKHR`s of `transforms` placing the
/// structure at `blas` (the plane's first, at `plane`).
fn instance_bytes(transforms: &[Mat4], blas: u64, plane: u64) -> Vec<u8> {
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
struct Structure {
    raw: vk::AccelerationStructureKHR,
    storage: Addressed,
    address: u64,
    update_scratch: u64,
}

/// The state the twin's commands run in.
struct Twin<'g> {
    gpu: &'g Gpu,
    loader: ash::khr::acceleration_structure::Device,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
    align: u64,
}

impl Twin<'_> {
    /// Records `record` into the command buffer, submits, waits.
    fn submit(&self, record: impl FnOnce(vk::CommandBuffer)) -> R<()> {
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
    fn after_build(&self, cmd: vk::CommandBuffer) {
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
    fn build(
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
    fn scratch(&self, size: u64) -> R<(Addressed, u64)> {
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
    fn bottom(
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

    fn destroy(&self, s: &Structure) {
        // SAFETY: the device is idle; nothing traces it.
        unsafe { self.loader.destroy_acceleration_structure(s.raw, None) };
        s.storage.destroy(&self.gpu.device);
    }
}

/// The instances' geometry in `buffer`.
fn instances_geometry(address: u64) -> vk::AccelerationStructureGeometryKHR<'static> {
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

/// Runs the twin: builds the scene, refits the top level `run.refits`
/// times after one warm-up refit, then traces `run.frames` occlusion
/// frames after one warm-up frame.
pub fn run_rt(started: Instant, run: &RtRun) -> R<RtMeasured> {
    let _ = started;
    let gpu = Gpu::with_ray_queries()?;
    let d = &gpu.device;
    let (pool, cmd, fence) = gpu.command_objects()?;
    let mut accel = vk::PhysicalDeviceAccelerationStructurePropertiesKHR::default();
    // SAFETY: a live physical device; the chain is valid.
    unsafe {
        gpu.instance.get_physical_device_properties2(
            gpu.physical,
            &mut vk::PhysicalDeviceProperties2::default().push_next(&mut accel),
        )
    };
    let twin = Twin {
        gpu: &gpu,
        loader: ash::khr::acceleration_structure::Device::new(&gpu.instance, d),
        cmd,
        fence,
        align: u64::from(
            accel
                .min_acceleration_structure_scratch_offset_alignment
                .max(1),
        ),
    };
    let scene = rt_scene(run.instances, run.size);
    let (sphere, sphere_inputs) = twin.bottom(&scene.sphere)?;
    let (plane, plane_inputs) = twin.bottom(&scene.plane)?;
    let count = (scene.spheres.len() + 1) as u32;
    let input = vk::BufferUsageFlags::ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_KHR;
    let instances = Addressed::new(
        &gpu,
        input,
        0,
        &instance_bytes(&scene.spheres, sphere.address, plane.address),
    )?;
    let tlas = twin.build(
        vk::AccelerationStructureTypeKHR::TOP_LEVEL,
        vk::BuildAccelerationStructureFlagsKHR::PREFER_FAST_TRACE
            | vk::BuildAccelerationStructureFlagsKHR::ALLOW_UPDATE,
        instances_geometry(instances.address),
        count,
    )?;
    let (update_scratch, update_address) = twin.scratch(tlas.update_scratch)?;
    let mut out = RtMeasured {
        device: gpu.device_name(),
        ..Default::default()
    };
    // Refits: the instances written, an update build, waited for.
    for k in (0..=run.refits).filter(|_| run.refits > 0) {
        let t = Instant::now();
        let bytes = instance_bytes(&refit_pose(&scene, k), sphere.address, plane.address);
        instances.write(&gpu, &bytes)?;
        let geometries = [instances_geometry(instances.address)];
        let info = vk::AccelerationStructureBuildGeometryInfoKHR::default()
            .ty(vk::AccelerationStructureTypeKHR::TOP_LEVEL)
            .flags(
                vk::BuildAccelerationStructureFlagsKHR::PREFER_FAST_TRACE
                    | vk::BuildAccelerationStructureFlagsKHR::ALLOW_UPDATE,
            )
            .mode(vk::BuildAccelerationStructureModeKHR::UPDATE)
            .src_acceleration_structure(tlas.raw)
            .dst_acceleration_structure(tlas.raw)
            .geometries(&geometries)
            .scratch_data(vk::DeviceOrHostAddressKHR {
                device_address: update_address,
            });
        let range = [vk::AccelerationStructureBuildRangeInfoKHR::default().primitive_count(count)];
        twin.submit(|cmd| {
            // SAFETY: the structure was built with ALLOW_UPDATE and as many
            // instances; nothing traces it (every frame is waited for).
            unsafe {
                twin.loader
                    .cmd_build_acceleration_structures(cmd, &[info], &[&range[..]])
            };
            twin.after_build(cmd);
        })?;
        if k > 0 {
            out.refits.push(t.elapsed());
        }
    }
    let ao = if run.frames > 0 {
        occlusion_frames(&twin, &scene, tlas.raw, run, &mut out)
    } else {
        Ok(())
    };
    // SAFETY: every submission was waited for.
    unsafe { d.device_wait_idle().map_err(vkr("vkDeviceWaitIdle"))? };
    update_scratch.destroy(d);
    instances.destroy(d);
    for s in [&tlas, &sphere, &plane] {
        twin.destroy(s);
    }
    for b in sphere_inputs.iter().chain(&plane_inputs) {
        b.destroy(d);
    }
    // SAFETY: idle device; the objects are not in use.
    unsafe {
        d.destroy_fence(fence, None);
        d.destroy_command_pool(pool, None);
    }
    ao?;
    Ok(out)
}

/// The occlusion pass's frames into `out`.
fn occlusion_frames(
    twin: &Twin<'_>,
    scene: &RtScene,
    tlas: vk::AccelerationStructureKHR,
    run: &RtRun,
    out: &mut RtMeasured,
) -> R<()> {
    let gpu = twin.gpu;
    let d = &gpu.device;
    let n = run.size;
    let sampled = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
    let format = vk::Format::R32G32B32A32_SFLOAT;
    let position = gpu.image(format, n, n, 1, sampled, false)?;
    let normal = gpu.image(format, n, n, 1, sampled, false)?;
    let storage = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC;
    let occlusion = gpu.image(vk::Format::R32_SFLOAT, n, n, 1, storage, false)?;
    let texels =
        |t: &[[f32; 4]]| -> Vec<u8> { t.iter().flatten().flat_map(|f| f.to_le_bytes()).collect() };
    let (pb, pm) = gpu.buffer(
        vk::BufferUsageFlags::TRANSFER_SRC,
        &texels(&scene.gbuffer.0),
        0,
    )?;
    let (nb, nm) = gpu.buffer(
        vk::BufferUsageFlags::TRANSFER_SRC,
        &texels(&scene.gbuffer.1),
        0,
    )?;
    let (rb, rm) = gpu.buffer(
        vk::BufferUsageFlags::TRANSFER_DST,
        &[],
        u64::from(n * n * 4),
    )?;
    let color = vk::ImageAspectFlags::COLOR;
    let undefined = (
        vk::ImageLayout::UNDEFINED,
        vk::PipelineStageFlags2::NONE,
        vk::AccessFlags2::NONE,
    );
    let dst = (
        vk::ImageLayout::TRANSFER_DST_OPTIMAL,
        vk::PipelineStageFlags2::COPY,
        vk::AccessFlags2::TRANSFER_WRITE,
    );
    let read = (
        vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        vk::PipelineStageFlags2::COMPUTE_SHADER,
        vk::AccessFlags2::SHADER_SAMPLED_READ,
    );
    let general = (
        vk::ImageLayout::GENERAL,
        vk::PipelineStageFlags2::COMPUTE_SHADER,
        vk::AccessFlags2::SHADER_STORAGE_WRITE,
    );
    let region = vk::BufferImageCopy {
        image_subresource: vk::ImageSubresourceLayers {
            aspect_mask: color,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        },
        image_extent: vk::Extent3D {
            width: n,
            height: n,
            depth: 1,
        },
        ..Default::default()
    };
    twin.submit(|cmd| {
        // SAFETY: the images and staging buffers are live until the wait.
        unsafe {
            let to_dst = [
                barrier(position.0, color, 1, undefined, dst),
                barrier(normal.0, color, 1, undefined, dst),
                barrier(occlusion.0, color, 1, undefined, general),
            ];
            d.cmd_pipeline_barrier2(
                cmd,
                &vk::DependencyInfo::default().image_memory_barriers(&to_dst),
            );
            for (b, i) in [(pb, position.0), (nb, normal.0)] {
                d.cmd_copy_buffer_to_image(
                    cmd,
                    b,
                    i,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &[region],
                );
            }
            let to_read = [
                barrier(position.0, color, 1, dst, read),
                barrier(normal.0, color, 1, dst, read),
            ];
            d.cmd_pipeline_barrier2(
                cmd,
                &vk::DependencyInfo::default().image_memory_barriers(&to_read),
            );
        }
    })?;
    let objects = OcclusionObjects::new(d, tlas, (position.2, normal.2, occlusion.2))?;
    let mut push = Vec::with_capacity(24);
    for w in [n, n, run.strata] {
        push.extend_from_slice(&w.to_le_bytes());
    }
    for f in [f32::MAX, 0.0, 0.0] {
        push.extend_from_slice(&f.to_le_bytes());
    }
    let result = (|| -> R<()> {
        for k in 0..=run.frames {
            let t = Instant::now();
            let last = k == run.frames;
            twin.submit(|cmd| {
                // SAFETY: the pipeline, set and images are live until the
                // wait; the barrier orders this frame's writes after the
                // last one's.
                unsafe {
                    let wait = [vk::MemoryBarrier2::default()
                        .src_stage_mask(vk::PipelineStageFlags2::COMPUTE_SHADER)
                        .src_access_mask(vk::AccessFlags2::SHADER_STORAGE_WRITE)
                        .dst_stage_mask(vk::PipelineStageFlags2::COMPUTE_SHADER)
                        .dst_access_mask(vk::AccessFlags2::SHADER_STORAGE_WRITE)];
                    d.cmd_pipeline_barrier2(
                        cmd,
                        &vk::DependencyInfo::default().memory_barriers(&wait),
                    );
                    d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, objects.pipeline);
                    d.cmd_bind_descriptor_sets(
                        cmd,
                        vk::PipelineBindPoint::COMPUTE,
                        objects.layout,
                        0,
                        &[objects.set],
                        &[],
                    );
                    d.cmd_push_constants(
                        cmd,
                        objects.layout,
                        vk::ShaderStageFlags::COMPUTE,
                        0,
                        &push,
                    );
                    d.cmd_dispatch(cmd, n.div_ceil(8), n.div_ceil(8), 1);
                    if last {
                        let src = (
                            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                            vk::PipelineStageFlags2::COPY,
                            vk::AccessFlags2::TRANSFER_READ,
                        );
                        d.cmd_pipeline_barrier2(
                            cmd,
                            &vk::DependencyInfo::default().image_memory_barriers(&[barrier(
                                occlusion.0,
                                color,
                                1,
                                general,
                                src,
                            )]),
                        );
                        d.cmd_copy_image_to_buffer(
                            cmd,
                            occlusion.0,
                            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                            rb,
                            &[region],
                        );
                        let host = [vk::MemoryBarrier2::default()
                            .src_stage_mask(vk::PipelineStageFlags2::COPY)
                            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                            .dst_stage_mask(vk::PipelineStageFlags2::HOST)
                            .dst_access_mask(vk::AccessFlags2::HOST_READ)];
                        d.cmd_pipeline_barrier2(
                            cmd,
                            &vk::DependencyInfo::default().memory_barriers(&host),
                        );
                    }
                }
            })?;
            if k > 0 {
                out.frames.push(t.elapsed());
            }
        }
        // SAFETY: host-visible coherent memory of n² floats, written by the
        // finished copy.
        unsafe {
            let ptr = d
                .map_memory(rm, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
                .map_err(vkr("vkMapMemory"))?;
            let floats = std::slice::from_raw_parts(ptr as *const f32, (n * n) as usize);
            out.occlusion = floats.to_vec();
            d.unmap_memory(rm);
        }
        Ok(())
    })();
    // SAFETY: every submission was waited for.
    unsafe {
        d.device_wait_idle().map_err(vkr("vkDeviceWaitIdle"))?;
        objects.destroy(d);
        for (image, memory, view) in [position, normal, occlusion] {
            d.destroy_image_view(view, None);
            d.destroy_image(image, None);
            d.free_memory(memory, None);
        }
        for (b, m) in [(pb, pm), (nb, nm), (rb, rm)] {
            d.destroy_buffer(b, None);
            d.free_memory(m, None);
        }
    }
    result
}

/// The occlusion pass's pipeline and set, written out as Lanterna derives
/// them: set 0 = the top level, the two G-buffer textures, the occlusion
/// storage image; 24 bytes of push constants.
struct OcclusionObjects {
    module: vk::ShaderModule,
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
    pipeline: vk::Pipeline,
}

impl OcclusionObjects {
    fn new(
        d: &ash::Device,
        tlas: vk::AccelerationStructureKHR,
        (position, normal, occlusion): (vk::ImageView, vk::ImageView, vk::ImageView),
    ) -> R<Self> {
        let binding = |b: u32, ty| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(b)
                .descriptor_type(ty)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::COMPUTE)
        };
        let bindings = [
            binding(0, vk::DescriptorType::ACCELERATION_STRUCTURE_KHR),
            binding(1, vk::DescriptorType::SAMPLED_IMAGE),
            binding(2, vk::DescriptorType::SAMPLED_IMAGE),
            binding(3, vk::DescriptorType::STORAGE_IMAGE),
        ];
        // SAFETY: plain creation calls with infos that outlive them; the
        // handles are destroyed by `destroy` once the device idles.
        unsafe {
            let words = lanterna_shaders::RAY_TRACED_OCCLUSION_COMP_WGSL;
            let module = d
                .create_shader_module(&vk::ShaderModuleCreateInfo::default().code(words), None)
                .map_err(vkr("vkCreateShaderModule"))?;
            let set_layout = d
                .create_descriptor_set_layout(
                    &vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings),
                    None,
                )
                .map_err(vkr("vkCreateDescriptorSetLayout"))?;
            let push = [vk::PushConstantRange::default()
                .stage_flags(vk::ShaderStageFlags::COMPUTE)
                .size(24)];
            let layouts = [set_layout];
            let layout = d
                .create_pipeline_layout(
                    &vk::PipelineLayoutCreateInfo::default()
                        .set_layouts(&layouts)
                        .push_constant_ranges(&push),
                    None,
                )
                .map_err(vkr("vkCreatePipelineLayout"))?;
            let sizes = [
                vk::DescriptorPoolSize::default()
                    .ty(vk::DescriptorType::ACCELERATION_STRUCTURE_KHR)
                    .descriptor_count(1),
                vk::DescriptorPoolSize::default()
                    .ty(vk::DescriptorType::SAMPLED_IMAGE)
                    .descriptor_count(2),
                vk::DescriptorPoolSize::default()
                    .ty(vk::DescriptorType::STORAGE_IMAGE)
                    .descriptor_count(1),
            ];
            let pool = d
                .create_descriptor_pool(
                    &vk::DescriptorPoolCreateInfo::default()
                        .max_sets(1)
                        .pool_sizes(&sizes),
                    None,
                )
                .map_err(vkr("vkCreateDescriptorPool"))?;
            let set = d
                .allocate_descriptor_sets(
                    &vk::DescriptorSetAllocateInfo::default()
                        .descriptor_pool(pool)
                        .set_layouts(&layouts),
                )
                .map_err(vkr("vkAllocateDescriptorSets"))?[0];
            let structures = [tlas];
            let mut as_write = vk::WriteDescriptorSetAccelerationStructureKHR::default()
                .acceleration_structures(&structures);
            let image = |view, layout| {
                [vk::DescriptorImageInfo::default()
                    .image_view(view)
                    .image_layout(layout)]
            };
            let (pi, ni, oi) = (
                image(position, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL),
                image(normal, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL),
                image(occlusion, vk::ImageLayout::GENERAL),
            );
            let mut writes = vec![vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(0)
                .descriptor_count(1)
                .descriptor_type(vk::DescriptorType::ACCELERATION_STRUCTURE_KHR)
                .push_next(&mut as_write)];
            for (b, ty, info) in [
                (1, vk::DescriptorType::SAMPLED_IMAGE, &pi),
                (2, vk::DescriptorType::SAMPLED_IMAGE, &ni),
                (3, vk::DescriptorType::STORAGE_IMAGE, &oi),
            ] {
                writes.push(
                    vk::WriteDescriptorSet::default()
                        .dst_set(set)
                        .dst_binding(b)
                        .descriptor_type(ty)
                        .image_info(info),
                );
            }
            d.update_descriptor_sets(&writes, &[]);
            let entry = c"main";
            let stage = vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::COMPUTE)
                .module(module)
                .name(entry);
            let pipeline = d
                .create_compute_pipelines(
                    vk::PipelineCache::null(),
                    &[vk::ComputePipelineCreateInfo::default()
                        .stage(stage)
                        .layout(layout)],
                    None,
                )
                .map_err(|(_, e)| format!("vkCreateComputePipelines: {e:?}"))?[0];
            Ok(OcclusionObjects {
                module,
                set_layout,
                layout,
                pool,
                set,
                pipeline,
            })
        }
    }

    /// # Safety
    /// The device is idle.
    unsafe fn destroy(&self, d: &ash::Device) {
        // SAFETY: as the caller promises.
        unsafe {
            d.destroy_pipeline(self.pipeline, None);
            d.destroy_descriptor_pool(self.pool, None);
            d.destroy_pipeline_layout(self.layout, None);
            d.destroy_descriptor_set_layout(self.set_layout, None);
            d.destroy_shader_module(self.module, None);
        }
    }
}
