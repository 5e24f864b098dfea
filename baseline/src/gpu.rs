//! Instance, device and plain allocations: the ash boilerplate every
//! hand-written Vulkan program repeats.

use ash::vk;

pub(crate) type R<T> = Result<T, String>;

pub(crate) fn vkr(call: &str) -> impl Fn(vk::Result) -> String + '_ {
    move |e| format!("{call}: {e:?}")
}

pub(crate) struct Gpu {
    _entry: ash::Entry,
    pub(crate) instance: ash::Instance,
    pub(crate) physical: vk::PhysicalDevice,
    pub(crate) device: ash::Device,
    pub(crate) queue: vk::Queue,
    pub(crate) family: u32,
    memory: vk::PhysicalDeviceMemoryProperties,
}

impl Gpu {
    pub(crate) fn new() -> R<Self> {
        Self::with_indirect(false)
    }

    /// A device with, when `indirect`, multi-draw indirect, a first
    /// instance in indirect commands and indirect counts enabled.
    pub(crate) fn with_indirect(indirect: bool) -> R<Self> {
        Self::with_features(indirect, false)
    }

    /// A device with buffer device addresses, acceleration structures and
    /// ray queries enabled (VK_KHR_acceleration_structure,
    /// VK_KHR_deferred_host_operations, VK_KHR_ray_query).
    pub(crate) fn with_ray_queries() -> R<Self> {
        Self::with_features(false, true)
    }

    fn with_features(indirect: bool, ray_queries: bool) -> R<Self> {
        // SAFETY: loading the system loader and creating an instance and a
        // device with valid create infos; every handle is destroyed in Drop.
        unsafe {
            let entry = ash::Entry::load().map_err(|e| e.to_string())?;
            let app = vk::ApplicationInfo::default().api_version(vk::API_VERSION_1_3);
            let instance = entry
                .create_instance(
                    &vk::InstanceCreateInfo::default().application_info(&app),
                    None,
                )
                .map_err(vkr("vkCreateInstance"))?;
            let physicals = instance
                .enumerate_physical_devices()
                .map_err(vkr("vkEnumeratePhysicalDevices"))?;
            let physical = *physicals.first().ok_or("no Vulkan device")?;
            let family = instance
                .get_physical_device_queue_family_properties(physical)
                .iter()
                .position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS))
                .ok_or("no graphics queue")? as u32;
            let prio = [1.0];
            let queues = [vk::DeviceQueueCreateInfo::default()
                .queue_family_index(family)
                .queue_priorities(&prio)];
            let mut f13 = vk::PhysicalDeviceVulkan13Features::default()
                .dynamic_rendering(true)
                .synchronization2(true);
            let mut f12 = vk::PhysicalDeviceVulkan12Features::default()
                .draw_indirect_count(indirect)
                .buffer_device_address(ray_queries);
            let f10 = vk::PhysicalDeviceFeatures::default()
                .multi_draw_indirect(indirect)
                .draw_indirect_first_instance(indirect);
            let mut accel = vk::PhysicalDeviceAccelerationStructureFeaturesKHR::default()
                .acceleration_structure(true);
            let mut query = vk::PhysicalDeviceRayQueryFeaturesKHR::default().ray_query(true);
            let extensions = [
                ash::khr::acceleration_structure::NAME.as_ptr(),
                ash::khr::deferred_host_operations::NAME.as_ptr(),
                ash::khr::ray_query::NAME.as_ptr(),
            ];
            let mut info = vk::DeviceCreateInfo::default()
                .queue_create_infos(&queues)
                .enabled_features(&f10)
                .push_next(&mut f13)
                .push_next(&mut f12);
            if ray_queries {
                info = info
                    .enabled_extension_names(&extensions)
                    .push_next(&mut accel)
                    .push_next(&mut query);
            }
            let device = instance
                .create_device(physical, &info, None)
                .map_err(vkr("vkCreateDevice"))?;
            let queue = device.get_device_queue(family, 0);
            let memory = instance.get_physical_device_memory_properties(physical);
            Ok(Gpu {
                _entry: entry,
                instance,
                physical,
                device,
                queue,
                family,
                memory,
            })
        }
    }

    fn memory_type(&self, bits: u32, flags: vk::MemoryPropertyFlags) -> R<u32> {
        (0..self.memory.memory_type_count)
            .find(|&i| {
                bits & (1 << i) != 0
                    && self.memory.memory_types[i as usize]
                        .property_flags
                        .contains(flags)
            })
            .ok_or_else(|| format!("no memory type for {flags:?}"))
    }

    /// A host-visible, coherent buffer holding `data` (or `size` zeroes).
    pub(crate) fn buffer(
        &self,
        usage: vk::BufferUsageFlags,
        data: &[u8],
        size: u64,
    ) -> R<(vk::Buffer, vk::DeviceMemory)> {
        let size = size.max(data.len() as u64);
        // SAFETY: plain buffer creation, allocation and mapping; the mapped
        // range covers `data`.
        unsafe {
            let buffer = self
                .device
                .create_buffer(
                    &vk::BufferCreateInfo::default().size(size).usage(usage),
                    None,
                )
                .map_err(vkr("vkCreateBuffer"))?;
            let req = self.device.get_buffer_memory_requirements(buffer);
            let flags =
                vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
            let info = vk::MemoryAllocateInfo::default()
                .allocation_size(req.size)
                .memory_type_index(self.memory_type(req.memory_type_bits, flags)?);
            let memory = self
                .device
                .allocate_memory(&info, None)
                .map_err(vkr("vkAllocateMemory"))?;
            self.device
                .bind_buffer_memory(buffer, memory, 0)
                .map_err(vkr("vkBindBufferMemory"))?;
            if !data.is_empty() {
                let ptr = self
                    .device
                    .map_memory(memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
                    .map_err(vkr("vkMapMemory"))?;
                std::ptr::copy_nonoverlapping(data.as_ptr(), ptr as *mut u8, data.len());
                self.device.unmap_memory(memory);
            }
            Ok((buffer, memory))
        }
    }

    pub(crate) fn image(
        &self,
        format: vk::Format,
        w: u32,
        h: u32,
        layers: u32,
        usage: vk::ImageUsageFlags,
        cube: bool,
    ) -> R<(vk::Image, vk::DeviceMemory, vk::ImageView)> {
        let aspect = if format == vk::Format::D32_SFLOAT {
            vk::ImageAspectFlags::DEPTH
        } else {
            vk::ImageAspectFlags::COLOR
        };
        // SAFETY: plain image, memory and view creation.
        unsafe {
            let info = vk::ImageCreateInfo::default()
                .flags(if cube {
                    vk::ImageCreateFlags::CUBE_COMPATIBLE
                } else {
                    vk::ImageCreateFlags::empty()
                })
                .image_type(vk::ImageType::TYPE_2D)
                .format(format)
                .extent(vk::Extent3D {
                    width: w,
                    height: h,
                    depth: 1,
                })
                .mip_levels(1)
                .array_layers(layers)
                .samples(vk::SampleCountFlags::TYPE_1)
                .usage(usage);
            let image = self
                .device
                .create_image(&info, None)
                .map_err(vkr("vkCreateImage"))?;
            let req = self.device.get_image_memory_requirements(image);
            let alloc = vk::MemoryAllocateInfo::default()
                .allocation_size(req.size)
                .memory_type_index(
                    self.memory_type(req.memory_type_bits, vk::MemoryPropertyFlags::DEVICE_LOCAL)?,
                );
            let memory = self
                .device
                .allocate_memory(&alloc, None)
                .map_err(vkr("vkAllocateMemory"))?;
            self.device
                .bind_image_memory(image, memory, 0)
                .map_err(vkr("vkBindImageMemory"))?;
            let view = self
                .device
                .create_image_view(
                    &vk::ImageViewCreateInfo::default()
                        .image(image)
                        .view_type(if cube {
                            vk::ImageViewType::CUBE
                        } else {
                            vk::ImageViewType::TYPE_2D
                        })
                        .format(format)
                        .subresource_range(range(aspect, layers)),
                    None,
                )
                .map_err(vkr("vkCreateImageView"))?;
            Ok((image, memory, view))
        }
    }
}

pub(crate) fn range(aspect: vk::ImageAspectFlags, layers: u32) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: aspect,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: layers,
    }
}

pub(crate) fn barrier(
    image: vk::Image,
    aspect: vk::ImageAspectFlags,
    layers: u32,
    from: (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2),
    to: (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2),
) -> vk::ImageMemoryBarrier2<'static> {
    vk::ImageMemoryBarrier2::default()
        .old_layout(from.0)
        .src_stage_mask(from.1)
        .src_access_mask(from.2)
        .new_layout(to.0)
        .dst_stage_mask(to.1)
        .dst_access_mask(to.2)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(range(aspect, layers))
}

/// Records the copy of the whole colour image `image` (last written as a
/// colour attachment) into `buffer`, with the barriers before and after
/// (the host reads it).
///
/// # Safety
/// `cmd` is recording outside a rendering scope; the handles are live.
pub(crate) unsafe fn record_readback(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    buffer: vk::Buffer,
    (width, height): (u32, u32),
) {
    let color_out = (
        vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
        vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
    );
    let src = (
        vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        vk::PipelineStageFlags2::COPY,
        vk::AccessFlags2::TRANSFER_READ,
    );
    let aspect = vk::ImageAspectFlags::COLOR;
    // SAFETY: as the caller promises.
    unsafe {
        d.cmd_pipeline_barrier2(
            cmd,
            &vk::DependencyInfo::default()
                .image_memory_barriers(&[barrier(image, aspect, 1, color_out, src)]),
        );
        let region = vk::BufferImageCopy {
            image_subresource: vk::ImageSubresourceLayers {
                aspect_mask: aspect,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            },
            image_extent: vk::Extent3D {
                width,
                height,
                depth: 1,
            },
            ..Default::default()
        };
        d.cmd_copy_image_to_buffer(
            cmd,
            image,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            buffer,
            &[region],
        );
        let host = [vk::MemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COPY)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::HOST)
            .dst_access_mask(vk::AccessFlags2::HOST_READ)];
        d.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().memory_barriers(&host));
    }
}

/// The RGBA8 image in the host-visible `memory` (of a finished copy).
pub(crate) fn read_rgba8(
    d: &ash::Device,
    memory: vk::DeviceMemory,
    (width, height): (u32, u32),
) -> R<image::RgbaImage> {
    // SAFETY: the memory is host-visible and coherent, at least
    // width x height x 4 bytes, and no command writes it any more.
    unsafe {
        let ptr = d
            .map_memory(memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
            .map_err(vkr("vkMapMemory"))?;
        let bytes =
            std::slice::from_raw_parts(ptr as *const u8, (width * height * 4) as usize).to_vec();
        d.unmap_memory(memory);
        image::RgbaImage::from_raw(width, height, bytes).ok_or_else(|| "readback size".to_string())
    }
}

impl Gpu {
    /// A command pool on the queue's family (buffers reset one by one),
    /// one primary command buffer from it, and a fence.
    pub(crate) fn command_objects(&self) -> R<(vk::CommandPool, vk::CommandBuffer, vk::Fence)> {
        let d = &self.device;
        // SAFETY: plain creation calls on a live device; the caller
        // destroys the objects once the device is idle.
        unsafe {
            let pool = d
                .create_command_pool(
                    &vk::CommandPoolCreateInfo::default()
                        .queue_family_index(self.family)
                        .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER),
                    None,
                )
                .map_err(vkr("vkCreateCommandPool"))?;
            let cmd = d
                .allocate_command_buffers(
                    &vk::CommandBufferAllocateInfo::default()
                        .command_pool(pool)
                        .command_buffer_count(1),
                )
                .map_err(vkr("vkAllocateCommandBuffers"))?[0];
            let fence = d
                .create_fence(&vk::FenceCreateInfo::default(), None)
                .map_err(vkr("vkCreateFence"))?;
            Ok((pool, cmd, fence))
        }
    }

    /// The device's name.
    pub(crate) fn device_name(&self) -> String {
        // SAFETY: a live physical device of this instance.
        let props = unsafe { self.instance.get_physical_device_properties(self.physical) };
        props
            .device_name_as_c_str()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    }
}

/// A mesh's bytes as Lanterna uploads them: each vertex position, normal
/// and uv as little-endian f32s (32 bytes), the indices as u32s.
pub(crate) fn mesh_bytes(
    vertices: &[lanterna_passes::shapes::LitVertex],
    indices: &[u32],
) -> (Vec<u8>, Vec<u8>) {
    let v = vertices
        .iter()
        .flat_map(|v| {
            [
                v.position.x,
                v.position.y,
                v.position.z,
                v.normal.x,
                v.normal.y,
                v.normal.z,
                v.uv.x,
                v.uv.y,
            ]
        })
        .flat_map(f32::to_le_bytes)
        .collect();
    let i = indices.iter().flat_map(|i| i.to_le_bytes()).collect();
    (v, i)
}

/// An image's layout, stage and access, for [`barrier`].
pub(crate) type ImageState = (vk::ImageLayout, vk::PipelineStageFlags2, vk::AccessFlags2);

/// Nothing yet: contents undefined.
pub(crate) const UNDEFINED: ImageState = (
    vk::ImageLayout::UNDEFINED,
    vk::PipelineStageFlags2::NONE,
    vk::AccessFlags2::NONE,
);

/// A colour attachment being written (and blended).
pub(crate) const COLOR_OUT: ImageState = (
    vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
    vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
    vk::AccessFlags2::from_raw(
        vk::AccessFlags2::COLOR_ATTACHMENT_WRITE.as_raw()
            | vk::AccessFlags2::COLOR_ATTACHMENT_READ.as_raw(),
    ),
);

/// A depth attachment tested and written.
pub(crate) const DEPTH_RW: ImageState = (
    vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
    vk::PipelineStageFlags2::from_raw(
        vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS.as_raw()
            | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS.as_raw(),
    ),
    vk::AccessFlags2::from_raw(
        vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ.as_raw()
            | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw(),
    ),
);

/// The whole of a `width` × `height` target.
pub(crate) fn full_area(width: u32, height: u32) -> vk::Rect2D {
    vk::Rect2D {
        offset: vk::Offset2D::default(),
        extent: vk::Extent2D { width, height },
    }
}

/// Begins rendering into the colour and depth views over `area`: both
/// cleared (the colour to `clear`) or, with `None`, loaded; the depth
/// stored only when `store_depth`.
///
/// # Safety
/// `cmd` is recording outside a rendering scope; the views are live and in
/// their attachment layouts.
pub(crate) unsafe fn begin_rendering(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    (color, depth): (vk::ImageView, vk::ImageView),
    area: vk::Rect2D,
    clear: Option<[f32; 4]>,
    store_depth: bool,
) {
    let load = if clear.is_some() {
        vk::AttachmentLoadOp::CLEAR
    } else {
        vk::AttachmentLoadOp::LOAD
    };
    let color_att = [vk::RenderingAttachmentInfo::default()
        .image_view(color)
        .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(load)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(vk::ClearValue {
            color: vk::ClearColorValue {
                float32: clear.unwrap_or_default(),
            },
        })];
    let depth_att = vk::RenderingAttachmentInfo::default()
        .image_view(depth)
        .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
        .load_op(load)
        .store_op(if store_depth {
            vk::AttachmentStoreOp::STORE
        } else {
            vk::AttachmentStoreOp::DONT_CARE
        })
        .clear_value(vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue {
                depth: 1.0,
                stencil: 0,
            },
        });
    d.cmd_begin_rendering(
        cmd,
        &vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&color_att)
            .depth_attachment(&depth_att),
    );
}

/// Sets the viewport (depth 0..1) and scissor to `area`.
///
/// # Safety
/// `cmd` is recording.
pub(crate) unsafe fn set_viewport_and_scissor(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    area: vk::Rect2D,
) {
    d.cmd_set_viewport(
        cmd,
        0,
        &[vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: area.extent.width as f32,
            height: area.extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        }],
    );
    d.cmd_set_scissor(cmd, 0, &[area]);
}
