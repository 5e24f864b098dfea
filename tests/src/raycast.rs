//! Rays against triangles on the CPU (Möller–Trumbore): the references
//! that the ray-query and ray-tracing tests compare the device with.

use lanterna::glam::Vec3;

/// Where a ray meets a triangle's plane, in the triangle's terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleHit {
    /// Barycentric weight of the second corner (`gl_HitBarycentrics.x`).
    pub u: f32,
    /// Barycentric weight of the third corner.
    pub v: f32,
    /// Distance along the ray, in units of its direction's length.
    pub t: f32,
    /// How far inside the triangle's edges the ray passes (the smallest
    /// barycentric weight; negative outside).
    pub margin: f32,
}

impl TriangleHit {
    /// Whether the ray meets the triangle itself past `t_min`.
    pub fn inside_past(&self, t_min: f32) -> bool {
        self.margin >= 0.0 && self.t > t_min
    }
}

/// The ray from `o` along `d` against triangle `tri`'s plane (`None` when
/// the ray runs parallel to it).
pub fn triangle(o: Vec3, d: Vec3, tri: [Vec3; 3]) -> Option<TriangleHit> {
    let (e1, e2) = (tri[1] - tri[0], tri[2] - tri[0]);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let s = o - tri[0];
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = d.dot(q) / det;
    let t = e2.dot(q) / det;
    Some(TriangleHit {
        u,
        v,
        t,
        margin: u.min(v).min(1.0 - u - v),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_through_a_corner_weights_it_fully() {
        let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let h = triangle(Vec3::new(1.0, 0.0, 1.0), -Vec3::Z, tri).unwrap();
        assert!((h.u - 1.0).abs() < 1e-6 && h.v.abs() < 1e-6 && (h.t - 1.0).abs() < 1e-6);
        assert!(h.inside_past(0.001));
        let miss = triangle(Vec3::new(1.0, 1.0, 1.0), -Vec3::Z, tri).unwrap();
        assert!(!miss.inside_past(0.001) && miss.margin < 0.0);
        assert_eq!(triangle(Vec3::Z, Vec3::X, tri), None);
    }
}
