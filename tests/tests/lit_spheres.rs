//! lit-spheres at a small size against a CPU ray-cast of the same spheres,
//! away from silhouettes: the ray meets the same 64×32 tessellation, and the
//! normal is interpolated from its vertices as the rasterizer does
//! (perspective-correct barycentrics of the hit point).

use lanterna::glam::{Vec3, Vec4};
use lanterna::graph::GraphRunner;
use lanterna_passes::lighting::equations::shade;
use lanterna_passes::lit_spheres::{self, LitSpheres, EYE, RADIUS};
use lanterna_passes::shapes::{uv_sphere, LitVertex};
use lanterna_tests::raster::unorm;
use lanterna_tests::{assert_pixels, save_for_inspection, try_with_context, Tolerance};

const W: u32 = 320;
const H: u32 = 180;

/// The nearest sphere hit by the ray through pixel (x, y): its point and
/// normal, and how squarely the ray meets it (|n·v|).
fn ray_cast(x: u32, y: u32, vertices: &[LitVertex]) -> Option<(Vec3, Vec3, f32)> {
    let inv = lit_spheres::view_proj(W, H).inverse();
    let ndc = |px: f32, py: f32, z: f32| {
        let p = inv * Vec4::new(px / W as f32 * 2.0 - 1.0, py / H as f32 * 2.0 - 1.0, z, 1.0);
        p.truncate() / p.w
    };
    let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
    let far = ndc(px, py, 1.0);
    let dir = (far - EYE).normalize();
    let mut best: Option<(f32, Vec3)> = None;
    for c in lit_spheres::offsets() {
        let oc = EYE - c;
        let b = oc.dot(dir);
        let disc = b * b - (oc.length_squared() - RADIUS * RADIUS);
        if disc < 0.0 {
            continue;
        }
        let t = -b - disc.sqrt();
        if t > 0.0 && best.is_none_or(|(bt, _)| t < bt) {
            best = Some((t, c));
        }
    }
    let (t, c) = best?;
    let analytic = EYE + dir * t;
    let facing = (analytic - c).normalize().dot(-dir);
    // The mesh triangle the ray meets near the analytic hit.
    let q = (analytic - c) / RADIUS;
    let theta = q.y.clamp(-1.0, 1.0).acos();
    let phi = (-q.z).atan2(q.x).rem_euclid(std::f32::consts::TAU);
    let ring = (theta / std::f32::consts::PI * 32.0) as i32;
    let seg = (phi / std::f32::consts::TAU * 64.0) as i32;
    let mut hit: Option<(f32, Vec3, Vec3)> = None;
    for i in (ring - 1).max(0)..=(ring + 1).min(31) {
        for j in seg - 1..=seg + 1 {
            let j = j.rem_euclid(64) as u32;
            let i = i as u32;
            let (a, b) = (i * 65 + j, (i + 1) * 65 + j);
            for tri in [[a, b, a + 1], [a + 1, b, b + 1]] {
                let v = tri.map(|k| vertices[k as usize]);
                let (p0, p1, p2) = (v[0].position + c, v[1].position + c, v[2].position + c);
                // Möller–Trumbore.
                let (e1, e2) = (p1 - p0, p2 - p0);
                let h = dir.cross(e2);
                let det = e1.dot(h);
                if det.abs() < 1e-9 {
                    continue;
                }
                let s = EYE - p0;
                let u = s.dot(h) / det;
                let qv = s.cross(e1);
                let w = dir.dot(qv) / det;
                let tt = e2.dot(qv) / det;
                if u < -1e-6 || w < -1e-6 || u + w > 1.0 + 1e-6 || tt <= 0.0 {
                    continue;
                }
                if hit.is_none_or(|(bt, _, _)| tt < bt) {
                    let n = (v[0].normal * (1.0 - u - w) + v[1].normal * u + v[2].normal * w)
                        .normalize();
                    hit = Some((tt, EYE + dir * tt, n));
                }
            }
        }
    }
    let (_, p, n) = hit?;
    Some((p, n, facing))
}

#[test]
fn lit_spheres_matches_a_cpu_ray_cast() {
    let image = try_with_context(lanterna::Validation::Sync, |ctx| {
        let scene = LitSpheres::new(ctx, W, H)?;
        let mut runner = GraphRunner::new(ctx)?;
        let (graph, color) = scene.frame(true);
        runner.run(graph)?.rgba8(color)
    })
    .unwrap_or_else(|e| panic!("{e}"));
    save_for_inspection("lit-spheres-small", &image);
    let (light, material, ambient) = (
        lit_spheres::light(),
        lit_spheres::material(),
        lit_spheres::ambient(),
    );
    let (vertices, _) = uv_sphere(RADIUS, 64, 32);
    let vertices = &vertices;
    assert_pixels(
        &image,
        move |x, y| match ray_cast(x, y, vertices) {
            // Away from silhouettes: the ray meets the sphere squarely.
            Some((p, n, facing)) if facing > 0.35 => {
                let c = shade(p, n, EYE, &[light], &material, &ambient);
                Some([unorm(c.x), unorm(c.y), unorm(c.z), 255])
            }
            Some(_) => None,
            None => {
                // Background, unless a neighbour is a sphere (edge pixel).
                let near_edge = [(-1i32, 0i32), (1, 0), (0, -1), (0, 1)]
                    .iter()
                    .any(|(dx, dy)| {
                        let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                        nx >= 0
                            && ny >= 0
                            && (nx as u32) < W
                            && (ny as u32) < H
                            && ray_cast(nx as u32, ny as u32, vertices).is_some()
                    });
                (!near_edge).then_some([0, 0, 0, 255])
            }
        },
        Tolerance::channel(1),
    );
}
