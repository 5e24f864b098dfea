//! The many-draws scene GPU-driven, hand-written against ash (issue 30's
//! twins): every object's 80 bytes a row of a host-visible storage buffer
//! written each frame, read by `many_draws_rows.vert` at
//! `gl_InstanceIndex`; N indirect commands written each frame and drawn by
//! one `vkCmdDrawIndexedIndirect`. With `cull`, the objects' bounding
//! spheres are written instead of the commands, and
//! `frustum_cull.comp.wgsl` writes the survivors' commands and count, drawn
//! by one `vkCmdDrawIndexedIndirectCount`: what Lanterna's
//! `Feed::Indirect` and `Feed::IndirectFrustum` do, with nothing between.

use std::ffi::CStr;
use std::time::{Duration, Instant};

use ash::vk;
use lanterna_passes::culling::{frustum_planes_of, CullObject};
use lanterna_passes::many_draws::{self, SIZE};
use lanterna_passes::shapes::cube;

use crate::gpu::{
    barrier, begin_rendering, full_area, mesh_bytes, read_rgba8, record_readback,
    set_viewport_and_scissor, vkr, Gpu, COLOR_OUT, DEPTH_RW, R, UNDEFINED,
};
use crate::pipeline::graphics_pipeline;
use crate::{ManyRun, Measured};

/// A host-visible buffer mapped for the whole run.
struct Mapped {
    buffer: vk::Buffer,
    memory: vk::DeviceMemory,
    ptr: *mut u8,
    size: usize,
}

impl Mapped {
    fn new(gpu: &Gpu, usage: vk::BufferUsageFlags, size: u64) -> R<Mapped> {
        let (buffer, memory) = gpu.buffer(usage, &[], size.max(4))?;
        // SAFETY: the memory is host-visible and not mapped elsewhere.
        let ptr = unsafe {
            gpu.device
                .map_memory(memory, 0, vk::WHOLE_SIZE, vk::MemoryMapFlags::empty())
        }
        .map_err(vkr("vkMapMemory"))? as *mut u8;
        Ok(Mapped {
            buffer,
            memory,
            ptr,
            size: size as usize,
        })
    }

    /// Writes `bytes` at `at`; the frame that read it last has finished.
    fn write(&self, at: usize, bytes: &[u8]) {
        assert!(at + bytes.len() <= self.size, "a write past the mapping");
        // SAFETY: the range lies in the mapping (checked above), and no
        // submission in flight reads it (each frame is waited for).
        unsafe { std::ptr::copy_nonoverlapping(bytes.as_ptr(), self.ptr.add(at), bytes.len()) };
    }

    fn destroy(self, d: &ash::Device) {
        // SAFETY: the device is idle; the buffer and memory are ours.
        unsafe {
            d.unmap_memory(self.memory);
            d.destroy_buffer(self.buffer, None);
            d.free_memory(self.memory, None);
        }
    }
}

/// One storage-buffer binding of stage `stage`.
fn storage(binding: u32, stage: vk::ShaderStageFlags) -> vk::DescriptorSetLayoutBinding<'static> {
    vk::DescriptorSetLayoutBinding::default()
        .binding(binding)
        .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
        .descriptor_count(1)
        .stage_flags(stage)
}

/// Writes of whole buffers into `set`, binding i the i-th buffer, of the
/// given descriptor types.
fn write_set(
    d: &ash::Device,
    set: vk::DescriptorSet,
    buffers: &[(vk::Buffer, vk::DescriptorType)],
) {
    let infos: Vec<[vk::DescriptorBufferInfo; 1]> = buffers
        .iter()
        .map(|(b, _)| {
            [vk::DescriptorBufferInfo {
                buffer: *b,
                offset: 0,
                range: vk::WHOLE_SIZE,
            }]
        })
        .collect();
    let writes: Vec<_> = buffers
        .iter()
        .zip(&infos)
        .enumerate()
        .map(|(i, ((_, ty), info))| {
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(i as u32)
                .descriptor_type(*ty)
                .buffer_info(info)
        })
        .collect();
    // SAFETY: the set and buffers are live; nothing uses the set yet.
    unsafe { d.update_descriptor_sets(&writes, &[]) };
}

/// The draw pipeline's and the culling pipeline's objects.
struct Pipelines {
    set_layouts: [vk::DescriptorSetLayout; 2],
    layouts: [vk::PipelineLayout; 2],
    pool: vk::DescriptorPool,
    sets: [vk::DescriptorSet; 2],
    modules: [vk::ShaderModule; 3],
    draw: vk::Pipeline,
    cull: vk::Pipeline,
}

impl Pipelines {
    /// # Safety
    /// `d` is a live device; the caller destroys what this makes.
    unsafe fn new(d: &ash::Device) -> R<Pipelines> {
        let draw_bindings = [
            vk::DescriptorSetLayoutBinding::default()
                .binding(0)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::VERTEX),
            storage(1, vk::ShaderStageFlags::VERTEX),
        ];
        let c = vk::ShaderStageFlags::COMPUTE;
        let cull_bindings = [storage(0, c), storage(1, c), storage(2, c)];
        let mut set_layouts = [vk::DescriptorSetLayout::null(); 2];
        for (i, b) in [&draw_bindings[..], &cull_bindings[..]]
            .into_iter()
            .enumerate()
        {
            set_layouts[i] = d
                .create_descriptor_set_layout(
                    &vk::DescriptorSetLayoutCreateInfo::default().bindings(b),
                    None,
                )
                .map_err(vkr("vkCreateDescriptorSetLayout"))?;
        }
        let push = [vk::PushConstantRange {
            stage_flags: c,
            offset: 0,
            size: 100,
        }];
        let draw_layout = d
            .create_pipeline_layout(
                &vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts[..1]),
                None,
            )
            .map_err(vkr("vkCreatePipelineLayout"))?;
        let cull_layout = d
            .create_pipeline_layout(
                &vk::PipelineLayoutCreateInfo::default()
                    .set_layouts(&set_layouts[1..])
                    .push_constant_ranges(&push),
                None,
            )
            .map_err(vkr("vkCreatePipelineLayout"))?;
        let sizes = [
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::UNIFORM_BUFFER,
                descriptor_count: 1,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::STORAGE_BUFFER,
                descriptor_count: 4,
            },
        ];
        let pool = d
            .create_descriptor_pool(
                &vk::DescriptorPoolCreateInfo::default()
                    .max_sets(2)
                    .pool_sizes(&sizes),
                None,
            )
            .map_err(vkr("vkCreateDescriptorPool"))?;
        let sets = d
            .allocate_descriptor_sets(
                &vk::DescriptorSetAllocateInfo::default()
                    .descriptor_pool(pool)
                    .set_layouts(&set_layouts),
            )
            .map_err(vkr("vkAllocateDescriptorSets"))?;
        let module = |words: &[u32]| {
            d.create_shader_module(&vk::ShaderModuleCreateInfo::default().code(words), None)
                .map_err(vkr("vkCreateShaderModule"))
        };
        let modules = [
            module(lanterna_shaders::MANY_DRAWS_ROWS_VERT)?,
            module(lanterna_shaders::MANY_DRAWS_FRAG)?,
            module(lanterna_shaders::FRUSTUM_CULL_COMP_WGSL)?,
        ];
        let main: &CStr = c"main";
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(modules[0])
                .name(main),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(modules[1])
                .name(main),
        ];
        let vbind = [vk::VertexInputBindingDescription {
            binding: 0,
            stride: 32,
            input_rate: vk::VertexInputRate::VERTEX,
        }];
        let attr = |location, offset| vk::VertexInputAttributeDescription {
            location,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset,
        };
        let vattr = [attr(0, 0), attr(1, 12)];
        let vinput = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&vbind)
            .vertex_attribute_descriptions(&vattr);
        let draw = graphics_pipeline(d, &stages, &vinput, draw_layout, vk::CullModeFlags::NONE)?;
        let cull_info = [vk::ComputePipelineCreateInfo::default()
            .stage(
                vk::PipelineShaderStageCreateInfo::default()
                    .stage(c)
                    .module(modules[2])
                    .name(main),
            )
            .layout(cull_layout)];
        let cull = d
            .create_compute_pipelines(vk::PipelineCache::null(), &cull_info, None)
            .map_err(|(_, e)| vkr("vkCreateComputePipelines")(e))?[0];
        Ok(Pipelines {
            set_layouts,
            layouts: [draw_layout, cull_layout],
            pool,
            sets: [sets[0], sets[1]],
            modules,
            draw,
            cull,
        })
    }

    /// # Safety
    /// The device is idle.
    unsafe fn destroy(&self, d: &ash::Device) {
        d.destroy_pipeline(self.draw, None);
        d.destroy_pipeline(self.cull, None);
        for m in self.modules {
            d.destroy_shader_module(m, None);
        }
        d.destroy_descriptor_pool(self.pool, None);
        for l in self.layouts {
            d.destroy_pipeline_layout(l, None);
        }
        for l in self.set_layouts {
            d.destroy_descriptor_set_layout(l, None);
        }
    }
}

/// Writes frame `frame_no`'s rows of `n` objects, and their commands
/// (or, with `cull`, their culling rows), and zeroes the count.
fn write_objects(
    (rows, input, count): (&Mapped, &Mapped, &Mapped),
    n: usize,
    frame_no: u64,
    (cull, slice): (bool, (u32, u32, i32)),
) {
    for i in 0..n {
        let o = many_draws::object(i, n, frame_no);
        rows.write(i * 80, bytemuck::bytes_of(&o));
        if cull {
            let (centre, radius) = many_draws::bounds(i, n);
            let c = CullObject::new(centre, radius, slice, i as u32);
            input.write(i * 32, bytemuck::bytes_of(&c));
        } else {
            let words = [slice.0, 1, 0, 0, i as u32];
            input.write(i * 20, bytemuck::cast_slice(&words));
        }
    }
    count.write(0, &0u32.to_le_bytes());
}

/// The culling dispatch over `n` objects, and the barrier that makes its
/// commands visible to the indirect draw.
///
/// # Safety
/// `cmd` is recording outside a rendering scope; the pipelines' sets are
/// written.
unsafe fn record_cull(d: &ash::Device, cmd: vk::CommandBuffer, p: &Pipelines, push: &[u8], n: u32) {
    d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, p.cull);
    d.cmd_bind_descriptor_sets(
        cmd,
        vk::PipelineBindPoint::COMPUTE,
        p.layouts[1],
        0,
        &p.sets[1..],
        &[],
    );
    d.cmd_push_constants(cmd, p.layouts[1], vk::ShaderStageFlags::COMPUTE, 0, push);
    d.cmd_dispatch(cmd, n.max(1).div_ceil(64), 1, 1);
    let after = [vk::MemoryBarrier2::default()
        .src_stage_mask(vk::PipelineStageFlags2::COMPUTE_SHADER)
        .src_access_mask(vk::AccessFlags2::SHADER_STORAGE_WRITE)
        .dst_stage_mask(vk::PipelineStageFlags2::DRAW_INDIRECT)
        .dst_access_mask(vk::AccessFlags2::INDIRECT_COMMAND_READ)];
    d.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().memory_barriers(&after));
}

/// The draw: the pipeline, its set and the cube bound, then one
/// multi-draw-indirect of `n` commands from `commands.0`, or (with a
/// count buffer) one indirect-count draw of at most `n`.
///
/// # Safety
/// `cmd` is recording inside a rendering scope; the buffers are live.
unsafe fn record_draw(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    p: &Pipelines,
    (vb, ib): (vk::Buffer, vk::Buffer),
    commands: (vk::Buffer, Option<vk::Buffer>),
    n: u32,
) {
    d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, p.draw);
    d.cmd_bind_descriptor_sets(
        cmd,
        vk::PipelineBindPoint::GRAPHICS,
        p.layouts[0],
        0,
        &p.sets[..1],
        &[],
    );
    d.cmd_bind_vertex_buffers(cmd, 0, &[vb], &[0]);
    d.cmd_bind_index_buffer(cmd, ib, 0, vk::IndexType::UINT32);
    match commands {
        (buffer, Some(count)) => d.cmd_draw_indexed_indirect_count(cmd, buffer, 0, count, 0, n, 20),
        (buffer, None) => d.cmd_draw_indexed_indirect(cmd, buffer, 0, n, 20),
    }
}

/// Renders `run.draws` objects GPU-driven (culled first when `cull`),
/// `run.frames` times after one warm-up frame, each frame submitted and
/// waited for.
pub fn run_many_indirect(started: Instant, run: &ManyRun, cull: bool) -> R<Measured> {
    let n = run.draws;
    let gpu = Gpu::with_indirect(true)?;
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
    let storage_indirect =
        vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::INDIRECT_BUFFER;
    let vb = make(vk::BufferUsageFlags::VERTEX_BUFFER, &vbytes, 0)?;
    let ib = make(vk::BufferUsageFlags::INDEX_BUFFER, &ibytes, 0)?;
    let camb = make(vk::BufferUsageFlags::UNIFORM_BUFFER, &camera, 0)?;
    let readb = make(
        vk::BufferUsageFlags::TRANSFER_DST,
        &[],
        u64::from(SIZE * SIZE * 4),
    )?;
    let culled = make(storage_indirect, &[], n.max(1) as u64 * 20)?;
    let rows = Mapped::new(&gpu, vk::BufferUsageFlags::STORAGE_BUFFER, n as u64 * 80)?;
    // The commands written on the CPU, or the culling pass's objects.
    let input = Mapped::new(
        &gpu,
        storage_indirect,
        n as u64 * if cull { 32 } else { 20 },
    )?;
    let count = Mapped::new(&gpu, storage_indirect, 4)?;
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
    let (cube_indices, planes) = (indices.len() as u32, frustum_planes_of(&run.view_proj));
    let mut push = Vec::with_capacity(112);
    for p in planes {
        push.extend(p.iter().flat_map(|f| f.to_le_bytes()));
    }
    push.extend((n as u32).to_le_bytes());
    // SAFETY: plain Vulkan calls on handles created here, with create infos
    // that outlive the calls; all work is waited for before anything is
    // destroyed.
    unsafe {
        let p = Pipelines::new(d)?;
        let (ub, sb) = (
            vk::DescriptorType::UNIFORM_BUFFER,
            vk::DescriptorType::STORAGE_BUFFER,
        );
        write_set(d, p.sets[0], &[(camb, ub), (rows.buffer, sb)]);
        write_set(
            d,
            p.sets[1],
            &[(input.buffer, sb), (culled, sb), (count.buffer, sb)],
        );
        let (cmd_pool, cmd, fence) = gpu.command_objects()?;
        let (none, color_out, depth_rw) = (UNDEFINED, COLOR_OUT, DEPTH_RW);
        let area = full_area(SIZE, SIZE);
        let slice = (cube_indices, 0, 0);
        let frame = |frame_no: u64, copy: bool, t: Instant| -> R<Duration> {
            write_objects((&rows, &input, &count), n, frame_no, (cull, slice));
            d.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())
                .map_err(vkr("vkResetCommandBuffer"))?;
            d.begin_command_buffer(
                cmd,
                &vk::CommandBufferBeginInfo::default()
                    .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
            )
            .map_err(vkr("vkBeginCommandBuffer"))?;
            if cull {
                record_cull(d, cmd, &p, &push, n as u32);
            }
            let before = [
                barrier(color.0, ca, 1, none, color_out),
                barrier(depth.0, da, 1, none, depth_rw),
            ];
            d.cmd_pipeline_barrier2(
                cmd,
                &vk::DependencyInfo::default().image_memory_barriers(&before),
            );
            begin_rendering(
                d,
                cmd,
                (color.2, depth.2),
                area,
                Some([0.05, 0.05, 0.08, 1.0]),
                false,
            );
            set_viewport_and_scissor(d, cmd, area);
            let commands = if cull {
                (culled, Some(count.buffer))
            } else {
                (input.buffer, None)
            };
            record_draw(d, cmd, &p, (vb, ib), commands, n as u32);
            d.cmd_end_rendering(cmd);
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
        frame(0, run.readback && run.frames == 0, Instant::now())?;
        let first_frame = started.elapsed();
        let (mut times, mut cpu) = (
            Vec::with_capacity(run.frames),
            Vec::with_capacity(run.frames),
        );
        for f in 1..=run.frames {
            let t = Instant::now();
            cpu.push(frame(f as u64, run.readback && f == run.frames, t)?);
            times.push(t.elapsed());
        }
        let image = if run.readback {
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
        p.destroy(d);
        for (img, mem, view) in [color, depth] {
            d.destroy_image_view(view, None);
            d.destroy_image(img, None);
            d.free_memory(mem, None);
        }
        for m in [rows, input, count] {
            m.destroy(d);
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
