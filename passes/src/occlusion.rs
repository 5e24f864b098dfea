//! Two-phase occlusion culling on the GPU (issue 30), as Bevy 0.16 and
//! Nanite do it:
//!
//! 1. [`OcclusionCulling::early`]: the objects visible last frame (and in
//!    the view now) become indirect commands; the application draws them
//!    ([`Culled::draw`]), clearing colour and depth.
//! 2. [`OcclusionCulling::late`]: a depth pyramid is built from that depth
//!    (each level's texel the farthest depth under it), every object in
//!    the view is tested against it, and the ones visible now that phase
//!    one did not draw become the second draw's commands (loading colour
//!    and depth). The test's results are next frame's "visible last
//!    frame", kept in an [`OcclusionState`] that outlives the frame.
//!
//! Conservative: an object is left out only when phase one's depth, which
//! real geometry wrote, is nearer than all of it, so the picture is the
//! unculled one. The first frame draws everything in phase two.

use bytemuck::{Pod, Zeroable};
use lanterna::glam::Mat4;
use lanterna::graph::{BufferHandle, Dispatch, ImageHandle, ImageInfo, RenderGraph};
use lanterna::{vk, Buffer, ComputePipeline, Context, ResourceState, Result, ShaderModule};

use crate::culling::{frustum_planes, Culled, COMMAND_BYTES};
use crate::mip_chain::full_levels;

/// The culling passes' parameters (a uniform block).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct Params {
    view_proj: [f32; 16],
    planes: [[f32; 4]; 6],
    depth_size: [u32; 2],
    count: u32,
    levels: u32,
}

/// Which objects were visible last frame: one `u32` an object, on the
/// device, kept across frames (like a history image).
#[derive(Debug)]
pub struct OcclusionState {
    visible: Buffer,
    capacity: u32,
}

impl OcclusionState {
    /// Room for `capacity` objects, none visible yet.
    pub fn new(ctx: &Context, capacity: u32) -> Result<Self> {
        let bytes = u64::from(capacity.max(1)) * 4;
        let visible = ctx.upload_buffer(
            "visible last frame",
            &vec![0u8; bytes as usize],
            vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_SRC,
        )?;
        Ok(OcclusionState {
            visible,
            capacity: capacity.max(1),
        })
    }

    /// How many objects it has room for.
    pub fn capacity(&self) -> u32 {
        self.capacity
    }

    /// Which objects the last frame's phase two saw (copied back from the
    /// device: for tests and tools, not for every frame).
    pub fn visible(&self, ctx: &Context) -> Result<Vec<bool>> {
        let readback = Buffer::new(
            ctx,
            &lanterna::BufferDesc {
                name: "visible (readback)",
                size: self.visible.size(),
                usage: vk::BufferUsageFlags::TRANSFER_DST,
                location: lanterna::MemoryLocation::GpuToCpu,
            },
        )?;
        ctx.submit(|rec| {
            rec.memory_barrier(
                vk::PipelineStageFlags2::ALL_COMMANDS,
                vk::AccessFlags2::MEMORY_WRITE,
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_READ,
            );
            rec.copy_region(&self.visible, &readback, (0, 0, self.visible.size()))?;
            rec.memory_barrier(
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_WRITE,
                vk::PipelineStageFlags2::HOST,
                vk::AccessFlags2::HOST_READ,
            );
            Ok(())
        })?;
        let bytes = readback.read()?;
        Ok(bytes.chunks_exact(4).map(|w| w != [0, 0, 0, 0]).collect())
    }
}

/// The two phases' handles between [`OcclusionCulling::early`] and
/// [`OcclusionCulling::late`].
#[derive(Debug, Clone, Copy)]
pub struct EarlyPhase {
    /// Phase one's commands, for the first draw.
    pub culled: Culled,
    visible: BufferHandle,
    objects: BufferHandle,
    params: BufferHandle,
    count: u32,
}

/// The pipelines of the culling and pyramid passes, made once.
#[derive(Debug)]
pub struct OcclusionCulling {
    early: ComputePipeline,
    late: ComputePipeline,
    first_level: ComputePipeline,
    next_level: ComputePipeline,
    _shaders: [ShaderModule; 4],
}

impl OcclusionCulling {
    /// Builds the four compute pipelines.
    pub fn new(ctx: &Context) -> Result<Self> {
        let shader = |name: &str, words: &[u32]| ShaderModule::new(ctx, name, words);
        let shaders = [
            shader(
                "occlusion_early.comp.wgsl",
                lanterna_shaders::OCCLUSION_EARLY_COMP_WGSL,
            )?,
            shader(
                "occlusion_late.comp.wgsl",
                lanterna_shaders::OCCLUSION_LATE_COMP_WGSL,
            )?,
            shader(
                "depth_pyramid_first.comp.wgsl",
                lanterna_shaders::DEPTH_PYRAMID_FIRST_COMP_WGSL,
            )?,
            shader(
                "depth_pyramid.comp.wgsl",
                lanterna_shaders::DEPTH_PYRAMID_COMP_WGSL,
            )?,
        ];
        Ok(OcclusionCulling {
            early: ComputePipeline::new(ctx, "occlusion early", &shaders[0])?,
            late: ComputePipeline::new(ctx, "occlusion late", &shaders[1])?,
            first_level: ComputePipeline::new(ctx, "depth pyramid level 0", &shaders[2])?,
            next_level: ComputePipeline::new(ctx, "depth pyramid", &shaders[3])?,
            _shaders: shaders,
        })
    }

    /// Phase one: the commands of the first `count` [`CullObject`](crate::culling::CullObject)s
    /// of `objects` that were visible last frame (by `state`) and are in the
    /// view of `view_proj` now. `depth_size` is the depth image's.
    pub fn early<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        state: &'a OcclusionState,
        (objects, count): (BufferHandle, u32),
        view_proj: Mat4,
        depth_size: (u32, u32),
    ) -> EarlyPhase {
        let count = count.min(state.capacity);
        // Last frame's phase two wrote it in the compute stage.
        let written = ResourceState {
            layout: vk::ImageLayout::UNDEFINED,
            stage: vk::PipelineStageFlags2::COMPUTE_SHADER,
            access: vk::AccessFlags2::SHADER_STORAGE_WRITE | vk::AccessFlags2::SHADER_STORAGE_READ,
        };
        let visible = g.import_buffer("visible last frame", &state.visible, written);
        let (w, h) = depth_size;
        let pyramid_size = ((w / 2).max(1), (h / 2).max(1));
        let params = Params {
            view_proj: view_proj.to_cols_array(),
            planes: frustum_planes(view_proj).map(|p| p.to_array()),
            depth_size: [w.max(1), h.max(1)],
            count,
            levels: full_levels(pyramid_size.0, pyramid_size.1),
        };
        let params = g.upload("occlusion parameters", bytemuck::bytes_of(&params).to_vec());
        let culled = self.cull(
            g,
            &self.early,
            "occlusion early",
            (objects, count),
            (visible, params, None),
        );
        EarlyPhase {
            culled,
            visible,
            objects,
            params,
            count,
        }
    }

    /// Phase two, after the draw of `early.culled` into `depth`: the depth
    /// pyramid, then the commands of the objects visible now that phase
    /// one did not draw (and next frame's visibility).
    pub fn late<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        early: &EarlyPhase,
        depth: ImageHandle,
    ) -> Culled {
        let (w, h) = g.image_extent(depth);
        let (pw, ph) = ((w / 2).max(1), (h / 2).max(1));
        let levels = full_levels(pw, ph);
        let pyramid = g.image(
            "depth pyramid",
            ImageInfo::new_2d(vk::Format::R32_SFLOAT, pw, ph).mips(levels),
        );
        g.add_compute_pass("depth pyramid level 0").dispatch(
            Dispatch::new(&self.first_level)
                .texture("depth", depth)
                .storage_image_level("pyramid", pyramid, 0)
                .groups_for(pw, ph),
        );
        for level in 1..levels {
            let (lw, lh) = ((pw >> level).max(1), (ph >> level).max(1));
            g.add_compute_pass(&format!("depth pyramid level {level}"))
                .dispatch(
                    Dispatch::new(&self.next_level)
                        .storage_image_level_read("above", pyramid, level - 1)
                        .storage_image_level("level", pyramid, level)
                        .groups_for(lw, lh),
                );
        }
        let visible = early.visible;
        self.cull(
            g,
            &self.late,
            "occlusion late",
            (early.objects, early.count),
            (visible, early.params, Some(pyramid)),
        )
    }

    /// One culling dispatch: its commands (transient) and count (an upload
    /// of zero).
    fn cull<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        pipeline: &'a ComputePipeline,
        name: &str,
        (objects, count): (BufferHandle, u32),
        (visible, params, pyramid): (BufferHandle, BufferHandle, Option<ImageHandle>),
    ) -> Culled {
        let max = count.max(1);
        let commands = g.buffer(
            &format!("{name} commands"),
            u64::from(max) * u64::from(COMMAND_BYTES),
        );
        let drawn = g.upload(&format!("{name} count"), vec![0u8; 4]);
        let mut dispatch = Dispatch::new(pipeline)
            .buffer("objects", objects)
            .storage_buffer("commands", commands)
            .storage_buffer_read_write("drawn", drawn)
            .buffer("params", params)
            .groups_for(max, 1);
        dispatch = match pyramid {
            Some(p) => dispatch
                .storage_buffer_read_write("visible", visible)
                .texture("pyramid", p),
            None => dispatch.buffer("visible", visible),
        };
        g.add_compute_pass(name).dispatch(dispatch);
        Culled {
            commands,
            count: drawn,
            max,
        }
    }
}
