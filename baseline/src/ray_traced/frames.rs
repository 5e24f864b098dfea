//! The twin's ray-query frames, of ambient occlusion or of shadows: the
//! G-buffer uploaded, the pass's pipeline and set written out as Lanterna
//! derives them, each frame one dispatch submitted and waited for.

use std::time::Instant;

use ash::vk;

use super::scene::{shadow_lights, shadow_scene_bytes, traced_texels, RtScene, TracedPass};
use super::structures::Twin;
use super::{RtMeasured, RtRun};
use crate::gpu::{barrier, vkr, R};

/// The frames of `run.pass` into `out`.
pub(super) fn traced_frames(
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
    // Occlusion: one R32F image; shadows: lights 0-3 and 4-7 in two
    // RGBA16F ones.
    let (out_format, texel, count) = match run.pass {
        TracedPass::Occlusion => (vk::Format::R32_SFLOAT, 4, 1),
        TracedPass::Shadows => (vk::Format::R16G16B16A16_SFLOAT, 8, 2),
    };
    let outputs = (0..count)
        .map(|_| gpu.image(out_format, n, n, 1, storage, false))
        .collect::<R<Vec<_>>>()?;
    let occlusion = outputs[0];
    let uniform = gpu.buffer(
        vk::BufferUsageFlags::UNIFORM_BUFFER,
        &shadow_scene_bytes(),
        0,
    )?;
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
        u64::from(n * n) * texel,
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
            let mut to_dst = vec![
                barrier(position.0, color, 1, undefined, dst),
                barrier(normal.0, color, 1, undefined, dst),
            ];
            to_dst.extend(
                outputs
                    .iter()
                    .map(|o| barrier(o.0, color, 1, undefined, general)),
            );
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
    let views: Vec<vk::ImageView> = outputs.iter().map(|o| o.2).collect();
    let objects = PassObjects::new(d, run.pass, tlas, (position.2, normal.2, &views), uniform.0)?;
    let mut push = Vec::with_capacity(64);
    match run.pass {
        TracedPass::Occlusion => {
            // size, strata, radius (unbounded), offset.
            for w in [n, n, run.strata] {
                push.extend_from_slice(&w.to_le_bytes());
            }
            for f in [f32::MAX, 0.0, 0.0] {
                push.extend_from_slice(&f.to_le_bytes());
            }
        }
        TracedPass::Shadows => {
            // size, strata, a pad, offset, a pad, the radii.
            for w in [n, n, run.strata, 0] {
                push.extend_from_slice(&w.to_le_bytes());
            }
            for f in [0.0f32; 4].into_iter().chain(shadow_lights().1) {
                push.extend_from_slice(&f.to_le_bytes());
            }
        }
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
        // SAFETY: host-visible coherent memory of n² texels, written by
        // the finished copy.
        unsafe {
            let ptr = d
                .map_memory(rm, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
                .map_err(vkr("vkMapMemory"))?;
            let bytes =
                std::slice::from_raw_parts(ptr as *const u8, (u64::from(n * n) * texel) as usize);
            out.traced = traced_texels(run.pass, bytes);
            d.unmap_memory(rm);
        }
        Ok(())
    })();
    // SAFETY: every submission was waited for.
    unsafe {
        d.device_wait_idle().map_err(vkr("vkDeviceWaitIdle"))?;
        objects.destroy(d);
        for (image, memory, view) in [position, normal].into_iter().chain(outputs) {
            d.destroy_image_view(view, None);
            d.destroy_image(image, None);
            d.free_memory(memory, None);
        }
        for (b, m) in [(pb, pm), (nb, nm), (rb, rm), uniform] {
            d.destroy_buffer(b, None);
            d.free_memory(m, None);
        }
    }
    result
}

/// A ray-query pass's pipeline and set, written out as Lanterna derives
/// them: set 0 = the top level (0), the two G-buffer textures (1, 2), the
/// first output storage image (3); for shadows also the scene uniform (4)
/// and the second output (5); 24 bytes of push constants for occlusion, 64
/// for shadows.
struct PassObjects {
    module: vk::ShaderModule,
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
    pipeline: vk::Pipeline,
}

impl PassObjects {
    fn new(
        d: &ash::Device,
        pass: TracedPass,
        tlas: vk::AccelerationStructureKHR,
        (position, normal, outputs): (vk::ImageView, vk::ImageView, &[vk::ImageView]),
        uniform: vk::Buffer,
    ) -> R<Self> {
        use vk::DescriptorType as T;
        let binding = |b: u32, ty| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(b)
                .descriptor_type(ty)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::COMPUTE)
        };
        let shadows = pass == TracedPass::Shadows;
        let mut bindings = vec![
            binding(0, T::ACCELERATION_STRUCTURE_KHR),
            binding(1, T::SAMPLED_IMAGE),
            binding(2, T::SAMPLED_IMAGE),
            binding(3, T::STORAGE_IMAGE),
        ];
        if shadows {
            bindings.push(binding(4, T::UNIFORM_BUFFER));
            bindings.push(binding(5, T::STORAGE_IMAGE));
        }
        let (words, push_size) = if shadows {
            (lanterna_shaders::RAY_TRACED_SHADOWS_COMP_WGSL, 64)
        } else {
            (lanterna_shaders::RAY_TRACED_OCCLUSION_COMP_WGSL, 24)
        };
        // SAFETY: plain creation calls with infos that outlive them; the
        // handles are destroyed by `destroy` once the device idles.
        unsafe {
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
                .size(push_size)];
            let layouts = [set_layout];
            let layout = d
                .create_pipeline_layout(
                    &vk::PipelineLayoutCreateInfo::default()
                        .set_layouts(&layouts)
                        .push_constant_ranges(&push),
                    None,
                )
                .map_err(vkr("vkCreatePipelineLayout"))?;
            let size = |ty, n| vk::DescriptorPoolSize::default().ty(ty).descriptor_count(n);
            let sizes = [
                size(T::ACCELERATION_STRUCTURE_KHR, 1),
                size(T::SAMPLED_IMAGE, 2),
                size(T::STORAGE_IMAGE, 2),
                size(T::UNIFORM_BUFFER, 1),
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
            let images: Vec<(u32, T, [vk::DescriptorImageInfo; 1])> = [
                (
                    1,
                    T::SAMPLED_IMAGE,
                    image(position, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL),
                ),
                (
                    2,
                    T::SAMPLED_IMAGE,
                    image(normal, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL),
                ),
                (
                    3,
                    T::STORAGE_IMAGE,
                    image(outputs[0], vk::ImageLayout::GENERAL),
                ),
            ]
            .into_iter()
            .chain(
                outputs
                    .get(1)
                    .map(|&v| (5, T::STORAGE_IMAGE, image(v, vk::ImageLayout::GENERAL))),
            )
            .collect();
            let buffer = [vk::DescriptorBufferInfo::default()
                .buffer(uniform)
                .range(vk::WHOLE_SIZE)];
            let mut writes = vec![vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(0)
                .descriptor_count(1)
                .descriptor_type(T::ACCELERATION_STRUCTURE_KHR)
                .push_next(&mut as_write)];
            for (b, ty, info) in &images {
                writes.push(
                    vk::WriteDescriptorSet::default()
                        .dst_set(set)
                        .dst_binding(*b)
                        .descriptor_type(*ty)
                        .image_info(info),
                );
            }
            if shadows {
                writes.push(
                    vk::WriteDescriptorSet::default()
                        .dst_set(set)
                        .dst_binding(4)
                        .descriptor_type(T::UNIFORM_BUFFER)
                        .buffer_info(&buffer),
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
            Ok(PassObjects {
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
