//! One glTF primitive read into [`GltfVertex`]es: every attribute format
//! (float, and KHR_mesh_quantization's normalized and integer ones), sparse
//! accessors (the gltf crate's reader), every primitive mode (fans become
//! lists, line loops strips), flat normals where the file has none, and
//! MikkTSpace tangents where a normal texture needs them and the file has
//! none.

use lanterna::glam::{Mat3, Mat4, Vec3, Vec4};
use lanterna::mesh::{strip_to_list, Indices};
use lanterna::{Primitive as Kind, Topology};
use lanterna_passes::lighting::GltfVertex;

/// A primitive's geometry in world space.
pub(super) struct Geometry {
    pub vertices: Vec<GltfVertex>,
    pub indices: Option<Indices>,
    pub topology: Topology,
}

/// What a primitive's reading needs besides the primitive.
pub(super) struct ReadContext<'a> {
    pub buffers: &'a [gltf::buffer::Data],
    pub world: Mat4,
    /// A skinned primitive's joint matrices (its node's world is then
    /// identity).
    pub joints: Option<&'a [Mat4]>,
    pub needs_tangents: bool,
}

/// The largest magnitude of a vertex attribute's number (a position, a
/// normal, a texture coordinate): squared, as projection and lighting
/// square them, it stays within 32-bit floats.
pub const MAX_VERTEX_COORDINATE: f32 = 1e15;

/// The largest vertex colour component: a linear multiplier of the base
/// colour (as the Khronos renderer draws it: above 1 brightens), not past
/// half floats' range.
pub const MAX_VERTEX_COLOR: f32 = 65504.0;

/// Reads `prim`; `at` names it in errors (`meshes[2] ('hull').primitives[0]`).
/// Every number read must be finite, and the index count must suit the
/// mode (a multiple of 3 for triangles, of 2 for lines, enough for a
/// strip or fan), as glTF 2.0 requires.
pub(super) fn read(prim: &gltf::Primitive, at: &str, cx: &ReadContext) -> Result<Geometry, String> {
    let mesh_name = at;
    let buffers = cx.buffers;
    let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
    let positions: Vec<[f32; 3]> = attribute(prim, &gltf::Semantic::Positions, buffers, at)
        .ok_or_else(|| format!("{at} has no POSITION attribute"))??;
    let n = positions.len();
    let normals = attribute::<3>(prim, &gltf::Semantic::Normals, buffers, at).transpose()?;
    let tangents = attribute::<4>(prim, &gltf::Semantic::Tangents, buffers, at).transpose()?;
    let uv0 = attribute::<2>(prim, &gltf::Semantic::TexCoords(0), buffers, at).transpose()?;
    let uv1 = attribute::<2>(prim, &gltf::Semantic::TexCoords(1), buffers, at).transpose()?;
    let colors: Option<Vec<[f32; 4]>> = reader.read_colors(0).map(|c| c.into_rgba_f32().collect());
    if let Some(k) = colors
        .iter()
        .flatten()
        .position(|c| !c.iter().all(|x| (0.0..=MAX_VERTEX_COLOR).contains(x)))
    {
        return Err(format!(
            "{at}: COLOR_0 element {k} is {:?}: vertex colours are linear multipliers, 0 to \
             {MAX_VERTEX_COLOR}",
            colors.as_ref().map(|c| c[k]).unwrap_or_default()
        ));
    }
    for (what, len) in [
        ("NORMAL", normals.as_ref().map(Vec::len)),
        ("TANGENT", tangents.as_ref().map(Vec::len)),
        ("TEXCOORD_0", uv0.as_ref().map(Vec::len)),
        ("TEXCOORD_1", uv1.as_ref().map(Vec::len)),
        ("COLOR_0", colors.as_ref().map(Vec::len)),
    ] {
        if len.is_some_and(|l| l != n) {
            return Err(format!(
                "{mesh_name}: {what} has {} elements, POSITION {n}",
                len.unwrap_or(0)
            ));
        }
    }
    let indices: Option<Vec<u32>> = reader
        .read_indices()
        .map(|i| i.into_u32().collect::<Vec<u32>>());
    if let Some(i) = &indices {
        if let Some(&bad) = i.iter().find(|&&x| x as usize >= n) {
            return Err(format!("{mesh_name}: index {bad} is past its {n} vertices"));
        }
    }
    let mut vertices: Vec<GltfVertex> = (0..n)
        .map(|k| GltfVertex {
            position: positions[k],
            normal: normals.as_ref().map_or([0.0; 3], |v| v[k]),
            tangent: tangents.as_ref().map_or([0.0; 4], |v| v[k]),
            uv0: uv0.as_ref().map_or([0.0; 2], |v| v[k]),
            uv1: uv1.as_ref().map_or([0.0; 2], |v| v[k]),
            color: colors.as_ref().map_or([1.0; 4], |v| v[k]),
        })
        .collect();
    if let Some(joints) = cx.joints {
        skin(&reader, &mut vertices, joints, mesh_name)?;
    }
    use gltf::mesh::Mode;
    check_count(
        prim.mode(),
        indices.as_ref().map_or(n, Vec::len),
        indices.is_some(),
        at,
    )?;
    let order = || indices.clone().unwrap_or_else(|| (0..n as u32).collect());
    let (mut indices, topology) = match prim.mode() {
        Mode::Points => (indices, point_topology(Kind::PointList)),
        Mode::Lines => (indices, point_topology(Kind::LineList)),
        Mode::LineStrip => (indices, point_topology(Kind::LineStrip)),
        Mode::LineLoop => {
            let mut i = order();
            if let Some(&first) = i.first() {
                i.push(first);
            }
            (Some(i), point_topology(Kind::LineStrip))
        }
        Mode::Triangles => (indices, Topology::TRIANGLE_LIST),
        Mode::TriangleStrip => (indices, Topology::TRIANGLE_STRIP),
        Mode::TriangleFan => {
            let i = order();
            let list: Vec<u32> = (2..i.len()).flat_map(|k| [i[0], i[k - 1], i[k]]).collect();
            (Some(list), Topology::TRIANGLE_LIST)
        }
    };
    let triangles = matches!(topology.primitive, Kind::TriangleList | Kind::TriangleStrip);
    let needs_normals = normals.is_none() && triangles;
    let needs_tangents = tangents.is_none() && triangles && cx.needs_tangents;
    if needs_normals || needs_tangents {
        // Both are per face corner: draw the triangles unindexed.
        let mut list = indices.take().unwrap_or_else(|| (0..n as u32).collect());
        if topology.primitive == Kind::TriangleStrip {
            list = match strip_to_list(&Indices::U32(list)) {
                Indices::U32(v) => v,
                Indices::U16(v) => v.into_iter().map(u32::from).collect(),
            };
        }
        list.truncate(list.len() / 3 * 3);
        vertices = list.iter().map(|&k| vertices[k as usize]).collect();
        if needs_normals {
            for tri in vertices.chunks_exact_mut(3) {
                let p = |k: usize| Vec3::from(tri[k].position);
                let face = (p(1) - p(0)).cross(p(2) - p(0)).normalize_or_zero();
                for v in tri.iter_mut() {
                    v.normal = face.to_array();
                }
            }
        }
        if needs_tangents {
            let mut faces = Faces(&mut vertices);
            if !mikktspace::generate_tangents(&mut faces) {
                log::warn!("{mesh_name}: MikkTSpace could not generate tangents");
            }
        }
        return Ok(Geometry {
            vertices: transformed(vertices, cx.world),
            indices: None,
            topology: Topology::TRIANGLE_LIST,
        });
    }
    Ok(Geometry {
        vertices: transformed(vertices, cx.world),
        indices: indices.map(narrow),
        topology,
    })
}

/// Blends each vertex by its JOINTS_0 and WEIGHTS_0 over `joints`.
fn skin<'a, 's, F>(
    reader: &gltf::mesh::Reader<'a, 's, F>,
    vertices: &mut [GltfVertex],
    joints: &[Mat4],
    mesh_name: &str,
) -> Result<(), String>
where
    F: Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
{
    let (Some(j), Some(w)) = (reader.read_joints(0), reader.read_weights(0)) else {
        return Ok(()); // a skin on a mesh without weights: drawn unskinned
    };
    let j: Vec<[u16; 4]> = j.into_u16().collect();
    let w: Vec<[f32; 4]> = w.into_f32().collect();
    if j.len() != vertices.len() || w.len() != vertices.len() {
        return Err(format!(
            "{mesh_name}: JOINTS_0/WEIGHTS_0 have {}/{} elements, POSITION {}",
            j.len(),
            w.len(),
            vertices.len()
        ));
    }
    let mut w = w;
    let mut unnormalized = 0usize;
    for (k, weights) in w.iter_mut().enumerate() {
        let sum: f32 = weights.iter().sum();
        let usable = weights.iter().all(|x| x.is_finite() && *x >= 0.0) && sum > 0.0;
        if !(usable && sum.is_finite()) {
            return Err(format!(
                "{mesh_name}: WEIGHTS_0 element {k} is {weights:?}: skin weights must be finite, \
                 not negative, not all 0, and sum to a finite number"
            ));
        }
        // glTF: the weights of a vertex sum to 1 (glTF-Validator reports
        // others); normalized here, with one warning a mesh.
        if (sum - 1.0).abs() > 2e-3 {
            unnormalized += 1;
            weights.iter_mut().for_each(|x| *x /= sum);
        }
    }
    if unnormalized > 0 {
        log::warn!(
            "{mesh_name}: the WEIGHTS_0 of {unnormalized} vertices do not sum to 1: normalized"
        );
    }
    for (k, v) in vertices.iter_mut().enumerate() {
        let mut m = Mat4::ZERO;
        for c in 0..4 {
            let joint = joints.get(j[k][c] as usize).ok_or_else(|| {
                format!(
                    "{mesh_name}: joint {} of vertex {k} is past the skin's {} joints",
                    j[k][c],
                    joints.len()
                )
            })?;
            m += *joint * w[k][c];
        }
        place(v, m);
    }
    Ok(())
}

fn point_topology(primitive: Kind) -> Topology {
    Topology {
        primitive,
        restart: false,
    }
}

/// u16 indices where they fit.
fn narrow(i: Vec<u32>) -> Indices {
    if i.iter().all(|&x| x < u16::MAX as u32) {
        Indices::U16(i.into_iter().map(|x| x as u16).collect())
    } else {
        Indices::U32(i)
    }
}

/// The vertices with the node transform baked in: positions by `world`,
/// normals by its inverse transpose, tangents by its upper 3×3.
fn transformed(mut vertices: Vec<GltfVertex>, world: Mat4) -> Vec<GltfVertex> {
    for v in &mut vertices {
        place(v, world);
    }
    vertices
}

/// Moves one vertex by `m`: its position by `m`, its normal by the inverse
/// transpose of the upper 3×3, its tangent by the 3×3 (handedness kept).
fn place(v: &mut GltfVertex, m: Mat4) {
    let m3 = Mat3::from_mat4(m);
    v.position = m.transform_point3(Vec3::from(v.position)).to_array();
    v.normal = (m3.inverse().transpose() * Vec3::from(v.normal))
        .normalize_or_zero()
        .to_array();
    let t = Vec4::from(v.tangent);
    v.tangent = (m3 * t.truncate())
        .normalize_or_zero()
        .extend(t.w)
        .to_array();
}

/// An attribute as floats, from any component type the glTF 2.0 core or
/// KHR_mesh_quantization allows: floats as they are, normalized integers
/// mapped to [0, 1] or [−1, 1], other integers converted; sparse
/// accessors applied. `None`: absent.
fn attribute<const N: usize>(
    prim: &gltf::Primitive,
    semantic: &gltf::Semantic,
    buffers: &[gltf::buffer::Data],
    at: &str,
) -> Option<Result<Vec<[f32; N]>, String>> {
    let accessor = prim.get(semantic)?;
    let m = accessor.dimensions().multiplicity();
    if m < N || m > 4 {
        return Some(Err(format!(
            "accessor {} ({semantic:?}) has {:?} elements, {N} components needed",
            accessor.index(),
            accessor.dimensions()
        )));
    }
    use gltf::accessor::DataType;
    let norm = accessor.normalized();
    let flat = match accessor.data_type() {
        DataType::F32 => components::<f32>(&accessor, buffers, |x| x),
        DataType::U8 if norm => components::<u8>(&accessor, buffers, |x| x as f32 / 255.0),
        DataType::U16 if norm => components::<u16>(&accessor, buffers, |x| x as f32 / 65535.0),
        DataType::I8 if norm => {
            components::<i8>(&accessor, buffers, |x| (x as f32 / 127.0).max(-1.0))
        }
        DataType::I16 if norm => {
            components::<i16>(&accessor, buffers, |x| (x as f32 / 32767.0).max(-1.0))
        }
        DataType::U8 => components::<u8>(&accessor, buffers, |x| x as f32),
        DataType::U16 => components::<u16>(&accessor, buffers, |x| x as f32),
        DataType::I8 => components::<i8>(&accessor, buffers, |x| x as f32),
        DataType::I16 => components::<i16>(&accessor, buffers, |x| x as f32),
        DataType::U32 => components::<u32>(&accessor, buffers, |x| x as f32),
    };
    let Some(flat) = flat else {
        return Some(Err(format!(
            "{at}: accessors[{}] ({semantic:?}) cannot be read",
            accessor.index()
        )));
    };
    if let Some(k) = flat
        .iter()
        .position(|x| !(x.is_finite() && x.abs() <= MAX_VERTEX_COORDINATE))
    {
        return Some(Err(format!(
            "{at}: {} (accessors[{}]) element {} is {}: vertex data must be finite and within \
             ±{MAX_VERTEX_COORDINATE:e} (past that, projection overflows 32-bit floats)",
            semantic.to_string(),
            accessor.index(),
            k / m,
            flat[k]
        )));
    }
    Some(Ok(flat
        .chunks_exact(m)
        .map(|c| std::array::from_fn(|k| c[k]))
        .collect()))
}

/// glTF 2.0's rule for a primitive's vertex (or index) count by mode: a
/// multiple of 3 for triangles and of 2 for lines, at least 2 for a line
/// strip or loop and 3 for a triangle strip or fan (0 draws nothing).
fn check_count(
    mode: gltf::mesh::Mode,
    count: usize,
    indexed: bool,
    at: &str,
) -> Result<(), String> {
    use gltf::mesh::Mode;
    let what = if indexed { "indices" } else { "vertices" };
    let (ok, rule) = match mode {
        Mode::Points => (true, ""),
        Mode::Lines => (count.is_multiple_of(2), "a multiple of 2 for LINES"),
        Mode::LineStrip | Mode::LineLoop => (count != 1, "at least 2 for a line strip or loop"),
        Mode::Triangles => (count.is_multiple_of(3), "a multiple of 3 for TRIANGLES"),
        Mode::TriangleStrip | Mode::TriangleFan => (
            count == 0 || count >= 3,
            "at least 3 for a triangle strip or fan",
        ),
    };
    if ok {
        Ok(())
    } else {
        Err(format!("{at} has {count} {what}; glTF requires {rule}"))
    }
}

/// Every component of every element of `accessor`, converted by `f`.
fn components<T: gltf::accessor::Item + Copy>(
    accessor: &gltf::Accessor,
    buffers: &[gltf::buffer::Data],
    f: impl Fn(T) -> f32,
) -> Option<Vec<f32>> {
    use gltf::accessor::{Dimensions, Iter};
    let get = |b: gltf::Buffer| buffers.get(b.index()).map(|d| &d.0[..]);
    let a = accessor.clone();
    Some(match accessor.dimensions() {
        Dimensions::Scalar => Iter::<T>::new(a, get)?.map(f).collect(),
        Dimensions::Vec2 => Iter::<[T; 2]>::new(a, get)?
            .flat_map(|c| c.map(&f))
            .collect(),
        Dimensions::Vec3 => Iter::<[T; 3]>::new(a, get)?
            .flat_map(|c| c.map(&f))
            .collect(),
        Dimensions::Vec4 => Iter::<[T; 4]>::new(a, get)?
            .flat_map(|c| c.map(&f))
            .collect(),
        _ => return None,
    })
}

/// Unindexed triangles for MikkTSpace.
struct Faces<'a>(&'a mut [GltfVertex]);

impl mikktspace::Geometry for Faces<'_> {
    fn num_faces(&self) -> usize {
        self.0.len() / 3
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.0[face * 3 + vert].position
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.0[face * 3 + vert].normal
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.0[face * 3 + vert].uv0
    }
    fn set_tangent_encoded(&mut self, tangent: [f32; 4], face: usize, vert: usize) {
        // MikkTSpace's sign is for texture coordinates whose v grows
        // upward; glTF's v grows downward, so the bitangent glTF defines
        // (cross(normal, tangent.xyz) * w, as file tangents are read) needs
        // the sign flipped, as the Khronos Sample Renderer flips it.
        let [x, y, z, w] = tangent;
        self.0[face * 3 + vert].tangent = [x, y, z, -w];
    }
}
