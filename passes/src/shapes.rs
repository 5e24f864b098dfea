//! Procedural meshes: UV spheres (as docs/scenes.md defines them), planes,
//! cubes and tori.

use lanterna::glam::{Vec2, Vec3};
use lanterna::Vertex;

/// Position, normal and uv, interleaved: 32 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Vertex)]
pub struct LitVertex {
    /// Object-space position; feeds `inPosition`.
    pub position: Vec3,
    /// Unit normal; feeds `inNormal`.
    pub normal: Vec3,
    /// Texture coordinates; feeds `inUV`.
    pub uv: Vec2,
}

/// A UV sphere of `radius`: `rings + 1` rows pole to pole of `segments + 1`
/// vertices (the seam duplicated), indexed as a triangle list without the
/// degenerate triangles at the poles, counter-clockwise seen from outside.
/// docs/scenes.md's lit-spheres sphere is `uv_sphere(0.5, 64, 32)`: 2145
/// vertices, 3968 triangles, 11904 indices.
pub fn uv_sphere(radius: f32, segments: u32, rings: u32) -> (Vec<LitVertex>, Vec<u32>) {
    let mut vertices = Vec::with_capacity(((rings + 1) * (segments + 1)) as usize);
    for i in 0..=rings {
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..=segments {
            let phi = 2.0 * std::f32::consts::PI * j as f32 / segments as f32;
            let n = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                -theta.sin() * phi.sin(),
            );
            vertices.push(LitVertex {
                position: n * radius,
                normal: n,
                uv: Vec2::new(j as f32 / segments as f32, i as f32 / rings as f32),
            });
        }
    }
    let row = segments + 1;
    let mut indices = Vec::with_capacity((6 * segments * (rings - 1)) as usize);
    for i in 0..rings {
        for j in 0..segments {
            let a = i * row + j; // this ring
            let b = (i + 1) * row + j; // next ring, toward the -Y pole
            if i != 0 {
                indices.extend([a, b, a + 1]);
            }
            if i != rings - 1 {
                indices.extend([a + 1, b, b + 1]);
            }
        }
    }
    (vertices, indices)
}

/// A square of side `size` in the x–z plane at height `y`, facing +Y.
pub fn plane(size: f32, y: f32) -> (Vec<LitVertex>, Vec<u32>) {
    let h = size / 2.0;
    let corner = |x: f32, z: f32, u: f32, v: f32| LitVertex {
        position: Vec3::new(x, y, z),
        normal: Vec3::Y,
        uv: Vec2::new(u, v),
    };
    let vertices = vec![
        corner(-h, -h, 0.0, 0.0),
        corner(-h, h, 0.0, 1.0),
        corner(h, h, 1.0, 1.0),
        corner(h, -h, 1.0, 0.0),
    ];
    (vertices, vec![0, 1, 2, 0, 2, 3])
}

/// An axis-aligned cube of side `size` centred on the origin: 24 vertices
/// (four a face, for flat normals), 36 indices.
pub fn cube(size: f32) -> (Vec<LitVertex>, Vec<u32>) {
    let h = size / 2.0;
    let faces = [
        (Vec3::X, Vec3::NEG_Z, Vec3::Y),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, Vec3::NEG_Z),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
    ];
    let mut vertices = Vec::with_capacity(24);
    let mut indices = Vec::with_capacity(36);
    for (n, u, v) in faces {
        let base = vertices.len() as u32;
        for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            vertices.push(LitVertex {
                position: (n + u * a + v * b) * h,
                normal: n,
                uv: Vec2::new((a + 1.0) / 2.0, (1.0 - b) / 2.0),
            });
        }
        indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    (vertices, indices)
}

/// A torus around +Y: ring radius `major`, tube radius `minor`, with
/// `segments` around the ring and `sides` around the tube.
pub fn torus(major: f32, minor: f32, segments: u32, sides: u32) -> (Vec<LitVertex>, Vec<u32>) {
    let mut vertices = Vec::with_capacity(((segments + 1) * (sides + 1)) as usize);
    for i in 0..=segments {
        let a = 2.0 * std::f32::consts::PI * i as f32 / segments as f32;
        let ring = Vec3::new(a.cos(), 0.0, -a.sin());
        for j in 0..=sides {
            let b = 2.0 * std::f32::consts::PI * j as f32 / sides as f32;
            let n = ring * b.cos() + Vec3::Y * b.sin();
            vertices.push(LitVertex {
                position: ring * major + n * minor,
                normal: n,
                uv: Vec2::new(i as f32 / segments as f32, j as f32 / sides as f32),
            });
        }
    }
    let row = sides + 1;
    let mut indices = Vec::with_capacity((6 * segments * sides) as usize);
    for i in 0..segments {
        for j in 0..sides {
            let (a, b) = (i * row + j, (i + 1) * row + j);
            indices.extend([a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    (vertices, indices)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lit_spheres_sphere_has_the_specified_counts() {
        let (v, i) = uv_sphere(0.5, 64, 32);
        assert_eq!(v.len(), 2145);
        assert_eq!(i.len(), 11904);
        assert_eq!(std::mem::size_of::<LitVertex>(), 32);
        assert!(v.iter().all(|v| (v.position.length() - 0.5).abs() < 1e-6));
    }

    #[test]
    fn triangles_wind_counter_clockwise_from_outside() {
        let (v, i) = uv_sphere(1.0, 16, 8);
        for t in i.chunks_exact(3) {
            let (a, b, c) = (
                v[t[0] as usize].position,
                v[t[1] as usize].position,
                v[t[2] as usize].position,
            );
            let normal = (b - a).cross(c - a);
            assert!(normal.dot(a + b + c) > 0.0, "triangle {t:?} faces inward");
        }
    }
}
