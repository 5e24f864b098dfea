//! Ray queries against acceleration structures (issue 31), under
//! synchronization validation: a sphere's triangles in a bottom level,
//! placed by a top level's instance, and a compute shader (WGSL, naga's
//! ray queries) that casts a shadow ray from each point of a grid on the
//! plane below toward a light. The shadow it finds equals a CPU ray-cast
//! of the same triangles (Möller–Trumbore), texel for texel except where
//! a ray grazes an edge.

use std::sync::Arc;

use lanterna::glam::{Mat4, Vec3};
use lanterna::{
    AccelerationInstance, AccelerationStructure, Buffer, BufferDesc, ComputePipeline, ContextDesc,
    Feature, MemoryLocation, ShaderModule, Validation,
};
use lanterna_passes::shapes::uv_sphere;
use lanterna_tests::{save_for_inspection, try_with_context, try_with_desc};

pub(crate) const N: u32 = 64;
const LIGHT: [f32; 3] = [0.3, 0.2, 1.0];
/// Where the sphere's instance puts it.
pub(crate) const CENTRE: [f32; 3] = [0.2, -0.1, 1.2];

const SHADOW: &str = "enable wgpu_ray_query;
@group(0) @binding(0) var scene: acceleration_structure;
@group(0) @binding(1) var<storage, read_write> shadow: array<u32>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= 64u || id.y >= 64u) {
        return;
    }
    let p = vec3<f32>(-2.0 + 4.0 * (f32(id.x) + 0.5) / 64.0, -2.0 + 4.0 * (f32(id.y) + 0.5) / 64.0, 0.0);
    let toward = normalize(vec3<f32>(0.3, 0.2, 1.0));
    var rq: ray_query;
    // 4: terminate on the first hit (a shadow needs any).
    rayQueryInitialize(&rq, scene, RayDesc(4u, 0xFFu, 0.001, 100.0, p, toward));
    rayQueryProceed(&rq);
    let hit = rayQueryGetCommittedIntersection(&rq);
    shadow[id.y * 64u + id.x] = select(0u, 1u, hit.kind != 0u);
}
";

/// The sphere's triangles, in its own space.
pub(crate) fn sphere() -> (Vec<[f32; 3]>, Vec<u32>) {
    let (v, i) = uv_sphere(0.8, 24, 16);
    (v.iter().map(|v| v.position.to_array()).collect(), i)
}

/// Whether the ray from `o` along `d` hits triangle `t` past 0.001, and
/// how far from the triangle's edges it passes (barycentric margin).
fn hit(o: Vec3, d: Vec3, t: [Vec3; 3]) -> (bool, f32) {
    match lanterna_tests::raycast::triangle(o, d, t) {
        Some(h) => (h.inside_past(0.001), h.margin.abs()),
        None => (false, f32::MAX),
    }
}

/// The CPU's shadow of the grid with the sphere at `centre`: (in shadow,
/// a ray grazes an edge).
pub(crate) fn reference_at(centre: Vec3) -> Vec<(bool, bool)> {
    let (positions, indices) = sphere();
    let tris: Vec<[Vec3; 3]> = indices
        .chunks_exact(3)
        .map(|t| [0, 1, 2].map(|k| Vec3::from(positions[t[k] as usize]) + centre))
        .collect();
    let d = Vec3::from(LIGHT).normalize();
    let mut out = Vec::new();
    for y in 0..N {
        for x in 0..N {
            let o = Vec3::new(
                -2.0 + 4.0 * (x as f32 + 0.5) / N as f32,
                -2.0 + 4.0 * (y as f32 + 0.5) / N as f32,
                0.0,
            );
            let mut shadowed = false;
            let mut grazes = false;
            for t in &tris {
                let (h, margin) = hit(o, d, *t);
                shadowed |= h;
                grazes |= margin < 1e-3;
            }
            out.push((shadowed, grazes));
        }
    }
    out
}

#[test]
fn shadow_rays_through_a_top_level_match_a_cpu_ray_cast() {
    let gpu = try_with_context(Validation::Sync, |ctx| {
        let (positions, indices) = sphere();
        let blas = AccelerationStructure::bottom_level(ctx, "sphere", &positions, &indices, true)?;
        let place = Mat4::from_translation(Vec3::from(CENTRE));
        let tlas = AccelerationStructure::top_level(
            ctx,
            "scene",
            &[AccelerationInstance::new(&blas, place)],
        )?;
        let (_module, pipeline) = shadow_pipeline(ctx)?;
        let out = Buffer::new(
            ctx,
            &BufferDesc {
                name: "shadow",
                size: u64::from(N * N) * 4,
                usage: lanterna::vk::BufferUsageFlags::STORAGE_BUFFER,
                location: MemoryLocation::GpuToCpu,
            },
        )?;
        let set = pipeline
            .descriptor_set(ctx, 0)
            .acceleration_structure("scene", &tlas)?
            .buffer("shadow", &out)?
            .build()?;
        // A bottom level is no descriptor: the error says what is.
        let refused = pipeline
            .descriptor_set(ctx, 0)
            .acceleration_structure("scene", &blas)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(refused.contains("bottom level"), "{refused}");
        ctx.submit(|rec| {
            let mut c = rec.compute(&pipeline);
            c.bind_descriptor_set(&set)?;
            c.dispatch(N / 8, N / 8, 1);
            Ok(())
        })?;
        let bytes = out.read()?;
        drop(set);
        Ok::<_, lanterna::Error>(
            bytemuck::cast_slice::<u8, u32>(&bytes[..(N * N * 4) as usize]).to_vec(),
        )
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let picture = image::RgbaImage::from_fn(N, N, |x, y| {
        // y up, as the plane's coordinates.
        let lit = gpu[((N - 1 - y) * N + x) as usize] == 0;
        image::Rgba(if lit {
            [230, 220, 190, 255]
        } else {
            [40, 40, 60, 255]
        })
    });
    save_for_inspection("ray-query-shadow", &picture);
    let cpu = reference_at(Vec3::from(CENTRE));
    let shadowed = cpu.iter().filter(|c| c.0).count();
    assert!(
        shadowed > 100 && shadowed < (N * N) as usize / 2,
        "the scene should shadow part of the plane: {shadowed}"
    );
    let wrong: Vec<usize> = (0..cpu.len())
        .filter(|&k| (gpu[k] == 1) != cpu[k].0 && !cpu[k].1)
        .collect();
    assert!(
        wrong.is_empty(),
        "{} texels differ from the CPU ray-cast: {wrong:?}",
        wrong.len()
    );
    // The shadow of a sphere is an ellipse about its centre's shadow: the
    // centre moved along the light down to the plane.
    let (mut sx, mut sy) = (0.0, 0.0);
    for k in (0..gpu.len()).filter(|&k| gpu[k] == 1) {
        let (x, y) = ((k as u32 % N) as f32, (k as u32 / N) as f32);
        sx += -2.0 + 4.0 * (x + 0.5) / N as f32;
        sy += -2.0 + 4.0 * (y + 0.5) / N as f32;
    }
    let n = gpu.iter().filter(|&&v| v == 1).count() as f32;
    let centroid = Vec3::new(sx / n, sy / n, 0.0);
    let c = Vec3::from(CENTRE);
    let l = Vec3::from(LIGHT);
    let expected = c - l * (c.z / l.z);
    assert!(
        (centroid - expected).length() < 0.05,
        "the shadow's centre {centroid} is not the sphere's shadow {expected}"
    );
    let grazing = cpu.iter().filter(|c| c.1).count();
    eprintln!(
        "{shadowed} of {} texels in shadow about {centroid}; {grazing} rays graze an edge",
        N * N
    );
}

#[test]
fn without_acceleration_structures_a_build_is_a_typed_error() {
    let desc = ContextDesc::default()
        .validation(Validation::Sync)
        .act_as_if_absent(Feature::AccelerationStructure);
    let err = try_with_desc(desc, |ctx| {
        let (positions, indices) = sphere();
        match AccelerationStructure::bottom_level(ctx, "sphere", &positions, &indices, true) {
            Err(lanterna::Error::MissingFeatures { missing, .. }) => {
                assert!(missing.contains(Feature::AccelerationStructure));
                Ok(())
            }
            other => panic!("{other:?}"),
        }
    });
    err.unwrap_or_else(|e| panic!("{e}"));
}

/// Positions, indices, and what the error must say.
type Case<'a> = (&'a [[f32; 3]], &'a [u32], &'a str);

#[test]
fn hostile_geometry_is_refused_with_the_reason() {
    try_with_context(Validation::Sync, |ctx| {
        let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let cases: [Case<'_>; 3] = [
            (&tri, &[0, 1], "three a triangle"),
            (&tri, &[0, 1, 3], "past its 3 positions"),
            (
                &[[0.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]],
                &[0, 1, 2],
                "not finite",
            ),
        ];
        for (p, i, why) in cases {
            let e = AccelerationStructure::bottom_level(ctx, "bad", p, i, true).unwrap_err();
            assert!(e.to_string().contains(why), "{e}");
        }
        let blas = AccelerationStructure::bottom_level(ctx, "ok", &tri, &[0, 1, 2], true)?;
        let nan = Mat4::from_translation(Vec3::new(f32::NAN, 0.0, 0.0));
        let e =
            AccelerationStructure::top_level(ctx, "bad", &[AccelerationInstance::new(&blas, nan)])
                .unwrap_err();
        assert!(e.to_string().contains("not finite"), "{e}");
        let e = AccelerationStructure::top_level(ctx, "empty", &[]).unwrap_err();
        assert!(e.to_string().contains("0 instances"), "{e}");
        let _: &Arc<AccelerationStructure> = &blas;
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
}

/// Ambient occlusion of a grid on the plane under the sphere: 256
/// stratified cosine-weighted rays a point (16 × 16 strata, each ray
/// through its stratum's centre), the fraction that escapes.
const AO: &str = "enable wgpu_ray_query;
@group(0) @binding(0) var scene: acceleration_structure;
@group(0) @binding(1) var<storage, read_write> ao: array<f32>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= 32u || id.y >= 32u) {
        return;
    }
    let p = vec3<f32>(-2.0 + 4.0 * (f32(id.x) + 0.5) / 32.0, -2.0 + 4.0 * (f32(id.y) + 0.5) / 32.0, 0.0);
    var open = 0.0;
    for (var i = 0u; i < 16u; i++) {
        for (var j = 0u; j < 16u; j++) {
            let u = (f32(i) + 0.5) / 16.0;
            let v = (f32(j) + 0.5) / 16.0;
            let r = sqrt(u);
            let phi = 6.28318530718 * v;
            let d = vec3<f32>(r * cos(phi), r * sin(phi), sqrt(1.0 - u));
            var rq: ray_query;
            rayQueryInitialize(&rq, scene, RayDesc(4u, 0xFFu, 0.001, 1000.0, p, d));
            rayQueryProceed(&rq);
            if (rayQueryGetCommittedIntersection(&rq).kind == 0u) {
                open += 1.0;
            }
        }
    }
    ao[id.y * 32u + id.x] = open / 256.0;
}
";

#[test]
fn ambient_occlusion_under_a_sphere_converges_to_the_closed_form() {
    const M: u32 = 32;
    let gpu = try_with_context(Validation::Sync, |ctx| {
        // Finer than the shadow test's: the occluded solid angle of the
        // inscribed polygon approaches the sphere's.
        let (v, indices) = uv_sphere(0.8, 96, 64);
        let positions: Vec<[f32; 3]> = v.iter().map(|v| v.position.to_array()).collect();
        let blas = AccelerationStructure::bottom_level(ctx, "sphere", &positions, &indices, true)?;
        let place = Mat4::from_translation(Vec3::from(CENTRE));
        let tlas = AccelerationStructure::top_level(
            ctx,
            "scene",
            &[AccelerationInstance::new(&blas, place)],
        )?;
        let (_module, pipeline) = wgsl_pipeline(ctx, AO, "ao.comp.wgsl")?;
        // A declared dispatch on the graph: the structure bound by name.
        let mut runner = lanterna::graph::GraphRunner::new(ctx)?;
        let mut g = lanterna::graph::RenderGraph::new();
        let out = g.buffer("ao", u64::from(M * M) * 4);
        g.add_compute_pass("ambient occlusion").dispatch(
            lanterna::graph::Dispatch::new(&pipeline)
                .acceleration_structure("scene", &tlas)
                .storage_buffer("ao", out)
                .groups_for(M, M),
        );
        g.output(out, lanterna::graph::Output::Readback);
        let frame = runner.run(g)?;
        let bytes = frame.buffer_bytes(out).expect("read back").to_vec();
        Ok::<_, lanterna::Error>(bytemuck::cast_slice::<u8, f32>(&bytes).to_vec())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    // The sphere (radius r, centre c) lies wholly above every point's
    // horizon, so the cosine-weighted fraction it hides is its form
    // factor, (r / d)² cos θ, d the distance to its centre and θ the
    // centre's angle from the normal.
    let (c, r) = (Vec3::from(CENTRE), 0.8f32);
    let mut error = 0.0;
    let mut worst: f32 = 0.0;
    for y in 0..M {
        for x in 0..M {
            let p = Vec3::new(
                -2.0 + 4.0 * (x as f32 + 0.5) / M as f32,
                -2.0 + 4.0 * (y as f32 + 0.5) / M as f32,
                0.0,
            );
            let d = c.distance(p);
            let exact = 1.0 - (r / d).powi(2) * (c.z - p.z) / d;
            let e = (gpu[(y * M + x) as usize] - exact).abs();
            error += e;
            worst = worst.max(e);
        }
    }
    let picture = image::RgbaImage::from_fn(M, M, |x, y| {
        let v = (gpu[((M - 1 - y) * M + x) as usize].clamp(0.0, 1.0) * 255.0) as u8;
        image::Rgba([v, v, v, 255])
    });
    save_for_inspection("ray-query-ambient-occlusion", &picture);
    let mean = error / (M * M) as f32;
    eprintln!("ambient occlusion: mean error {mean:.4}, worst {worst:.4}");
    assert!(mean <= 0.01, "mean error {mean} against the closed form");
    assert!(worst <= 0.05, "worst error {worst} against the closed form");
}

/// The shadow shader's pipeline (and its module).
pub(crate) fn shadow_pipeline(
    ctx: &lanterna::Context,
) -> lanterna::Result<(ShaderModule, ComputePipeline)> {
    wgsl_pipeline(ctx, SHADOW, "shadow.comp.wgsl")
}

/// A compute pipeline of WGSL `source` (and its module).
fn wgsl_pipeline(
    ctx: &lanterna::Context,
    source: &str,
    name: &str,
) -> lanterna::Result<(ShaderModule, ComputePipeline)> {
    let words = lanterna::glsl::compile_wgsl(source, lanterna::glsl::ShaderStage::Compute, name)
        .map_err(|e| lanterna::Error::InvalidInput {
            what: name.into(),
            why: e.to_string(),
        })?;
    let module = ShaderModule::new(ctx, name, &words)?;
    let pipeline = ComputePipeline::new(ctx, name, &module)?;
    Ok((module, pipeline))
}

/// The shadow of `tlas` on the grid, traced by a declared dispatch.
pub(crate) fn trace(
    ctx: &lanterna::Context,
    pipeline: &ComputePipeline,
    tlas: &AccelerationStructure,
) -> lanterna::Result<Vec<u32>> {
    let mut runner = lanterna::graph::GraphRunner::new(ctx)?;
    let mut g = lanterna::graph::RenderGraph::new();
    let out = g.buffer("shadow", u64::from(N * N) * 4);
    g.add_compute_pass("shadow rays").dispatch(
        lanterna::graph::Dispatch::new(pipeline)
            .acceleration_structure("scene", tlas)
            .storage_buffer("shadow", out)
            .groups_for(N, N),
    );
    g.output(out, lanterna::graph::Output::Readback);
    let frame = runner.run(g)?;
    let bytes = frame.buffer_bytes(out).expect("read back").to_vec();
    Ok(bytemuck::cast_slice::<u8, u32>(&bytes).to_vec())
}

/// Texels where `gpu` and the CPU's shadow at `centre` differ, rays that
/// graze an edge aside; and how many the CPU shadows.
pub(crate) fn differences(gpu: &[u32], centre: Vec3) -> (Vec<usize>, usize) {
    let cpu = reference_at(centre);
    let wrong = (0..cpu.len())
        .filter(|&k| (gpu[k] == 1) != cpu[k].0 && !cpu[k].1)
        .collect();
    (wrong, cpu.iter().filter(|c| c.0).count())
}

#[test]
fn a_bottom_level_of_a_mesh_pool_slice_traces_as_its_triangles() {
    let gpu = try_with_context(Validation::Sync, |ctx| {
        let mut pool = lanterna::MeshPool::new::<lanterna_passes::shapes::LitVertex>(
            ctx,
            "shapes",
            lanterna::Topology::TRIANGLE_LIST,
        )?;
        // Another mesh first, so the sphere's slice starts past 0.
        let (cube_v, cube_i) = lanterna_passes::shapes::cube(0.3);
        let _cube = pool.add(ctx, &cube_v, &cube_i)?;
        let (v, i) = uv_sphere(0.8, 24, 16);
        let slice = pool.add(ctx, &v, &i)?;
        assert!(slice.vertex_offset > 0 && slice.first_index > 0);
        let blas = pool.bottom_level(ctx, "sphere slice", &slice, true)?;
        let place = Mat4::from_translation(Vec3::from(CENTRE));
        let tlas = AccelerationStructure::top_level(
            ctx,
            "scene",
            &[AccelerationInstance::new(&blas, place)],
        )?;
        let (_module, pipeline) = shadow_pipeline(ctx)?;
        trace(ctx, &pipeline, &tlas)
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let (wrong, shadowed) = differences(&gpu, Vec3::from(CENTRE));
    assert!(shadowed > 100, "{shadowed}");
    assert!(wrong.is_empty(), "{} texels differ: {wrong:?}", wrong.len());
}
