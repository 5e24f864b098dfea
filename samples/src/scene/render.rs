//! Rendering a checked scene with the forward lighting pass on the render
//! graph.

use std::collections::BTreeMap;

use lanterna::glam::Vec3;
use lanterna::graph::{DepthLoad, GraphRunner, ImageInfo, LoadOp, Mesh, Output, RenderGraph};
use lanterna::{vk, Context, Indices, Result, Topology};
use lanterna_passes::ibl::Ibl;
use lanterna_passes::lighting::{Ambient, ForwardLighting, Instance, SceneUniform};
use lanterna_passes::shapes::{plane, uv_sphere};

use super::{AmbientModel, MeshShape, Scene};

/// Renders `scene` headless and reads it back.
pub fn render(ctx: &Context, scene: &Scene) -> Result<image::RgbaImage> {
    let forward = ForwardLighting::new(ctx)?;
    let ibl = Ibl::new(ctx)?;
    let (ambient, irradiance) = match &scene.ambient {
        AmbientModel::Plain(a) => (*a, None),
        AmbientModel::Sh2(env) => (Ambient::Sh2(ibl.project_sh(ctx, env)?), None),
        AmbientModel::Cubemap(env) => (
            Ambient::Cubemap(|_| Vec3::ZERO),
            Some(ibl.irradiance_cubemap(ctx, env, 16)?),
        ),
    };
    let uniform = forward.scene_buffer(
        ctx,
        &SceneUniform::new(scene.view_proj, scene.eye, &scene.lights, &ambient)?,
    )?;
    // One mesh (with its instances) per (mesh, material) pair.
    let mut groups: BTreeMap<(String, String), Vec<Instance>> = BTreeMap::new();
    for (mesh, material, t) in &scene.instances {
        groups
            .entry((mesh.clone(), material.clone()))
            .or_default()
            .push(Instance { offset: *t });
    }
    let mut draws = Vec::new();
    for ((mesh_name, material_name), instances) in &groups {
        let (v, i) = match scene.meshes[mesh_name] {
            MeshShape::Sphere {
                radius,
                segments,
                rings,
            } => uv_sphere(radius, segments, rings),
            MeshShape::Plane { size } => plane(size, 0.0),
        };
        let mesh = Mesh::new(
            ctx,
            mesh_name,
            &v,
            Some(&Indices::U32(i)),
            Topology::TRIANGLE_LIST,
        )?
        .with_instances(ctx, mesh_name, instances)?;
        let material = forward.material_buffer(ctx, &scene.materials[material_name])?;
        draws.push((mesh, material));
    }
    let (w, h) = scene.size;
    let mut runner = GraphRunner::new(ctx)?;
    let mut g = RenderGraph::new();
    let color = g.image("color", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, w, h));
    let depth = g.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, w, h));
    let mut pass = g
        .add_pass("forward")
        .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
        .depth(depth, DepthLoad::Clear(1.0));
    for (mesh, material) in &draws {
        pass = pass.draw(match &irradiance {
            Some(cube) => forward.draw_with_irradiance(mesh, &uniform, material, cube),
            None => forward.draw(mesh, &uniform, material),
        });
    }
    g.output(color, Output::Readback);
    runner.run(g)?.rgba8(color)
}
