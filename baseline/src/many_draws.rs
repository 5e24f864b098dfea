//! The many-draws scene (lanterna-passes' `many_draws`) hand-written
//! against ash: one pipeline, one camera set, the cube's buffers bound
//! once a pass, then per draw its 80 bytes of push constants (vertex stage
//! only) and `vkCmdDrawIndexed`; the same SPIR-V, objects and passes as
//! Lanterna's path, with the barrier between passes Lanterna's graph
//! places.

use std::ffi::CStr;
use std::time::{Duration, Instant};

use ash::vk;
use lanterna_passes::many_draws::{self, SIZE};
use lanterna_passes::shapes::cube;

use crate::gpu::{
    barrier, begin_rendering, full_area, mesh_bytes, read_rgba8, record_readback,
    set_viewport_and_scissor, vkr, Gpu, COLOR_OUT, DEPTH_RW, R, UNDEFINED,
};
use crate::pipeline::graphics_pipeline;
use crate::Measured;

/// Renders `n` draws over `passes` passes, `frames` times after one
/// warm-up frame, each frame submitted and waited for; reads the last
/// frame back when `readback`.
pub fn run_many_draws(started: Instant, run: &crate::ManyRun) -> R<Measured> {
    let (n, passes, frames, readback) = (run.draws, run.passes, run.frames, run.readback);
    let gpu = Gpu::new()?;
    let d = &gpu.device;
    let (vertices, indices) = cube(1.0);
    let (vbytes, ibytes) = mesh_bytes(&vertices, &indices);
    let camera: Vec<u8> = run.view_proj.iter().flat_map(|f| f.to_le_bytes()).collect();
    let mut owned = Vec::new();
    let mut make = |usage, data: &[u8], size| -> R<vk::Buffer> {
        let (b, m) = gpu.buffer(usage, data, size)?;
        owned.push((b, m));
        Ok(b)
    };
    let vb = make(vk::BufferUsageFlags::VERTEX_BUFFER, &vbytes, 0)?;
    let ib = make(vk::BufferUsageFlags::INDEX_BUFFER, &ibytes, 0)?;
    let camb = make(vk::BufferUsageFlags::UNIFORM_BUFFER, &camera, 0)?;
    let readb = make(
        vk::BufferUsageFlags::TRANSFER_DST,
        &[],
        (SIZE * SIZE * 4) as u64,
    )?;
    let color = gpu.image(
        vk::Format::R8G8B8A8_UNORM,
        SIZE,
        SIZE,
        1,
        vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
        false,
    )?;
    let depth = gpu.image(
        vk::Format::D32_SFLOAT,
        SIZE,
        SIZE,
        1,
        vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
        false,
    )?;
    let (ca, da) = (vk::ImageAspectFlags::COLOR, vk::ImageAspectFlags::DEPTH);
    let passes = passes.max(1);
    // SAFETY: plain Vulkan calls on handles created here, with create infos
    // that outlive the calls; all work is waited for before anything is
    // destroyed.
    unsafe {
        let ubo = [vk::DescriptorSetLayoutBinding::default()
            .binding(0)
            .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
            .descriptor_count(1)
            .stage_flags(vk::ShaderStageFlags::VERTEX)];
        let set_layout = d
            .create_descriptor_set_layout(
                &vk::DescriptorSetLayoutCreateInfo::default().bindings(&ubo),
                None,
            )
            .map_err(vkr("vkCreateDescriptorSetLayout"))?;
        let push = [vk::PushConstantRange {
            stage_flags: vk::ShaderStageFlags::VERTEX,
            offset: 0,
            size: 80,
        }];
        let layouts = [set_layout];
        let layout = d
            .create_pipeline_layout(
                &vk::PipelineLayoutCreateInfo::default()
                    .set_layouts(&layouts)
                    .push_constant_ranges(&push),
                None,
            )
            .map_err(vkr("vkCreatePipelineLayout"))?;
        let sizes = [vk::DescriptorPoolSize {
            ty: vk::DescriptorType::UNIFORM_BUFFER,
            descriptor_count: 1,
        }];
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
        let info = [vk::DescriptorBufferInfo {
            buffer: camb,
            offset: 0,
            range: vk::WHOLE_SIZE,
        }];
        d.update_descriptor_sets(
            &[vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(0)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .buffer_info(&info)],
            &[],
        );
        let vs = d
            .create_shader_module(
                &vk::ShaderModuleCreateInfo::default().code(lanterna_shaders::MANY_DRAWS_VERT),
                None,
            )
            .map_err(vkr("vkCreateShaderModule"))?;
        let fs = d
            .create_shader_module(
                &vk::ShaderModuleCreateInfo::default().code(lanterna_shaders::MANY_DRAWS_FRAG),
                None,
            )
            .map_err(vkr("vkCreateShaderModule"))?;
        let main: &CStr = c"main";
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(vs)
                .name(main),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(fs)
                .name(main),
        ];
        let vbind = [vk::VertexInputBindingDescription {
            binding: 0,
            stride: 32,
            input_rate: vk::VertexInputRate::VERTEX,
        }];
        let vattr = [
            vk::VertexInputAttributeDescription {
                location: 0,
                binding: 0,
                format: vk::Format::R32G32B32_SFLOAT,
                offset: 0,
            },
            vk::VertexInputAttributeDescription {
                location: 1,
                binding: 0,
                format: vk::Format::R32G32B32_SFLOAT,
                offset: 12,
            },
        ];
        let vinput = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&vbind)
            .vertex_attribute_descriptions(&vattr);
        let pipeline = graphics_pipeline(d, &stages, &vinput, layout, vk::CullModeFlags::NONE)?;

        let (cmd_pool, cmd, fence) = gpu.command_objects()?;

        let (none, color_out, depth_rw) = (UNDEFINED, COLOR_OUT, DEPTH_RW);
        let area = full_area(SIZE, SIZE);
        // Frame 0 is the warm-up, 1..=frames the timed ones (as Lanterna's
        // path numbers them), the last one read back when asked.
        let frame = |frame_no: u64, copy: bool, t: Instant| -> R<Duration> {
            d.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())
                .map_err(vkr("vkResetCommandBuffer"))?;
            d.begin_command_buffer(
                cmd,
                &vk::CommandBufferBeginInfo::default()
                    .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
            )
            .map_err(vkr("vkBeginCommandBuffer"))?;
            let before = [
                barrier(color.0, ca, 1, none, color_out),
                barrier(depth.0, da, 1, none, depth_rw),
            ];
            d.cmd_pipeline_barrier2(
                cmd,
                &vk::DependencyInfo::default().image_memory_barriers(&before),
            );
            for p in 0..passes {
                if p > 0 {
                    let between = [
                        barrier(color.0, ca, 1, color_out, color_out),
                        barrier(depth.0, da, 1, depth_rw, depth_rw),
                    ];
                    d.cmd_pipeline_barrier2(
                        cmd,
                        &vk::DependencyInfo::default().image_memory_barriers(&between),
                    );
                }
                let clear = (p == 0).then_some([0.05, 0.05, 0.08, 1.0]);
                begin_rendering(d, cmd, (color.2, depth.2), area, clear, p + 1 < passes);
                if p == 0 {
                    set_viewport_and_scissor(d, cmd, area);
                    d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
                    d.cmd_bind_descriptor_sets(
                        cmd,
                        vk::PipelineBindPoint::GRAPHICS,
                        layout,
                        0,
                        &[set],
                        &[],
                    );
                    d.cmd_bind_vertex_buffers(cmd, 0, &[vb], &[0]);
                    d.cmd_bind_index_buffer(cmd, ib, 0, vk::IndexType::UINT32);
                }
                let (first, last) = many_draws::pass_range(p, passes, n);
                for i in first..last {
                    let o = many_draws::object(i, n, frame_no);
                    d.cmd_push_constants(
                        cmd,
                        layout,
                        vk::ShaderStageFlags::VERTEX,
                        0,
                        bytemuck::bytes_of(&o),
                    );
                    d.cmd_draw_indexed(cmd, indices.len() as u32, 1, 0, 0, 0);
                }
                d.cmd_end_rendering(cmd);
            }
            if copy {
                record_readback(d, cmd, color.0, readb, (SIZE, SIZE));
            }
            d.end_command_buffer(cmd)
                .map_err(vkr("vkEndCommandBuffer"))?;
            let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
            let submit = [vk::SubmitInfo2::default().command_buffer_infos(&cmds)];
            // The CPU time to build and record ends at the submission (the
            // device's work, on lavapipe the same cores', is not counted).
            let submitted = t.elapsed();
            d.queue_submit2(gpu.queue, &submit, fence)
                .map_err(vkr("vkQueueSubmit2"))?;
            d.wait_for_fences(&[fence], true, u64::MAX)
                .map_err(vkr("vkWaitForFences"))?;
            d.reset_fences(&[fence]).map_err(vkr("vkResetFences"))?;
            Ok(submitted)
        };
        frame(0, readback && frames == 0, Instant::now())?;
        let first_frame = started.elapsed();
        let mut times: Vec<Duration> = Vec::with_capacity(frames);
        let mut cpu = Vec::with_capacity(frames);
        for f in 1..=frames {
            let t = Instant::now();
            cpu.push(frame(f as u64, readback && f == frames, t)?);
            times.push(t.elapsed());
        }
        let image = if readback {
            let mem = owned
                .iter()
                .find(|(b, _)| *b == readb)
                .map(|(_, m)| *m)
                .ok_or("readback buffer")?;
            Some(read_rgba8(d, mem, (SIZE, SIZE))?)
        } else {
            None
        };
        let device_name = gpu.device_name();
        d.device_wait_idle().map_err(vkr("vkDeviceWaitIdle"))?;
        d.destroy_fence(fence, None);
        d.destroy_command_pool(cmd_pool, None);
        d.destroy_pipeline(pipeline, None);
        d.destroy_shader_module(vs, None);
        d.destroy_shader_module(fs, None);
        d.destroy_descriptor_pool(pool, None);
        d.destroy_pipeline_layout(layout, None);
        d.destroy_descriptor_set_layout(set_layout, None);
        for (img, mem, view) in [color, depth] {
            d.destroy_image_view(view, None);
            d.destroy_image(img, None);
            d.free_memory(mem, None);
        }
        for (b, m) in owned {
            d.destroy_buffer(b, None);
            d.free_memory(m, None);
        }
        d.destroy_device(None);
        gpu.instance.destroy_instance(None);
        Ok(Measured {
            device: device_name,
            first_frame,
            frames: times,
            image,
            cpu,
        })
    }
}
