//! The building blocks of GPU-driven drawing (issue 30), under
//! synchronization validation: the mesh allocator packs, frees, reuses
//! and grows without moving its slices, and a frame's uploads reach its
//! passes, fresh each frame.

use lanterna::glam::{Mat4, Vec3};
use lanterna::graph::{Dispatch, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::pipeline::{GraphicsPipeline, GraphicsPipelineDesc};
use lanterna::{
    vk, ComputePipeline, Context, Error, GraphError, Indices, Mesh, MeshPool, ShaderModule, Stage,
    Topology, COLOR_FORMAT, DEPTH_FORMAT,
};
use lanterna_passes::many_draws::{self};
use lanterna_passes::shapes::{cube, LitVertex};
use lanterna_tests::save_for_inspection;

use crate::gpu_driven::sync;

/// Cubes of four sizes at the four quadrants, drawn from `meshes` (one
/// Mesh each) or from slices of a pool.
fn quadrants(
    ctx: &Context,
    draw: impl Fn(&mut lanterna::Rendering<'_, '_>, usize) -> lanterna::Result<()> + Send + Sync,
) -> lanterna::Result<image::RgbaImage> {
    let vs = ShaderModule::new(ctx, "many_draws.vert", lanterna_shaders::MANY_DRAWS_VERT)?;
    let fs = ShaderModule::new(ctx, "many_draws.frag", lanterna_shaders::MANY_DRAWS_FRAG)?;
    let pipeline = GraphicsPipeline::new(
        ctx,
        &GraphicsPipelineDesc::new("quadrants", &vs, &fs)
            .vertex::<LitVertex>()
            .color(COLOR_FORMAT)
            .depth(DEPTH_FORMAT),
    )?;
    let mut camera = lanterna::Buffer::new(
        ctx,
        &lanterna::BufferDesc {
            name: "camera",
            size: 64,
            usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
            location: lanterna::MemoryLocation::CpuToGpu,
        },
    )?;
    camera.write(
        0,
        bytemuck::bytes_of(&many_draws::view_proj().to_cols_array()),
    )?;
    let mut runner = GraphRunner::new(ctx)?;
    let mut g = RenderGraph::new();
    let color = g.image("color", ImageInfo::new_2d(COLOR_FORMAT, 64, 64));
    let depth = g.image("depth", ImageInfo::new_2d(DEPTH_FORMAT, 64, 64));
    let (pipeline, camera, draw) = (&pipeline, &camera, &draw);
    g.add_pass("quadrants")
        .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
        .depth(depth, lanterna::graph::DepthLoad::Clear(1.0))
        .record(move |cx| {
            let set = pipeline
                .descriptor_set(ctx, 0)
                .buffer("camera", camera)?
                .build()?;
            let set = cx.retain(set);
            let r = cx.rendering()?;
            r.bind_pipeline(pipeline)?;
            r.bind_descriptor_set(&set)?;
            for k in 0..4usize {
                let at = Vec3::new(
                    if k.is_multiple_of(2) { -0.5 } else { 0.5 },
                    if k < 2 { -0.5 } else { 0.5 },
                    0.0,
                );
                let o = many_draws::Object {
                    model: (Mat4::from_translation(at) * Mat4::from_rotation_y(0.5 + k as f32))
                        .to_cols_array(),
                    color: [1.0, 0.4 + 0.2 * k as f32, 0.2, 1.0],
                };
                r.push_constants(0, bytemuck::bytes_of(&o))?;
                draw(r, k)?;
            }
            Ok(())
        });
    g.output(color, Output::Readback);
    runner.run(g)?.rgba8(color)
}

#[test]
fn a_mesh_pool_packs_frees_reuses_and_grows_without_moving_its_slices() {
    let sizes = [0.3f32, 0.5, 0.7, 0.9];
    let (separate, pooled, pool_facts, errors) = sync(|ctx| {
        let meshes: Vec<Mesh> = sizes
            .iter()
            .map(|&s| {
                let (v, i) = cube(s);
                Mesh::new(
                    ctx,
                    "cube",
                    &v,
                    Some(&Indices::U32(i)),
                    Topology::TRIANGLE_LIST,
                )
            })
            .collect::<lanterna::Result<_>>()?;
        let separate = quadrants(ctx, |r, k| r.draw_mesh(&meshes[k]))?;
        let mut pool = MeshPool::new::<LitVertex>(ctx, "cubes", Topology::TRIANGLE_LIST)?;
        let (v, i) = cube(0.1);
        let filler = pool.add(ctx, &v, &i)?;
        let mut slices = Vec::new();
        for &s in &sizes {
            let (v, i) = cube(s);
            slices.push(pool.add(ctx, &v, &i)?);
        }
        let before = slices.clone();
        // 60 more cubes outgrow the first 1,024 vertices: the buffers grow.
        let mut more = Vec::new();
        for _ in 0..60 {
            more.push(pool.add(ctx, &v, &i)?);
        }
        let grown = pool.times_grown();
        // Freed, then reused (no frame is in flight): the same ranges.
        pool.remove(filler)?;
        let again = pool.add(ctx, &v, &i)?;
        let reused =
            (again.first_index, again.vertex_offset) == (filler.first_index, filler.vertex_offset);
        let pool = &pool;
        let slices2 = slices.clone();
        let pooled = quadrants(ctx, move |r, k| {
            r.bind_mesh(pool.mesh())?;
            r.draw_slice(&slices2[k], 1, 0)
        })?;
        // The mistakes.
        let mut other = MeshPool::new::<LitVertex>(ctx, "other", Topology::TRIANGLE_LIST)?;
        let wrong_type = other.add(ctx, &[[0.0f32; 3]; 3], &[0, 1, 2]).unwrap_err();
        let past_end = other.add(ctx, &v, &[0, 1, 99]).unwrap_err();
        let foreign = other.remove(again).unwrap_err();
        let mut pool2 = MeshPool::new::<LitVertex>(ctx, "twice", Topology::TRIANGLE_LIST)?;
        let s = pool2.add(ctx, &v, &i)?;
        pool2.remove(s)?;
        let twice = pool2.remove(s).unwrap_err();
        Ok((
            separate,
            pooled,
            (grown, reused, before == slices, pool.live()),
            [wrong_type, past_end, foreign, twice],
        ))
    });
    save_for_inspection("mesh-pool-quadrants", &pooled);
    assert!(
        pooled == separate,
        "the pool's slices drew another picture than separate meshes"
    );
    assert_ne!(
        pooled.get_pixel(16, 16).0,
        [0, 0, 0, 255],
        "a cube in the first quadrant"
    );
    let (grown, reused, unmoved, live) = pool_facts;
    assert!(grown >= 1, "the pool never grew");
    assert!(reused, "a freed range was not reused");
    assert!(unmoved, "growing moved a slice");
    assert_eq!(
        live, 65,
        "filler freed and re-added, four sizes and sixty more"
    );
    let messages: Vec<String> = errors.iter().map(Error::to_string).collect();
    assert!(
        messages[0].contains("one pool a vertex type"),
        "{}",
        messages[0]
    );
    assert!(
        messages[1].contains("99, past its 24 vertices"),
        "{}",
        messages[1]
    );
    assert!(
        messages[2].contains("not live in this pool"),
        "{}",
        messages[2]
    );
    assert!(
        messages[3].contains("not live in this pool"),
        "{}",
        messages[3]
    );
}

const DOUBLE_CS: &str = "#version 450
layout(local_size_x = 4) in;
layout(set = 0, binding = 0) buffer Data { uint v[]; };
void main() { v[gl_GlobalInvocationID.x] *= 2u; }";

#[test]
fn a_frames_uploads_reach_its_passes_fresh_each_frame() {
    let (results, empty) = sync(|ctx| {
        let cs = ShaderModule::from_glsl(ctx, DOUBLE_CS, Stage::Compute, "double.comp")?;
        let double = ComputePipeline::new(ctx, "double", &cs)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut results = Vec::new();
        for frame in 0..3u32 {
            let data: Vec<u32> = (0..4).map(|i| i + 10 * frame).collect();
            let mut g = RenderGraph::new();
            let b = g.upload("data", bytemuck::cast_slice(&data).to_vec());
            g.add_compute_pass("double").dispatch(
                Dispatch::new(&double)
                    .storage_buffer_read_write("Data", b)
                    .groups(1, 1, 1),
            );
            g.output(b, Output::Readback);
            let out = runner.run(g)?;
            results.push(bytemuck::pod_collect_to_vec::<u8, u32>(
                out.buffer_bytes(b).unwrap_or_default(),
            ));
        }
        let mut g = RenderGraph::new();
        let _ = g.upload("nothing", Vec::new());
        let empty = runner.run(g).unwrap_err();
        Ok((results, empty))
    });
    for (frame, words) in results.iter().enumerate() {
        let f = frame as u32 * 10;
        assert_eq!(
            words,
            &[2 * f, 2 * (f + 1), 2 * (f + 2), 2 * (f + 3)],
            "frame {frame}"
        );
    }
    assert!(
        matches!(&empty, Error::Graph(g) if matches!(**g, GraphError::EmptyBuffer { .. })),
        "{empty}"
    );
}
