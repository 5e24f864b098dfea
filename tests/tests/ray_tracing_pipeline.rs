//! Ray-tracing pipelines (issue 31), under synchronization validation:
//! built from reflected SPIR-V, their shader binding table laid out by the
//! framework, traced as declared graph dispatches. The pictures are
//! compared with a CPU ray-cast of the same camera rays and triangles:
//! - Sascha Willems' `raytracingbasic` shaders (glslang's SPIR-V, from
//!   ../shared/corpus: files no one here wrote) draw a triangle's
//!   barycentrics over a miss colour;
//! - WGSL shaders (naga's ray-tracing pipelines) draw two instances that
//!   select two hit groups through their table offsets.

use lanterna::glam::{Mat4, Vec3, Vec4};
use lanterna::graph::{Dispatch, GraphRunner, ImageInfo, Output, RenderGraph};
use lanterna::{
    vk, AccelerationInstance, AccelerationStructure, ContextDesc, Feature, HitGroup,
    RayTracingPipeline, RayTracingPipelineDesc, ShaderModule, Validation,
};
use lanterna_tests::{save_for_inspection, try_with_context, try_with_desc};

const CORPUS: &str = "../../shared/corpus/spirv-sascha-willems/raytracingbasic";
const W: u32 = 64;
const H: u32 = 48;
/// The triangle of `raytracingbasic`.
const TRIANGLE: [[f32; 3]; 3] = [[1.0, 1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, -1.0, 0.0]];

fn corpus(ctx: &lanterna::Context, file: &str) -> lanterna::Result<ShaderModule> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(CORPUS)
        .join(file);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let words = lanterna::reflect::words_from_bytes(&bytes, file)?;
    ShaderModule::new(ctx, file, &words)
}

fn wgsl(ctx: &lanterna::Context, file: &str, source: &str) -> lanterna::Result<ShaderModule> {
    let stage = lanterna::glsl::wgsl_stage_of(file).expect("a stage");
    let words = lanterna::glsl::compile_wgsl(source, stage, file).unwrap_or_else(|e| panic!("{e}"));
    ShaderModule::new(ctx, file, &words)
}

/// The camera of `raytracingbasic`: 2.5 back, 60° vertical field of view.
fn camera() -> (Mat4, Mat4) {
    let view = Mat4::from_translation(Vec3::new(0.0, 0.0, -2.5));
    let proj = lanterna::glam::camera::rh::proj::vulkan::perspective(
        60f32.to_radians(),
        W as f32 / H as f32,
        0.1,
        512.0,
    );
    (view.inverse(), proj.inverse())
}

fn camera_bytes() -> Vec<u8> {
    let (view_inverse, proj_inverse) = camera();
    let mut bytes = Vec::new();
    for m in [view_inverse, proj_inverse] {
        for f in m.to_cols_array() {
            bytes.extend_from_slice(&f.to_le_bytes());
        }
    }
    bytes
}

/// Pixel `(x, y)`'s ray as the ray-generation shaders make it (the
/// target's xyz normalized without a divide, as `raytracingbasic` does).
fn camera_ray(x: u32, y: u32) -> (Vec3, Vec3) {
    let (view_inverse, proj_inverse) = camera();
    let uv = [(x as f32 + 0.5) / W as f32, (y as f32 + 0.5) / H as f32];
    let d = [uv[0] * 2.0 - 1.0, uv[1] * 2.0 - 1.0];
    let origin = view_inverse * Vec4::new(0.0, 0.0, 0.0, 1.0);
    let target = proj_inverse * Vec4::new(d[0], d[1], 1.0, 1.0);
    let direction = view_inverse * target.truncate().normalize().extend(0.0);
    (origin.truncate(), direction.truncate())
}

/// A frame tracing `pipeline` through `tlas` into a `W`×`H` picture (read
/// back) with the camera uploaded, bound by the shaders' names for the
/// top level, the picture and the camera.
fn trace_graph<'a>(
    pipeline: &'a RayTracingPipeline,
    tlas: &'a AccelerationStructure,
    [scene, image, camera]: [&str; 3],
) -> (RenderGraph<'a>, lanterna::graph::ImageHandle) {
    let mut g = RenderGraph::new();
    let picture = g.image(
        "picture",
        ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, W, H),
    );
    let cam = g.upload("camera", camera_bytes());
    g.add_compute_pass("trace").dispatch(
        Dispatch::ray_tracing(pipeline)
            .acceleration_structure(scene, tlas)
            .storage_image(image, picture)
            .buffer(camera, cam)
            .trace_rays(W, H, 1),
    );
    g.output(picture, Output::Readback);
    (g, picture)
}

/// The barycentrics (of the second and third corner) of the ray's hit of
/// `t` past 0.001, and how far inside the edges it passes.
fn hit(o: Vec3, d: Vec3, t: [Vec3; 3]) -> Option<(f32, f32, f32)> {
    lanterna_tests::raycast::triangle(o, d, t)
        .filter(|h| h.inside_past(0.001))
        .map(|h| (h.u, h.v, h.margin))
}

/// Compares `gpu` with `expected` (per pixel: the colour, or `None` where
/// a ray grazes an edge), within 2/255 a channel, over nine tenths of the
/// picture at least.
fn compare(name: &str, gpu: &image::RgbaImage, expected: impl Fn(u32, u32) -> Option<[f32; 4]>) {
    // Shown opaque: the corpus shader writes an alpha of 0.
    let mut shown = gpu.clone();
    shown.pixels_mut().for_each(|p| p.0[3] = 255);
    save_for_inspection(name, &shown);
    let mut worst = 0.0f32;
    let mut compared = 0;
    for y in 0..H {
        for x in 0..W {
            let Some(want) = expected(x, y) else { continue };
            let got = gpu.get_pixel(x, y).0;
            for c in 0..4 {
                let err = (f32::from(got[c]) - want[c] * 255.0).abs();
                assert!(
                    err <= 2.0,
                    "{name}: pixel ({x}, {y}) channel {c} is {} where the CPU gives {:.1}",
                    got[c],
                    want[c] * 255.0
                );
                worst = worst.max(err);
            }
            compared += 1;
        }
    }
    assert!(
        compared > (W * H * 9 / 10) as usize,
        "{name}: {compared} pixels compared"
    );
}

#[test]
fn a_corpus_pipeline_traces_the_triangle_a_cpu_ray_cast_sees() {
    let (gpu, table_ok) = try_with_context(Validation::Sync, |ctx| {
        let raygen = corpus(ctx, "raygen.rgen.spv")?;
        let miss = corpus(ctx, "miss.rmiss.spv")?;
        let closest = corpus(ctx, "closesthit.rchit.spv")?;
        let pipeline = RayTracingPipeline::new(
            ctx,
            &RayTracingPipelineDesc::new("raytracingbasic", &raygen)
                .miss(&miss)
                .hit_group(HitGroup::closest_hit(&closest)),
        )?;
        // The table: each region at the base alignment, each record a
        // handle at the handle alignment, the handles in group order.
        let table = pipeline.binding_table();
        let (layout, p) = (table.layout(), pipeline.properties());
        let bytes = table.bytes()?;
        let h = p.handle_size as usize;
        let mut table_ok = true;
        for (g, region) in [layout.ray_generation, layout.miss, layout.hit]
            .into_iter()
            .enumerate()
        {
            table_ok &= region.offset % u64::from(p.base_alignment) == 0;
            table_ok &= region.stride % u64::from(p.handle_alignment) == 0;
            let at = region.offset as usize;
            table_ok &= bytes[at..at + h] == table.handles()[g * h..(g + 1) * h];
        }
        let blas =
            AccelerationStructure::bottom_level(ctx, "triangle", &TRIANGLE, &[0, 1, 2], true)?;
        let tlas = AccelerationStructure::top_level(
            ctx,
            "scene",
            &[AccelerationInstance::new(&blas, Mat4::IDENTITY)],
        )?;
        let (mut g, picture) = trace_graph(&pipeline, &tlas, ["topLevelAS", "image", "cam"]);
        let mut runner = GraphRunner::new(ctx)?;
        // The trace's uses are in the ray-tracing stage: the picture's
        // transition before it waits for nothing and is seen by it.
        let plan = runner.plan(&mut g)?;
        let into_trace = plan.barriers[0].iter().any(|b| {
            b.dst_stage
                .contains(vk::PipelineStageFlags2::RAY_TRACING_SHADER_KHR)
        });
        assert!(into_trace, "{:?}", plan.barriers[0]);
        plan.verify(g.desc())?;
        let picture = runner.run(g)?.rgba8(picture)?;
        Ok::<_, lanterna::Error>((picture, table_ok))
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        table_ok,
        "the table's records are not where its layout says"
    );
    let corners = TRIANGLE.map(Vec3::from);
    compare("ray-tracing-corpus-triangle", &gpu, |x, y| {
        let (o, d) = camera_ray(x, y);
        match hit(o, d, corners) {
            Some((_, _, margin)) if margin < 0.01 => None,
            Some((u, v, _)) => Some([1.0 - u - v, u, v, 0.0]),
            // Near the edges from outside too.
            None if hit(o, d, corners.map(|c| c * 1.02)).is_some() => None,
            None => Some([0.0, 0.0, 0.2, 0.0]),
        }
    });
}

const RAYGEN: &str = "enable wgpu_ray_tracing_pipeline;
struct Camera { view_inverse: mat4x4<f32>, proj_inverse: mat4x4<f32> }
@group(0) @binding(0) var scene: acceleration_structure;
@group(0) @binding(1) var picture: texture_storage_2d<rgba8unorm, write>;
@group(0) @binding(2) var<uniform> camera: Camera;
var<ray_payload> colour: vec4<f32>;

@ray_generation
fn main(@builtin(ray_invocation_id) id: vec3<u32>, @builtin(num_ray_invocations) n: vec3<u32>) {
    let uv = (vec2<f32>(id.xy) + 0.5) / vec2<f32>(n.xy);
    let d = uv * 2.0 - 1.0;
    let origin = camera.view_inverse * vec4<f32>(0.0, 0.0, 0.0, 1.0);
    let target_point = camera.proj_inverse * vec4<f32>(d, 1.0, 1.0);
    let direction = camera.view_inverse * vec4<f32>(normalize(target_point.xyz), 0.0);
    // 1: opaque.
    traceRay(scene, RayDesc(1u, 0xffu, 0.001, 1000.0, origin.xyz, direction.xyz), &colour);
    textureStore(picture, vec2<i32>(id.xy), colour);
}
";

const MISS: &str = "enable wgpu_ray_tracing_pipeline;
var<incoming_ray_payload> colour: vec4<f32>;
@miss @incoming_payload(colour)
fn main() { colour = vec4<f32>(0.0, 0.0, 0.2, 1.0); }
";

const BARYCENTRIC: &str = "enable wgpu_ray_tracing_pipeline;
var<incoming_ray_payload> colour: vec4<f32>;
@closest_hit @incoming_payload(colour)
fn main(@builtin(hit_barycentrics) b: vec2<f32>) {
    colour = vec4<f32>(1.0 - b.x - b.y, b.x, b.y, 1.0);
}
";

const CUSTOM: &str = "enable wgpu_ray_tracing_pipeline;
var<incoming_ray_payload> colour: vec4<f32>;
@closest_hit @incoming_payload(colour)
fn main(@builtin(instance_custom_data) custom: u32, @builtin(ray_t_current_max) t: f32) {
    colour = vec4<f32>(1.0, f32(custom) / 4.0, t / 4.0, 1.0);
}
";

/// The two instances: the triangle halved, left (hit group 0) and right
/// (hit group 1, custom index 3).
fn instances() -> [Mat4; 2] {
    let half = Mat4::from_scale(Vec3::splat(0.5));
    [
        Mat4::from_translation(Vec3::new(-0.6, 0.0, 0.0)) * half,
        Mat4::from_translation(Vec3::new(0.6, 0.0, -0.5)) * half,
    ]
}

#[test]
fn instances_select_their_hit_groups_through_the_table() {
    let gpu = try_with_context(Validation::Sync, |ctx| {
        let raygen = wgsl(ctx, "camera.rgen.wgsl", RAYGEN)?;
        let miss = wgsl(ctx, "sky.rmiss.wgsl", MISS)?;
        let barycentric = wgsl(ctx, "barycentric.rchit.wgsl", BARYCENTRIC)?;
        let custom = wgsl(ctx, "custom.rchit.wgsl", CUSTOM)?;
        let pipeline = RayTracingPipeline::new(
            ctx,
            &RayTracingPipelineDesc::new("two groups", &raygen)
                .miss(&miss)
                .hit_group(HitGroup::closest_hit(&barycentric))
                .hit_group(HitGroup::closest_hit(&custom)),
        )?;
        assert_eq!(pipeline.binding_table().layout().hit.count, 2);
        let blas =
            AccelerationStructure::bottom_level(ctx, "triangle", &TRIANGLE, &[0, 1, 2], true)?;
        let [left, right] = instances();
        let mut second = AccelerationInstance::new(&blas, right);
        second.hit_group = 1;
        second.custom_index = 3;
        let tlas = AccelerationStructure::top_level(
            ctx,
            "scene",
            &[AccelerationInstance::new(&blas, left), second],
        )?;
        let (g, picture) = trace_graph(&pipeline, &tlas, ["scene", "picture", "camera"]);
        let picture = GraphRunner::new(ctx)?.run(g)?.rgba8(picture)?;
        Ok::<_, lanterna::Error>(picture)
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let [left, right] = instances();
    let place = |m: Mat4| TRIANGLE.map(|c| m.transform_point3(Vec3::from(c)));
    let (left, right) = (place(left), place(right));
    let grazes = |o, d, t: [Vec3; 3]| {
        let centre = (t[0] + t[1] + t[2]) / 3.0;
        let grown = t.map(|c| centre + (c - centre) * 1.03);
        hit(o, d, grown).is_some() && hit(o, d, t).is_none_or(|h| h.2 < 0.01)
    };
    compare("ray-tracing-hit-groups", &gpu, |x, y| {
        let (o, d) = camera_ray(x, y);
        if grazes(o, d, left) || grazes(o, d, right) {
            return None;
        }
        if let Some((u, v, _)) = hit(o, d, left) {
            return Some([1.0 - u - v, u, v, 1.0]);
        }
        if hit(o, d, right).is_some() {
            // The distance along the unnormalized-by-w ray: t of the
            // plane z = -0.5 from the origin.
            let t = (-0.5 - o.z) / d.z;
            return Some([1.0, 3.0 / 4.0, t / 4.0, 1.0]);
        }
        Some([0.0, 0.0, 0.2, 1.0])
    });
}

#[test]
fn mistakes_in_a_ray_tracing_pipeline_are_typed_errors() {
    try_with_context(Validation::Sync, |ctx| {
        let raygen = wgsl(ctx, "camera.rgen.wgsl", RAYGEN)?;
        let miss = wgsl(ctx, "sky.rmiss.wgsl", MISS)?;
        let closest = wgsl(ctx, "barycentric.rchit.wgsl", BARYCENTRIC)?;
        let message = |desc: RayTracingPipelineDesc<'_>| {
            RayTracingPipeline::new(ctx, &desc)
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default()
        };
        // A miss shader given as the ray-generation shader, a closest-hit
        // one as a miss shader.
        let e = message(RayTracingPipelineDesc::new("swapped", &miss));
        assert!(
            e.contains("is a miss shader, given as the ray_generation"),
            "{e}"
        );
        let e = message(RayTracingPipelineDesc::new("swapped", &raygen).miss(&closest));
        assert!(e.contains("given as the miss shader"), "{e}");
        let e = message(
            RayTracingPipelineDesc::new("any as closest", &raygen)
                .hit_group(HitGroup::any_hit_only(&closest)),
        );
        assert!(e.contains("given as the any_hit shader"), "{e}");
        let e =
            message(RayTracingPipelineDesc::new("empty", &raygen).hit_group(HitGroup::default()));
        assert!(e.contains("hit group 0") && e.contains("no shader"), "{e}");
        // Recursion: none at all, and deeper than the device goes.
        let limit = lanterna::pipeline::RayTracingProperties::of(ctx).max_recursion_depth;
        for depth in [0, limit + 1] {
            let e =
                message(RayTracingPipelineDesc::new("deep", &raygen).max_recursion_depth(depth));
            assert!(e.contains(&format!("recursion depth of {depth}")), "{e}");
        }
        // A trace past the device's limits is refused when recorded.
        let pipeline = RayTracingPipeline::new(
            ctx,
            &RayTracingPipelineDesc::new("ok", &raygen)
                .miss(&miss)
                .hit_group(HitGroup::closest_hit(&closest)),
        )?;
        let e = pipeline
            .check_trace([u32::MAX, u32::MAX, 2], ctx.device_info())
            .unwrap_err()
            .to_string();
        assert!(e.contains("split it into several traces"), "{e}");
        assert!(pipeline.check_trace([W, H, 1], ctx.device_info()).is_ok());
        // A compute binding name the shaders do not declare.
        let mut g = RenderGraph::new();
        let picture = g.image("p", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, W, H));
        g.add_compute_pass("trace").dispatch(
            Dispatch::ray_tracing(&pipeline)
                .storage_image("target", picture)
                .trace_rays(W, H, 1),
        );
        g.output(picture, Output::Readback);
        let e = GraphRunner::new(ctx)?.run(g).err().map(|e| e.to_string());
        let e = e.unwrap_or_default();
        assert!(e.contains("'target'") && e.contains("picture"), "{e}");
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    // Without the feature: the typed error, before any shader is looked at.
    let desc = ContextDesc::default()
        .validation(Validation::Sync)
        .act_as_if_absent(Feature::RayTracingPipeline);
    let e = try_with_desc(desc, |ctx| {
        let raygen = wgsl(ctx, "camera.rgen.wgsl", RAYGEN);
        let Ok(raygen) = raygen else {
            // The module itself needs the feature (its RayTracingKHR
            // capability): refused there, which is as good.
            return Ok(raygen.err().map(|e| e.to_string()).unwrap_or_default());
        };
        Ok(
            RayTracingPipeline::new(ctx, &RayTracingPipelineDesc::new("off", &raygen))
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default(),
        )
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        e.contains("ray-tracing-pipeline") || e.contains("rayTracingPipeline"),
        "{e}"
    );
}

/// Every ray-tracing sample of the corpus (glslang's SPIR-V of Sascha
/// Willems' examples) builds a pipeline: its stages' declarations merge
/// into one layout, its groups into one table; the one that needs a
/// feature Lanterna does not enable, and the one whose shaders read
/// shader-record data, are refused by name before the device sees them.
#[test]
fn every_corpus_ray_tracing_sample_builds_a_pipeline() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(CORPUS)
        .join("..");
    let mut samples: Vec<_> = std::fs::read_dir(&root)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.starts_with("raytracing"))
        .collect();
    samples.sort();
    assert!(samples.len() >= 9, "{samples:?}");
    let outcomes = try_with_context(Validation::Sync, |ctx| {
        let mut outcomes = Vec::new();
        for sample in &samples {
            let mut files: Vec<String> = std::fs::read_dir(root.join(sample))
                .unwrap()
                .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
                .collect();
            // miss.rmiss before shadow.rmiss: the main miss shader first.
            files.sort_by_key(|f| (!f.starts_with("miss"), f.clone()));
            let load = |f: &String| corpus(ctx, &format!("../{sample}/{f}"));
            let of = |ext: &'static str| files.iter().filter(move |f| f.ends_with(ext));
            let modules: lanterna::Result<Vec<(String, ShaderModule)>> = files
                .iter()
                .map(|f| load(f).map(|m| (f.clone(), m)))
                .collect();
            let modules = match modules {
                Ok(m) => m,
                Err(e) => {
                    outcomes.push((sample.clone(), Err(e.to_string())));
                    continue;
                }
            };
            let module = |f: &String| &modules.iter().find(|(n, _)| n == f).unwrap().1;
            let raygen = module(of(".rgen.spv").next().unwrap());
            let mut desc = RayTracingPipelineDesc::new(sample, raygen).max_recursion_depth(2);
            for f in of(".rmiss.spv") {
                desc = desc.miss(module(f));
            }
            let group = HitGroup {
                closest_hit: of(".rchit.spv").next().map(module),
                any_hit: of(".rahit.spv").next().map(module),
                intersection: of(".rint.spv").next().map(module),
            };
            desc = desc.hit_group(group);
            for f in of(".rcall.spv") {
                desc = desc.callable(module(f));
            }
            let outcome = RayTracingPipeline::new(ctx, &desc).map(|p| {
                let l = p.binding_table().layout();
                [
                    l.ray_generation.count,
                    l.miss.count,
                    l.hit.count,
                    l.callable.count,
                ]
            });
            outcomes.push((sample.clone(), outcome.map_err(|e| e.to_string())));
        }
        Ok(outcomes)
    })
    .unwrap_or_else(|e| panic!("{e}"));
    for (sample, outcome) in &outcomes {
        eprintln!("{sample}: {outcome:?}");
    }
    let built = |name: &str| {
        outcomes
            .iter()
            .find(|(s, _)| s == name)
            .and_then(|(_, o)| o.as_ref().ok().copied())
    };
    assert_eq!(built("raytracingbasic"), Some([1, 1, 1, 0]));
    assert_eq!(built("raytracingshadows"), Some([1, 2, 1, 0]));
    assert_eq!(built("raytracingcallable"), Some([1, 1, 1, 3]));
    assert_eq!(built("raytracinggltf"), Some([1, 2, 1, 0]));
    assert_eq!(built("raytracingintersection"), Some([1, 1, 1, 0]));
    let fetch = outcomes
        .iter()
        .find(|(s, _)| s == "raytracingpositionfetch")
        .map(|(_, o)| o.clone());
    let Some(Err(e)) = fetch else {
        panic!("position fetch: {fetch:?}")
    };
    assert!(
        e.contains("RayTracingPositionFetchKHR") && e.contains("closesthit"),
        "{e}"
    );
    // raytracingsbtdata's shaders read their records' data, which the
    // table does not hold: refused, not drawn with garbage.
    let sbt = outcomes
        .iter()
        .find(|(s, _)| s == "raytracingsbtdata")
        .map(|(_, o)| o.clone());
    let Some(Err(e)) = sbt else {
        panic!("shader-record data: {sbt:?}")
    };
    assert!(e.contains("shaderRecordEXT"), "{e}");
    let built_all = outcomes.iter().filter(|(_, o)| o.is_ok()).count();
    assert_eq!(built_all, samples.len() - 2, "{outcomes:?}");
}
