//! A scene file's budget: the instances it places and the vertices and
//! triangles they build, against the glTF loader's limits (issue 34: a
//! scene of 10,000 instances of a 1024×1024 sphere, ten billion vertices,
//! ran past two minutes before anything was drawn). Counted from the
//! checked scene, before any mesh is built.

use crate::gltf_model::{INSTANCE_LIMIT, TRIANGLE_LIMIT, VERTEX_LIMIT};
use crate::{MeshShape, Scene, SceneError, SceneMesh};

/// The most a scene may build; each `None` is the glTF loader's constant
/// ([`INSTANCE_LIMIT`], [`VERTEX_LIMIT`], [`TRIANGLE_LIMIT`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SceneBudget {
    /// The most instances (a glTF mesh's primitives count one each).
    pub max_instances: Option<u64>,
    /// The most vertices over all instances.
    pub max_vertices: Option<u64>,
    /// The most triangles over all instances (a glTF model's lines and
    /// points count one each).
    pub max_triangles: Option<u64>,
}

/// Vertices and triangles of one shape, as `lanterna_passes::shapes`
/// builds it.
fn shape_counts(shape: &MeshShape) -> (u64, u64) {
    match *shape {
        MeshShape::Sphere {
            segments, rings, ..
        } => {
            // The rings at the poles are one triangle a segment.
            let (s, r) = (u64::from(segments), u64::from(rings));
            ((s + 1) * (r + 1), 2 * s * r.saturating_sub(1))
        }
        MeshShape::Plane { .. } => (4, 2),
        MeshShape::Cube { .. } => (24, 12),
        MeshShape::Torus {
            segments, sides, ..
        } => {
            let (s, t) = (u64::from(segments), u64::from(sides));
            ((s + 1) * (t + 1), 2 * s * t)
        }
    }
}

/// Instances, vertices and triangles one placement of `mesh` builds.
fn mesh_counts(mesh: &SceneMesh) -> (u64, u64, u64) {
    match mesh {
        SceneMesh::Shape(shape) => {
            let (v, t) = shape_counts(shape);
            (1, v, t)
        }
        SceneMesh::Gltf(model) => model.primitives.iter().fold((0, 0, 0), |(i, v, t), p| {
            let n = p.vertices.len() as u64;
            let e = p.indices.as_ref().map_or(n, |x| x.len() as u64);
            (i + 1, v + n, t + e / 3 + e % 3)
        }),
    }
}

impl Scene {
    /// Checks the scene against `budget`: the first count past its limit
    /// is an error naming the file, the count, the limit and the option
    /// that raises it (`lanterna render --max-vertices N`, ...).
    pub fn check_budget(
        &self,
        file: &std::path::Path,
        budget: &SceneBudget,
    ) -> Result<(), SceneError> {
        let (mut instances, mut vertices, mut triangles) = (0u64, 0u64, 0u64);
        for (mesh, _, _) in &self.instances {
            let (i, v, t) = self.meshes.get(mesh).map_or((0, 0, 0), mesh_counts);
            instances = instances.saturating_add(i);
            vertices = vertices.saturating_add(v);
            triangles = triangles.saturating_add(t);
        }
        for (what, count, limit, option) in [
            (
                "instances",
                instances,
                budget.max_instances.unwrap_or(INSTANCE_LIMIT),
                "--max-instances",
            ),
            (
                "vertices",
                vertices,
                budget.max_vertices.unwrap_or(VERTEX_LIMIT),
                "--max-vertices",
            ),
            (
                "triangles",
                triangles,
                budget.max_triangles.unwrap_or(TRIANGLE_LIMIT),
                "--max-triangles",
            ),
        ] {
            if count > limit {
                return Err(SceneError {
                    file: file.to_path_buf(),
                    line: 0,
                    column: 0,
                    message: format!(
                        "the scene's {} instances build {count} {what}, more than the limit of \
                         {limit} ({option} N raises it)",
                        self.instances.len()
                    ),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_count_what_the_shape_builders_build() {
        let (v, i) = lanterna_passes::shapes::uv_sphere(1.0, 24, 16);
        assert_eq!(
            shape_counts(&MeshShape::Sphere {
                radius: 1.0,
                segments: 24,
                rings: 16
            }),
            (v.len() as u64, i.len() as u64 / 3)
        );
        let (v, i) = lanterna_passes::shapes::torus(1.0, 0.3, 12, 8);
        assert_eq!(
            shape_counts(&MeshShape::Torus {
                major: 1.0,
                minor: 0.3,
                segments: 12,
                sides: 8
            }),
            (v.len() as u64, i.len() as u64 / 3)
        );
        let (v, i) = lanterna_passes::shapes::cube(1.0);
        assert_eq!(
            shape_counts(&MeshShape::Cube { size: 1.0 }),
            (v.len() as u64, i.len() as u64 / 3)
        );
        let (v, i) = lanterna_passes::shapes::plane(1.0, 0.0);
        assert_eq!(
            shape_counts(&MeshShape::Plane { size: 1.0 }),
            (v.len() as u64, i.len() as u64 / 3)
        );
    }
}
