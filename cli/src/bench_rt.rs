//! `lanterna bench rt`: issue 31's ray-traced passes against their raw-ash
//! twin (lanterna-baseline's `run_rt`): the same spheres on a plane in the
//! same bottom and top levels, then the top level refitted frame by frame
//! the way a Lanterna program does it (the instances uploaded with the
//! frame, a graph pass that refits, the frame waited for), then frames of
//! the ambient occlusion pass over the same G-buffer (imported images,
//! the occlusion exported), each frame submitted and waited for.

use std::time::{Duration, Instant};

use lanterna::graph::{Access, GraphRunner, Output, RenderGraph};
use lanterna::{vk, AccelerationInstance, AccelerationStructure, Context, ResourceState};
use lanterna_baseline::{
    refit_pose, rt_scene, shadow_lights, shadow_scene_bytes, traced_texels, RtRun, TracedPass,
};
use lanterna_passes::ambient_occlusion::{AmbientOcclusion, OcclusionSettings};
use lanterna_passes::shadows::{RayTracedShadows, ShadowSettings};

/// What one run measured, Lanterna's or the twin's.
#[derive(Debug, Clone)]
pub struct RtReport {
    /// `lanterna` or `raw-ash`.
    pub renderer: String,
    /// The device.
    pub device: String,
    /// Instances in the top level (spheres and the plane).
    pub instances: usize,
    /// Each timed refit frame.
    pub refits: Vec<Duration>,
    /// Each timed frame of the traced pass.
    pub frames: Vec<Duration>,
    /// The last frame's (first) image, row by row, channel by channel.
    pub traced: Vec<f32>,
}

impl RtReport {
    /// One line of JSON.
    pub fn json(&self) -> String {
        let ms = |d: &[Duration]| -> String {
            let v: Vec<String> = d
                .iter()
                .map(|t| format!("{:.3}", t.as_secs_f64() * 1e3))
                .collect();
            format!("[{}]", v.join(","))
        };
        let mean = self.traced.iter().map(|&f| f64::from(f)).sum::<f64>()
            / self.traced.len().max(1) as f64;
        format!(
            "{{\"renderer\":\"{}\",\"device\":\"{}\",\"instances\":{},\"refit_ms\":{},\"frame_ms\":{},\"mean_traced\":{mean:.5}}}",
            self.renderer,
            self.device.replace('"', "'"),
            self.instances,
            ms(&self.refits),
            ms(&self.frames)
        )
    }
}

/// Runs the twin.
pub fn run_raw(run: &RtRun) -> Result<RtReport, String> {
    let m = lanterna_baseline::run_rt(Instant::now(), run)?;
    Ok(RtReport {
        renderer: "raw-ash".into(),
        device: m.device,
        instances: run.instances + 1,
        refits: m.refits,
        frames: m.frames,
        traced: m.traced,
    })
}

/// Runs Lanterna's side.
pub fn run(ctx: &Context, run: &RtRun) -> lanterna::Result<RtReport> {
    let scene = rt_scene(run.instances, run.size);
    let (sp, si) = &scene.sphere;
    let (pp, pi) = &scene.plane;
    let sphere = AccelerationStructure::bottom_level(ctx, "sphere", sp, si, true)?;
    let plane = AccelerationStructure::bottom_level(ctx, "plane", pp, pi, true)?;
    let place = |transforms: &[lanterna::glam::Mat4]| -> Vec<AccelerationInstance> {
        let mut all = vec![AccelerationInstance::new(
            &plane,
            lanterna::glam::Mat4::IDENTITY,
        )];
        all.extend(
            transforms
                .iter()
                .map(|&m| AccelerationInstance::new(&sphere, m)),
        );
        all
    };
    let tlas = AccelerationStructure::top_level(ctx, "scene", &place(&scene.spheres))?;
    let mut runner = GraphRunner::new(ctx)?;
    let mut refits = Vec::new();
    for k in (0..=run.refits).filter(|_| run.refits > 0) {
        let t = Instant::now();
        // The instances as built, moved: the plane stays, the spheres move.
        let mut transforms = vec![lanterna::glam::Mat4::IDENTITY];
        transforms.extend(refit_pose(&scene, k));
        let moved = tlas.moved(&transforms)?;
        let mut g = RenderGraph::new();
        let instances = g.upload_with("instances", moved.len(), move |bytes| {
            moved.write_into(bytes)
        });
        let handle = g.import_acceleration_structure("scene", &tlas);
        let tlas = &tlas;
        g.add_compute_pass("refit")
            .access(instances, Access::AccelerationBuildInput, None)
            .access(handle, Access::AccelerationBuild, None)
            .record(move |cx| {
                let input = cx.buffer(instances)?;
                tlas.record_refit(cx.commands()?, input)
            });
        g.output(handle, Output::Export(None));
        runner.run(g)?;
        runner.wait_idle()?;
        if k > 0 {
            refits.push(t.elapsed());
        }
    }
    let n = run.size;
    let texels =
        |t: &[[f32; 4]]| -> Vec<u8> { t.iter().flatten().flat_map(|f| f.to_le_bytes()).collect() };
    let format = vk::Format::R32G32B32A32_SFLOAT;
    let position = ctx.upload_texels("gPosition", format, n, n, &texels(&scene.gbuffer.0))?;
    let normal = ctx.upload_texels("gNormal", format, n, n, &texels(&scene.gbuffer.1))?;
    let ao = AmbientOcclusion::new(ctx)?;
    let shadows = RayTracedShadows::new(ctx)?;
    let settings = OcclusionSettings {
        strata: run.strata,
        radius: f32::INFINITY,
        offset: [0.0, 0.0],
    };
    let shadow_settings = ShadowSettings {
        radii: shadow_lights().1,
        strata: run.strata,
        offset: [0.0, 0.0],
    };
    let scene_bytes = shadow_scene_bytes();
    let scene_buffer = lanterna::Buffer::new(
        ctx,
        &lanterna::BufferDesc {
            name: "scene",
            size: scene_bytes.len() as u64,
            usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
            location: lanterna::MemoryLocation::CpuToGpu,
        },
    )?;
    scene_buffer.update(0, &scene_bytes)?;
    let mut frames = Vec::new();
    let mut traced = Vec::new();
    for k in (0..=run.frames).filter(|_| run.frames > 0) {
        let t = Instant::now();
        let last = k == run.frames;
        let mut g = RenderGraph::new();
        let p = g.import_image("gPosition", &position, ResourceState::SHADER_READ);
        let nrm = g.import_image("gNormal", &normal, ResourceState::SHADER_READ);
        let handle = g.import_acceleration_structure("scene", &tlas);
        let out = match run.pass {
            TracedPass::Occlusion => ao.declare(&mut g, (p, nrm), (&tlas, handle), settings)?,
            TracedPass::Shadows => {
                shadows
                    .declare(
                        &mut g,
                        (p, nrm),
                        (&tlas, handle),
                        &scene_buffer,
                        shadow_settings,
                    )?
                    .low
            }
        };
        g.output(
            out,
            if last {
                Output::Readback
            } else {
                Output::Export(None)
            },
        );
        let done = runner.run(g)?;
        if last {
            let bytes = done.image_bytes(out).unwrap_or_default();
            traced = traced_texels(run.pass, bytes);
        }
        runner.wait_idle()?;
        if k > 0 {
            frames.push(t.elapsed());
        }
    }
    Ok(RtReport {
        renderer: "lanterna".into(),
        device: ctx.device_info().name.clone(),
        instances: run.instances + 1,
        refits,
        frames,
        traced,
    })
}
