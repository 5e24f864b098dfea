//! What a scene will build, counted from the JSON before anything is
//! built: node transforms are baked into each mesh instance's vertices, so
//! a file of a few kilobytes that places one large mesh under ten thousand
//! nodes would otherwise allocate ten thousand copies of it. The mesh
//! instances (primitives placed by nodes), their vertices and their
//! triangles (lines and points count one each) are each held to a limit,
//! documented and raised through [`LoadOptions`].
//!
//! Sparse accessors are checked here too, with the buffers loaded: their
//! indices strictly increasing and inside the accessor, as glTF 2.0
//! requires (the gltf crate's reader skips values otherwise, silently).

use std::path::Path;

use super::{GltfError, LoadOptions};

/// Mesh primitives a scene may place unless
/// [`LoadOptions::max_instances`] says otherwise: 1,048,576.
pub const INSTANCE_LIMIT: u64 = 1 << 20;
/// Vertices a scene may build (summed over its instances) unless
/// [`LoadOptions::max_vertices`] says otherwise: 33,554,432 (about 2.4 GB
/// of vertex data).
pub const VERTEX_LIMIT: u64 = 1 << 25;
/// Triangles (lines and points counting one each) a scene may hold unless
/// [`LoadOptions::max_triangles`] says otherwise: 16,777,216.
pub const TRIANGLE_LIMIT: u64 = 1 << 24;

/// The triangles (lines, points) `count` vertices or indices make in `mode`.
fn elements(mode: gltf::mesh::Mode, count: u64) -> u64 {
    use gltf::mesh::Mode;
    match mode {
        Mode::Points => count,
        Mode::Lines => count / 2,
        Mode::LineStrip => count.saturating_sub(1),
        Mode::LineLoop => count,
        Mode::Triangles => count / 3,
        Mode::TriangleStrip | Mode::TriangleFan => count.saturating_sub(2),
    }
}

/// Counts scene `scene`'s instances, vertices and triangles against the
/// limits in `options`. The node hierarchy is a forest (checked before).
pub(super) fn check_scene(
    path: &Path,
    doc: &gltf::Document,
    scene: &gltf::Scene,
    options: &LoadOptions,
) -> Result<(), GltfError> {
    let limits = [
        (
            "mesh instances",
            options.max_instances.unwrap_or(INSTANCE_LIMIT),
            "max_instances",
        ),
        (
            "vertices",
            options.max_vertices.unwrap_or(VERTEX_LIMIT),
            "max_vertices",
        ),
        (
            "triangles",
            options.max_triangles.unwrap_or(TRIANGLE_LIMIT),
            "max_triangles",
        ),
    ];
    // Per mesh: (primitives, vertices, triangles) one instance adds.
    let per_mesh: Vec<[u64; 3]> = doc
        .meshes()
        .map(|mesh| {
            mesh.primitives().fold([0u64; 3], |[p, v, t], prim| {
                let vertices = prim
                    .get(&gltf::Semantic::Positions)
                    .map_or(0, |a| a.count() as u64);
                let drawn = prim.indices().map_or(vertices, |a| a.count() as u64);
                // Generated normals and tangents unindex the triangles (a
                // fan becomes a list of three corners a triangle).
                let unindexed = match prim.mode() {
                    gltf::mesh::Mode::TriangleFan => drawn.saturating_mul(3),
                    _ => drawn,
                };
                let built = vertices.max(unindexed);
                [
                    p + 1,
                    v.saturating_add(built),
                    t.saturating_add(elements(prim.mode(), drawn)),
                ]
            })
        })
        .collect();
    let mut total = [0u64; 3];
    let mut stack: Vec<gltf::Node> = scene.nodes().collect();
    while let Some(node) = stack.pop() {
        stack.extend(node.children());
        let Some(mesh) = node.mesh() else { continue };
        let add = per_mesh.get(mesh.index()).copied().unwrap_or_default();
        for (k, (what, limit, option)) in limits.iter().enumerate() {
            total[k] = total[k].saturating_add(add[k]);
            if total[k] > *limit {
                return Err(GltfError::new(
                    path,
                    format!(
                        "scenes[{}] would hold more than the limit of {limit} {what} (reached at \
                         nodes[{}], which places meshes[{}]); LoadOptions::{option} (or the \
                         viewer's --{}) raises it",
                        scene.index(),
                        node.index(),
                        mesh.index(),
                        option.replace('_', "-")
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Every sparse accessor's indices are inside the accessor and strictly
/// increasing, and its index and value arrays inside their buffer views.
pub(super) fn check_sparse(
    path: &Path,
    root: &gltf::json::Root,
    buffers: &[gltf::buffer::Data],
) -> Result<(), GltfError> {
    use gltf::json::accessor::{ComponentType, IndexComponentType};
    use gltf::json::validation::Checked;
    let fail = |message: String| GltfError::new(path, message);
    for (a, accessor) in root.accessors.iter().enumerate() {
        let Some(sparse) = &accessor.sparse else {
            continue;
        };
        let n = sparse.count.0 as usize;
        let Checked::Valid(IndexComponentType(component)) = &sparse.indices.component_type else {
            continue; // the gltf crate's validation names it
        };
        let size = match component {
            ComponentType::U8 => 1,
            ComponentType::U16 => 2,
            ComponentType::U32 => 4,
            _ => {
                return Err(fail(format!(
                    "accessors[{a}].sparse.indices.componentType must be an unsigned byte, \
                     short or int"
                )))
            }
        };
        let bytes = |view: usize, offset: u64, len: u64, what: &str| -> Result<&[u8], GltfError> {
            let v = root.buffer_views.get(view).ok_or_else(|| {
                fail(format!(
                    "accessors[{a}].sparse.{what} uses buffer view {view}, but the file has {}",
                    root.buffer_views.len()
                ))
            })?;
            let start = v.byte_offset.map_or(0, |o| o.0).saturating_add(offset);
            let end = start.saturating_add(len);
            if offset.saturating_add(len) > v.byte_length.0 {
                return Err(fail(format!(
                    "accessors[{a}].sparse.{what} needs {len} bytes from byte {offset} of \
                     bufferViews[{view}], which holds {}",
                    v.byte_length.0
                )));
            }
            buffers
                .get(v.buffer.value())
                .and_then(|b| b.0.get(start as usize..end as usize))
                .ok_or_else(|| {
                    fail(format!(
                        "accessors[{a}].sparse.{what}: bufferViews[{view}] lies outside its buffer"
                    ))
                })
        };
        let indices = bytes(
            sparse.indices.buffer_view.value(),
            sparse.indices.byte_offset.0,
            (n * size) as u64,
            "indices",
        )?;
        if let (Checked::Valid(ty), Checked::Valid(c)) = (&accessor.type_, &accessor.component_type)
        {
            let element = (c.0.size() * ty.multiplicity()) as u64;
            bytes(
                sparse.values.buffer_view.value(),
                sparse.values.byte_offset.0,
                n as u64 * element,
                "values",
            )?;
        }
        let count = accessor.count.0;
        let mut previous: Option<u64> = None;
        for (k, chunk) in indices.chunks_exact(size).enumerate() {
            let index = match size {
                1 => chunk[0] as u64,
                2 => u16::from_le_bytes([chunk[0], chunk[1]]) as u64,
                _ => u32::from_le_bytes([chunk[0], chunk[1], chunk[2], chunk[3]]) as u64,
            };
            if index >= count {
                return Err(fail(format!(
                    "accessors[{a}].sparse.indices[{k}] is {index}, but the accessor has {count} \
                     elements"
                )));
            }
            if previous.is_some_and(|p| index <= p) {
                return Err(fail(format!(
                    "accessors[{a}].sparse.indices[{k}] is {index} after {}: sparse indices must \
                     increase strictly",
                    previous.unwrap_or(0)
                )));
            }
            previous = Some(index);
        }
    }
    Ok(())
}
