//! The benchmark baseline: docs/scenes.md's lit-spheres written directly against
//! ash — the same SPIR-V, the same vertex, index, instance and uniform
//! bytes as Lanterna's path, and nothing of Lanterna's Vulkan layer in
//! between (its crates only supply the CPU-side data). `lanterna bench
//! lit-spheres --baseline raw-ash` runs it; `ci/bench lit-spheres` compares.
//!
//! Every `unsafe` block here is a raw Vulkan call, as in any hand-written
//! renderer; this crate exists only to measure against.

use std::time::{Duration, Instant};

use ash::vk;
use lanterna_passes::lighting::{MaterialUniform, SceneUniform};
use lanterna_passes::lit_spheres;
use lanterna_passes::shapes::uv_sphere;

const W: u32 = 1920;
const H: u32 = 1080;

/// What a baseline run measured.
#[derive(Debug, Clone)]
pub struct Measured {
    /// Device name.
    pub device: String,
    /// From `started` to the end of the warm-up frame.
    pub first_frame: Duration,
    /// Per-frame wall times.
    pub frames: Vec<Duration>,
    /// The last frame, when asked for.
    pub image: Option<image::RgbaImage>,
    /// Per frame, the CPU time from its first write to its submission
    /// returning (many-draws only).
    pub cpu: Vec<Duration>,
}

/// One many-draws run of a raw-ash twin.
#[derive(Debug, Clone, Copy)]
pub struct ManyRun {
    /// Objects a frame.
    pub draws: usize,
    /// Passes the per-draw twin spreads them over.
    pub passes: usize,
    /// Timed frames after the warm-up.
    pub frames: usize,
    /// Read the last frame back.
    pub readback: bool,
    /// The camera's view-projection, column-major.
    pub view_proj: [f32; 16],
}

mod gpu;
mod many_draws;
mod many_indirect;
mod pipeline;
mod ray_traced;

pub use many_draws::run_many_draws;
pub use many_indirect::run_many_indirect;
pub use ray_traced::{
    refit_pose, rt_scene, run_rt, shadow_lights, shadow_scene_bytes, traced_texels, RtMeasured,
    RtRun, RtScene, TracedPass,
};

use gpu::{barrier, mesh_bytes, range, read_rgba8, record_readback, vkr, Gpu, R};
use pipeline::Objects;

/// Renders lit-spheres `frames` times after one warm-up frame, each frame
/// submitted and waited for; reads the last one back when `readback`. With
/// `specialized`, it draws with the variant Lanterna compiles for the scene
/// (lanterna-passes' `forward_spirv`, the same SPIR-V), else with the
/// generic forward shaders.
pub fn run_lit_spheres(
    started: Instant,
    frames: usize,
    readback: bool,
    specialized: bool,
) -> R<Measured> {
    let shaders: (Vec<u32>, Vec<u32>) = if specialized {
        let (light, ambient, material) = (
            lit_spheres::light(),
            lit_spheres::ambient(),
            lit_spheres::material(),
        );
        lanterna_passes::lighting::variant::forward_spirv(
            // The grid's instances are offsets alone, as Lanterna's variant
            // is told.
            &lanterna_passes::lighting::variant::VariantDesc::forward(
                &[light],
                &ambient,
                &material,
            )
            .translated(true),
        )
        .map_err(|e| e.to_string())?
    } else {
        (
            lanterna_shaders::FORWARD_VERT.to_vec(),
            lanterna_shaders::FORWARD_FRAG.to_vec(),
        )
    };
    let gpu = Gpu::new()?;
    let d = &gpu.device;
    // Data: exactly the bytes Lanterna's path uploads.
    let (vertices, indices) = uv_sphere(lit_spheres::RADIUS, 64, 32);
    let (vbytes, ibytes) = mesh_bytes(&vertices, &indices);
    let inst: Vec<u8> = lit_spheres::offsets()
        .iter()
        // offset, scale 1, the identity rotation (x, y, z, w)
        .flat_map(|o| [o.x, o.y, o.z, 1.0, 0.0, 0.0, 0.0, 1.0])
        .flat_map(f32::to_le_bytes)
        .collect();
    let scene = SceneUniform::new(
        lit_spheres::view_proj(W, H),
        lit_spheres::EYE,
        &[lit_spheres::light()],
        &lit_spheres::ambient(),
    )
    .map_err(|e| e.to_string())?;
    let material = MaterialUniform::from(&lit_spheres::material());
    let mut owned_buffers = Vec::new();
    let mut make = |usage, data: &[u8], size| -> R<vk::Buffer> {
        let (b, m) = gpu.buffer(usage, data, size)?;
        owned_buffers.push((b, m));
        Ok(b)
    };
    let vb = make(vk::BufferUsageFlags::VERTEX_BUFFER, &vbytes, 0)?;
    let ib = make(vk::BufferUsageFlags::INDEX_BUFFER, &ibytes, 0)?;
    let instb = make(vk::BufferUsageFlags::VERTEX_BUFFER, &inst, 0)?;
    let sceneb = make(
        vk::BufferUsageFlags::UNIFORM_BUFFER,
        bytemuck::bytes_of(&scene),
        0,
    )?;
    let matb = make(
        vk::BufferUsageFlags::UNIFORM_BUFFER,
        bytemuck::bytes_of(&material),
        0,
    )?;
    let readb = make(vk::BufferUsageFlags::TRANSFER_DST, &[], (W * H * 4) as u64)?;
    let color = gpu.image(
        vk::Format::R8G8B8A8_UNORM,
        W,
        H,
        1,
        vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
        false,
    )?;
    let depth = gpu.image(
        vk::Format::D32_SFLOAT,
        W,
        H,
        1,
        vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
        false,
    )?;
    let cube = gpu.image(
        vk::Format::R8G8B8A8_UNORM,
        1,
        1,
        6,
        vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
        true,
    )?;
    let color_aspect = vk::ImageAspectFlags::COLOR;
    let depth_aspect = vk::ImageAspectFlags::DEPTH;

    let objects = Objects::new(
        d,
        sceneb,
        matb,
        cube.2,
        (&shaders.0, &shaders.1),
        specialized,
    )?;
    // SAFETY: every call below is a plain Vulkan call on handles created
    // above, with create infos that outlive the calls; all work is waited
    // for before anything is destroyed.
    unsafe {
        let (layout, set, pipeline) = (objects.layout, objects.set, objects.pipeline);

        let (cmd_pool, cmd, fence) = gpu.command_objects()?;

        let submit_wait = || -> R<()> {
            let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
            let submit = [vk::SubmitInfo2::default().command_buffer_infos(&cmds)];
            d.queue_submit2(gpu.queue, &submit, fence)
                .map_err(vkr("vkQueueSubmit2"))?;
            d.wait_for_fences(&[fence], true, u64::MAX)
                .map_err(vkr("vkWaitForFences"))?;
            d.reset_fences(&[fence]).map_err(vkr("vkResetFences"))
        };
        let none = (
            vk::ImageLayout::UNDEFINED,
            vk::PipelineStageFlags2::NONE,
            vk::AccessFlags2::NONE,
        );

        // The black cube, once.
        d.begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default())
            .map_err(vkr("vkBeginCommandBuffer"))?;
        let dst = (
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            vk::PipelineStageFlags2::CLEAR,
            vk::AccessFlags2::TRANSFER_WRITE,
        );
        let read = (
            vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            vk::PipelineStageFlags2::FRAGMENT_SHADER,
            vk::AccessFlags2::SHADER_SAMPLED_READ,
        );
        d.cmd_pipeline_barrier2(
            cmd,
            &vk::DependencyInfo::default().image_memory_barriers(&[barrier(
                cube.0,
                color_aspect,
                6,
                none,
                dst,
            )]),
        );
        d.cmd_clear_color_image(
            cmd,
            cube.0,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &vk::ClearColorValue {
                float32: [0.0, 0.0, 0.0, 1.0],
            },
            &[range(color_aspect, 6)],
        );
        d.cmd_pipeline_barrier2(
            cmd,
            &vk::DependencyInfo::default().image_memory_barriers(&[barrier(
                cube.0,
                color_aspect,
                6,
                dst,
                read,
            )]),
        );
        d.end_command_buffer(cmd)
            .map_err(vkr("vkEndCommandBuffer"))?;
        submit_wait()?;

        let color_out = (
            vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
            vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
        );
        let depth_rw = (
            vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
            vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS
                | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS,
            vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ
                | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE,
        );
        let frame = |copy: bool| -> R<()> {
            d.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())
                .map_err(vkr("vkResetCommandBuffer"))?;
            d.begin_command_buffer(
                cmd,
                &vk::CommandBufferBeginInfo::default()
                    .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
            )
            .map_err(vkr("vkBeginCommandBuffer"))?;
            let before = [
                barrier(color.0, color_aspect, 1, none, color_out),
                barrier(depth.0, depth_aspect, 1, none, depth_rw),
            ];
            d.cmd_pipeline_barrier2(
                cmd,
                &vk::DependencyInfo::default().image_memory_barriers(&before),
            );
            let color_att = [vk::RenderingAttachmentInfo::default()
                .image_view(color.2)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::STORE)
                .clear_value(vk::ClearValue {
                    color: vk::ClearColorValue {
                        float32: [0.0, 0.0, 0.0, 1.0],
                    },
                })];
            let depth_att = vk::RenderingAttachmentInfo::default()
                .image_view(depth.2)
                .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::DONT_CARE)
                .clear_value(vk::ClearValue {
                    depth_stencil: vk::ClearDepthStencilValue {
                        depth: 1.0,
                        stencil: 0,
                    },
                });
            let area = vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent: vk::Extent2D {
                    width: W,
                    height: H,
                },
            };
            d.cmd_begin_rendering(
                cmd,
                &vk::RenderingInfo::default()
                    .render_area(area)
                    .layer_count(1)
                    .color_attachments(&color_att)
                    .depth_attachment(&depth_att),
            );
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
            d.cmd_set_viewport(
                cmd,
                0,
                &[vk::Viewport {
                    x: 0.0,
                    y: 0.0,
                    width: W as f32,
                    height: H as f32,
                    min_depth: 0.0,
                    max_depth: 1.0,
                }],
            );
            d.cmd_set_scissor(cmd, 0, &[area]);
            d.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                layout,
                0,
                &[set],
                &[],
            );
            d.cmd_bind_vertex_buffers(cmd, 0, &[vb, instb], &[0, 0]);
            d.cmd_bind_index_buffer(cmd, ib, 0, vk::IndexType::UINT32);
            d.cmd_draw_indexed(cmd, indices.len() as u32, 100, 0, 0, 0);
            d.cmd_end_rendering(cmd);
            if copy {
                record_readback(d, cmd, color.0, readb, (W, H));
            }
            d.end_command_buffer(cmd)
                .map_err(vkr("vkEndCommandBuffer"))?;
            submit_wait()
        };

        frame(false)?;
        let first_frame = started.elapsed();
        let mut times = Vec::with_capacity(frames);
        for _ in 0..frames {
            let t = Instant::now();
            frame(false)?;
            times.push(t.elapsed());
        }
        let image = if readback {
            frame(true)?;
            let mem = owned_buffers
                .iter()
                .find(|(b, _)| *b == readb)
                .map(|(_, m)| *m)
                .ok_or("readback buffer")?;
            Some(read_rgba8(d, mem, (W, H))?)
        } else {
            None
        };
        let device_name = gpu.device_name();

        d.device_wait_idle().map_err(vkr("vkDeviceWaitIdle"))?;
        d.destroy_fence(fence, None);
        d.destroy_command_pool(cmd_pool, None);
        objects.destroy(d);
        for (img, mem, view) in [color, depth, cube] {
            d.destroy_image_view(view, None);
            d.destroy_image(img, None);
            d.free_memory(mem, None);
        }
        for (b, m) in owned_buffers {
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
            cpu: Vec::new(),
        })
    }
}
