//! The raw-ash twin of Lanterna's ray-traced passes (issue 31's `ci/bench
//! rt`): the same spheres on a plane in the same bottom and top levels
//! ([`scene`]), the top level refitted as a frame would (its instances
//! written into a host-visible buffer, an update build, waited for), and
//! frames of the ambient occlusion or the shadow pass (the same SPIR-V,
//! `lanterna_shaders`' ray_traced_occlusion.comp.wgsl and
//! ray_traced_shadows.comp.wgsl, over the same G-buffer; [`frames`]), each
//! frame submitted and waited for. The structures' Vulkan calls are
//! [`structures`].

use std::time::{Duration, Instant};

use ash::vk;

use crate::gpu::{vkr, Gpu, R};

mod frames;
mod scene;
mod structures;

pub use scene::{
    refit_pose, rt_scene, shadow_lights, shadow_scene_bytes, traced_texels, RtScene, TracedPass,
};
use structures::{instance_bytes, instances_geometry, Addressed, Twin};

/// One run of the twin.
#[derive(Debug, Clone, Copy)]
pub struct RtRun {
    /// Spheres in the top level (with the plane).
    pub instances: usize,
    /// Timed refits after one warm-up refit (0: none at all).
    pub refits: usize,
    /// Timed frames of `pass` after one warm-up frame (0: none at all).
    pub frames: usize,
    /// What the frames trace.
    pub pass: TracedPass,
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
    /// Each timed frame, from recording to the wait's end.
    pub frames: Vec<Duration>,
    /// The last frame's (first) image, row by row, channel by channel:
    /// the occlusion, or what of lights 0–3 reaches each texel.
    pub traced: Vec<f32>,
}

/// Runs the twin: builds the scene, refits the top level `run.refits`
/// times after one warm-up refit, then traces `run.frames` frames of
/// `run.pass` after one warm-up frame.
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
        frames::traced_frames(&twin, &scene, tlas.raw, run, &mut out)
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
