//! The bench's scene: spheres in a grid on a plane, and the G-buffer the
//! occlusion is traced from, the same bytes for Lanterna and the twin.

use glam::{Mat4, Vec3};
use lanterna_passes::shapes::{plane, uv_sphere};

/// The bench's scene, the same bytes for Lanterna and the twin.
pub struct RtScene {
    /// The sphere's triangles.
    pub sphere: (Vec<[f32; 3]>, Vec<u32>),
    /// The plane's triangles.
    pub plane: (Vec<[f32; 3]>, Vec<u32>),
    /// Where each sphere is (the plane is at the identity).
    pub spheres: Vec<Mat4>,
    /// The G-buffer the occlusion is traced from: world positions (w = 1)
    /// and normals, `size`² texels row by row, seen from above.
    pub gbuffer: (Vec<[f32; 4]>, Vec<[f32; 4]>),
}

/// `instances` spheres of radius 0.4 in a square grid (one a unit cell) on
/// a plane, and their G-buffer: `size`² texels over the middle 8 × 8
/// cells, seen straight down (a texel's surface is the sphere over it,
/// else the plane).
pub fn rt_scene(instances: usize, size: u32) -> RtScene {
    let side = (instances as f32).sqrt().ceil().max(1.0) as usize;
    let radius = 0.4;
    let centre = |k: usize| {
        let (i, j) = (k % side, k / side);
        Vec3::new(
            i as f32 - side as f32 / 2.0,
            radius,
            j as f32 - side as f32 / 2.0,
        )
    };
    let spheres: Vec<Mat4> = (0..instances)
        .map(|k| Mat4::from_translation(centre(k)))
        .collect();
    let (sv, si) = uv_sphere(radius, 24, 16);
    let (pv, pi) = plane(side as f32 + 2.0, 0.0);
    let positions = |v: &[lanterna_passes::shapes::LitVertex]| -> Vec<[f32; 3]> {
        v.iter().map(|v| v.position.to_array()).collect()
    };
    // The G-buffer covers 8 × 8 cells about the grid's middle.
    let (mut pos, mut nor) = (Vec::new(), Vec::new());
    let span = 8.0f32.min(side as f32);
    for y in 0..size {
        for x in 0..size {
            let px = (x as f32 + 0.5) / size as f32 * span - span / 2.0;
            let pz = (y as f32 + 0.5) / size as f32 * span - span / 2.0;
            // The nearest cell's sphere, if it covers the texel.
            let (i, j) = (
                (px + side as f32 / 2.0).round() as isize,
                (pz + side as f32 / 2.0).round() as isize,
            );
            let k = j * side as isize + i;
            let over = (i >= 0 && j >= 0 && (i as usize) < side && (k as usize) < instances)
                .then(|| centre(k as usize))
                .filter(|c| (px - c.x).powi(2) + (pz - c.z).powi(2) < radius * radius);
            match over {
                Some(c) => {
                    let dy = (radius * radius - (px - c.x).powi(2) - (pz - c.z).powi(2)).sqrt();
                    let p = Vec3::new(px, c.y + dy, pz);
                    let n = (p - c).normalize();
                    pos.push([p.x, p.y, p.z, 1.0]);
                    nor.push([n.x, n.y, n.z, 0.0]);
                }
                None => {
                    pos.push([px, 0.0, pz, 1.0]);
                    nor.push([0.0, 1.0, 0.0, 0.0]);
                }
            }
        }
    }
    RtScene {
        sphere: (positions(&sv), si),
        plane: (positions(&pv), pi),
        spheres,
        gbuffer: (pos, nor),
    }
}

/// The sphere transforms of refit `k`: each moved a little up and down.
pub fn refit_pose(scene: &RtScene, k: usize) -> Vec<Mat4> {
    let lift = 0.05 * ((k % 4) as f32);
    scene
        .spheres
        .iter()
        .map(|m| Mat4::from_translation(Vec3::new(0.0, lift, 0.0)) * *m)
        .collect()
}

/// Which ray-query pass a run's frames trace.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TracedPass {
    /// Ambient occlusion (ray_traced_occlusion.comp.wgsl).
    Occlusion,
    /// Shadows of [`shadow_lights`] (ray_traced_shadows.comp.wgsl).
    Shadows,
}

/// The shadow frames' lights: a hard sun and a soft point light (radius
/// 0.3), and each light's radius as the shadow pass takes them.
pub fn shadow_lights() -> (Vec<lanterna_passes::lighting::Light>, [f32; 8]) {
    use lanterna_passes::lighting::Light;
    let lights = vec![
        Light::Directional {
            toward: Vec3::new(0.4, 1.0, 0.3).normalize(),
            color: Vec3::ONE,
        },
        Light::Point {
            position: Vec3::new(1.5, 2.5, 0.5),
            color: Vec3::ONE,
            range: 100.0,
        },
    ];
    (lights, [0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
}

/// The scene uniform the shadow pass reads: [`shadow_lights`], no ambient.
pub fn shadow_scene_bytes() -> Vec<u8> {
    use lanterna_passes::lighting::{Ambient, SceneUniform};
    let (lights, _) = shadow_lights();
    SceneUniform::new(
        Mat4::IDENTITY,
        Vec3::new(0.0, 10.0, 0.0),
        &lights,
        &Ambient::Constant(Vec3::ZERO),
    )
    .map(|u| bytemuck::bytes_of(&u).to_vec())
    .unwrap_or_default()
}

/// The texels of a pass's (first) image, as floats: the occlusion's R32F,
/// or the shadows' RGBA16F channel by channel.
pub fn traced_texels(pass: TracedPass, bytes: &[u8]) -> Vec<f32> {
    match pass {
        TracedPass::Occlusion => bytes
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect(),
        TracedPass::Shadows => bytes
            .chunks_exact(2)
            .map(|b| half_to_f32(u16::from_le_bytes([b[0], b[1]])))
            .collect(),
    }
}

/// A half float's value.
fn half_to_f32(h: u16) -> f32 {
    let (sign, exp, frac) = (
        (h >> 15) as u32,
        ((h >> 10) & 0x1f) as u32,
        (h & 0x3ff) as u32,
    );
    let magnitude = match exp {
        0 => frac as f32 * 2f32.powi(-24),
        31 => {
            if frac == 0 {
                f32::INFINITY
            } else {
                f32::NAN
            }
        }
        e => f32::from_bits(((e + 112) << 23) | (frac << 13)),
    };
    if sign == 1 {
        -magnitude
    } else {
        magnitude
    }
}
