//! The orthographic unit sphere the lighting tests render: its normal is
//! known at every pixel, so each pixel can be checked against docs/lighting.md on
//! the CPU.

use lanterna::glam::{Mat4, Vec3, Vec4};
use lanterna::{Context, Indices, Mesh, Result, Topology};
use lanterna_passes::lighting::Instance;
use lanterna_passes::shapes::uv_sphere;

/// The eye, far along +z (the camera is orthographic; only the specular
/// terms see it).
pub const EYE: Vec3 = Vec3::new(0.0, 0.0, 100.0);

/// World to clip: x right, y up (flipped for Vulkan), z toward the viewer
/// mapped to depth 0.5 − z/4.
pub fn ortho() -> Mat4 {
    Mat4::from_cols(
        Vec4::X,
        -Vec4::Y,
        Vec4::new(0.0, 0.0, -0.25, 0.0),
        Vec4::new(0.0, 0.0, 0.5, 1.0),
    )
}

/// The unit sphere's point (and normal) under pixel (x, y) of a
/// `size`×`size` image, away from the silhouette.
pub fn surface(x: u32, y: u32, size: u32) -> Option<Vec3> {
    let nx = (x as f32 + 0.5) / size as f32 * 2.0 - 1.0;
    let ny = -((y as f32 + 0.5) / size as f32 * 2.0 - 1.0);
    let r2 = nx * nx + ny * ny;
    let margin = 1.0 - 2.5 / size as f32;
    (r2 < margin * margin).then(|| Vec3::new(nx, ny, (1.0 - r2).sqrt()))
}

/// A finely tessellated unit sphere at the origin, with the instance
/// binding the lighting passes draw with.
pub fn unit_sphere(ctx: &Context) -> Result<Mesh> {
    let (v, i) = uv_sphere(1.0, 256, 128);
    sphere_mesh(ctx, &v, i)
}

/// [`unit_sphere`] with glTF vertices (white, no tangents), for the
/// metallic–roughness pass.
pub fn unit_sphere_gltf(ctx: &Context) -> Result<Mesh> {
    use lanterna_passes::lighting::GltfVertex;
    let (v, i) = uv_sphere(1.0, 256, 128);
    let v: Vec<GltfVertex> = v.iter().map(GltfVertex::from).collect();
    sphere_mesh(ctx, &v, i)
}

fn sphere_mesh<V: lanterna::Vertex>(ctx: &Context, v: &[V], i: Vec<u32>) -> Result<Mesh> {
    Mesh::new(
        ctx,
        "sphere",
        v,
        Some(&Indices::U32(i)),
        Topology::TRIANGLE_LIST,
    )?
    .with_instances(ctx, "origin", &[Instance::at(Vec3::ZERO)])
}
