//! A glTF model as a building block: `GpuModel` declares a Khronos test
//! model's draws into a pass the test owns, beside a mesh of its own (a
//! Phong-lit plane through the model), with its own depth attachment. The
//! picture must be within 2/255 of the same scene (a scene file naming the
//! model and the plane) drawn by `SceneRenderer`, and the plane must hide
//! part of the model (the depth test between them works).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use lanterna::glam::{Quat, Vec3};
use lanterna::graph::{DepthLoad, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::{vk, Indices, Mesh, Topology};
use lanterna_passes::lighting::{
    ForwardLighting, Instance, Material, PbrLighting, SceneUniform, Shading,
};
use lanterna_scene::{gltf_model, AmbientModel, GpuModel, ModelFrame};
use lanterna_tests::{save_for_inspection, with_context_sync};

fn conformance(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/gltf-conformance")
        .join(name)
        .join("glTF-Binary")
        .join(format!("{name}.glb"))
}

/// The scene file: the model at the origin, a white Phong plane tilted
/// through its middle, a sun and a constant ambient.
fn scene_file(dir: &Path, model: &Path, center: Vec3, radius: f32) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::copy(model, dir.join("model.glb")).unwrap();
    let eye = center + Vec3::new(1.3, 1.0, 1.6) * radius * 1.6;
    let text = format!(
        r#"
[output]
width = 160
height = 120

[camera]
eye = [{}, {}, {}]
target = [{}, {}, {}]

[[lights]]
type = "directional"
toward = [0.3, 0.8, 0.5]
color = [1.0, 1.0, 1.0]

[ambient]
model = "constant"
color = [0.15, 0.15, 0.15]

[materials.floor]
diffuse = [0.55, 0.6, 0.7]

[meshes.floor]
shape = "plane"
size = {}

[meshes.model]
shape = "gltf"
path = "model.glb"

[[instances]]
mesh = "floor"
material = "floor"
translation = [{}, {}, {}]
rotation = [15.0, 0.0, 10.0]

[[instances]]
mesh = "model"
"#,
        eye.x,
        eye.y,
        eye.z,
        center.x,
        center.y,
        center.z,
        radius * 3.0,
        center.x,
        center.y,
        center.z
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The user's frame: one pass of its own, the plane with the forward
/// pass, then the model's draws, depth-tested together. Returns it and
/// the model drawn alone.
fn user_frame(
    ctx: &lanterna::Context,
    scene: &lanterna_scene::Scene,
    model: &gltf_model::Model,
    plane: Instance,
) -> lanterna::Result<(image::RgbaImage, image::RgbaImage, image::RgbaImage)> {
    let (w, h) = scene.size;
    let AmbientModel::Plain(ambient) = scene.ambient else {
        panic!("the test scene has a constant ambient");
    };
    let forward = ForwardLighting::new(ctx)?;
    let pbr = Arc::new(PbrLighting::new(ctx)?);
    let gpu = GpuModel::new(ctx, &pbr, model, &[Instance::at(Vec3::ZERO)])?;
    let uniform = SceneUniform::new(scene.view_proj, scene.eye, &scene.lights, &ambient)?;
    let scene_buffer = pbr.scene_buffer(ctx, &uniform)?;
    // The user's own mesh and material.
    let (v, i) = lanterna_passes::shapes::plane(
        match scene.meshes["floor"] {
            lanterna_scene::SceneMesh::Shape(lanterna_scene::MeshShape::Plane { size }) => size,
            _ => unreachable!(),
        },
        0.0,
    );
    let floor = Mesh::new(
        ctx,
        "floor",
        &v,
        Some(&Indices::U32(i)),
        Topology::TRIANGLE_LIST,
    )?
    .with_instances(ctx, "floor", &[plane])?;
    let material = forward.material_buffer(ctx, &Material::diffuse(Vec3::new(0.55, 0.6, 0.7)))?;
    let mut runner = GraphRunner::new(ctx)?;
    let mut frame = |with_floor: bool| -> lanterna::Result<image::RgbaImage> {
        let mut g = RenderGraph::new();
        let color = g.image("color", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, w, h));
        let depth = g.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, w, h));
        let mut pass = g
            .add_pass("mine")
            .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
            .depth(depth, DepthLoad::Clear(1.0));
        if with_floor {
            pass = pass.draw(forward.draw(&floor, &scene_buffer, &material));
        }
        gpu.declare(pass, &ModelFrame::new(&scene_buffer, scene.eye));
        g.output(color, Output::Readback);
        runner.run(g)?.rgba8(color)
    };
    let (with_floor, alone) = (frame(true)?, frame(false)?);
    // The scene renderer declaring the model into the same kind of pass of
    // the user's, beside the user's plane.
    let mut model_only = scene.clone();
    model_only.instances.retain(|(m, _, _)| m != "floor");
    let renderer =
        lanterna_scene::SceneRenderer::with_shading(ctx, &model_only, 1, Shading::Generic)?;
    let mut g = RenderGraph::new();
    let color = g.image("color", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, w, h));
    let depth = g.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, w, h));
    let pass = g
        .add_pass("mine")
        .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
        .depth(depth, DepthLoad::Clear(1.0))
        .draw(forward.draw(&floor, &scene_buffer, &material));
    renderer.declare_into(pass, 0);
    g.output(color, Output::Readback);
    let into = runner.run(g)?.rgba8(color)?;
    Ok((with_floor, alone, into))
}

fn check(name: &str) {
    let path = conformance(name);
    let model = gltf_model::load(&path).unwrap();
    let (lo, hi) = model.bounds();
    let (center, radius) = ((lo + hi) / 2.0, (hi - lo).length() / 2.0);
    let dir =
        std::env::temp_dir().join(format!("lanterna-gpu-model-{name}-{}", std::process::id()));
    let file = scene_file(&dir, &path, center, radius);
    let scene = lanterna_scene::load(&file).unwrap_or_else(|e| panic!("{e}"));
    let plane = Instance::new(
        center,
        // About X, then Y, then Z, as scene files turn.
        Quat::from_euler(
            lanterna::glam::EulerRot::ZYX,
            10f32.to_radians(),
            0.0,
            15f32.to_radians(),
        ),
        1.0,
    );
    // The scene file's transform and the one written here must agree.
    let from_file = scene
        .instances
        .iter()
        .find(|(m, _, _)| m == "floor")
        .map(|(_, _, t)| *t)
        .unwrap();
    assert!(from_file.matrix().abs_diff_eq(plane.matrix(), 1e-5));
    let (reference, (mine, alone, into)) = with_context_sync(|ctx| {
        let reference = lanterna_scene::render_shaded(ctx, &scene, Shading::Generic)?;
        Ok((reference, user_frame(ctx, &scene, &model, plane)?))
    });
    save_for_inspection(&format!("gpu-model-{name}"), &mine);
    save_for_inspection(&format!("gpu-model-{name}-renderer"), &reference);
    let mut worst = 0u8;
    for (a, b) in mine.pixels().zip(reference.pixels()) {
        for c in 0..3 {
            worst = worst.max(a.0[c].abs_diff(b.0[c]));
        }
    }
    eprintln!("{name}: GpuModel in the user's pass against SceneRenderer: worst {worst}/255");
    assert!(worst <= 2, "{name}: worst {worst}/255");
    let mut worst_into = 0u8;
    for (a, b) in into.pixels().zip(reference.pixels()) {
        for c in 0..3 {
            worst_into = worst_into.max(a.0[c].abs_diff(b.0[c]));
        }
    }
    eprintln!("{name}: SceneRenderer::declare_into the user's pass: worst {worst_into}/255");
    assert!(
        worst_into <= 2,
        "{name}: declare_into worst {worst_into}/255"
    );
    // The plane hides part of the model and the model part of the plane:
    // of the pixels the model covers alone, some show the plane now, some
    // still the model.
    let covered: Vec<usize> = alone
        .pixels()
        .enumerate()
        .filter(|(_, p)| p.0[..3] != [0, 0, 0])
        .map(|(i, _)| i)
        .collect();
    let changed = covered
        .iter()
        .filter(|&&i| {
            let (x, y) = (i as u32 % alone.width(), i as u32 / alone.width());
            mine.get_pixel(x, y) != alone.get_pixel(x, y)
        })
        .count();
    eprintln!(
        "{name}: {changed} of the model's {} pixels hidden by the plane",
        covered.len()
    );
    assert!(
        changed > covered.len() / 10,
        "{changed} of {}",
        covered.len()
    );
    assert!(
        changed < covered.len() * 9 / 10,
        "{changed} of {}",
        covered.len()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_vertex_coloured_model_and_a_users_plane_share_a_pass_and_its_depth() {
    check("BoxVertexColors");
}

#[test]
fn a_textured_model_and_a_users_plane_share_a_pass_and_its_depth() {
    check("TextureCoordinateTest");
}
