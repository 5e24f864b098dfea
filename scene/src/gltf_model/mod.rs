//! glTF 2.0 models (the gltf crate): meshes with positions, normals,
//! tangents and uvs, indices of every width, triangle lists and strips,
//! node transforms (baked into the vertices), and materials mapped onto
//! SPEC.md's.
//!
//! Material mapping: base color factor → `m_D` and `m_A`; base color
//! texture → the diffuse texture; emissive factor → `m_E`; emissive texture
//! → the emission texture. Metal-roughness has no exact Phong equivalent;
//! the documented choice is `m_S = 0.5 (1 − roughness)` and
//! `γ = clamp(2 / roughness⁴ − 2, 1, 1024)` (the Blinn–Phong exponent of
//! the same highlight width), with Blinn–Phong specular.
//!
//! Primitives with tangents or textures use the tangent vertex (64 bytes);
//! the others the 32-byte position/normal/uv vertex: different vertex
//! formats, so different pipelines, each derived by reflection. Missing
//! normals are computed (area-weighted), missing uvs are zero.

use std::path::{Path, PathBuf};

use lanterna::glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use lanterna::mesh::{strip_to_list, Indices};
use lanterna::Topology;
use lanterna_passes::lighting::{Material, Specular, TangentVertex};
use lanterna_passes::shapes::LitVertex;

mod guard;

use guard::Imported;

/// A glTF file that cannot be used.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}: {message}", file.display())]
pub struct GltfError {
    /// The file.
    pub file: PathBuf,
    /// What is wrong.
    pub message: String,
}

/// Vertices in one of the two formats.
#[derive(Debug, Clone)]
pub enum Geometry {
    /// Position, normal, uv.
    Lit(Vec<LitVertex>),
    /// Position, normal, tangent, uv.
    Tangent(Vec<TangentVertex>),
}

/// One drawable primitive, in world space.
#[derive(Debug, Clone)]
pub struct Primitive {
    /// Its vertices.
    pub geometry: Geometry,
    /// Its indices (u8 indices become u16).
    pub indices: Option<Indices>,
    /// List or strip.
    pub topology: Topology,
    /// The mapped material.
    pub material: Material,
    /// Base color texture.
    pub diffuse_texture: Option<image::RgbaImage>,
    /// Emissive texture.
    pub emission_texture: Option<image::RgbaImage>,
}

/// A loaded model: every primitive of the default scene.
#[derive(Debug, Clone)]
pub struct Model {
    /// The primitives.
    pub primitives: Vec<Primitive>,
}

impl Model {
    /// The bounding box of every vertex: (min, max).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.positions().fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), q| (lo.min(q), hi.max(q)),
        )
    }

    /// Every vertex position (node transforms applied).
    pub fn positions(&self) -> impl Iterator<Item = Vec3> + '_ {
        self.primitives
            .iter()
            .flat_map(|p| -> Box<dyn Iterator<Item = Vec3> + '_> {
                match &p.geometry {
                    Geometry::Lit(v) => Box::new(v.iter().map(|v| v.position)),
                    Geometry::Tangent(v) => Box::new(v.iter().map(|v| v.position)),
                }
            })
    }
}

fn to_rgba(data: &gltf::image::Data) -> Option<image::RgbaImage> {
    use gltf::image::Format;
    let px: Vec<u8> = match data.format {
        Format::R8G8B8A8 => data.pixels.clone(),
        Format::R8G8B8 => data
            .pixels
            .chunks_exact(3)
            .flat_map(|c| [c[0], c[1], c[2], 255])
            .collect(),
        Format::R8 => data.pixels.iter().flat_map(|&v| [v, v, v, 255]).collect(),
        Format::R8G8 => data
            .pixels
            .chunks_exact(2)
            .flat_map(|c| [c[0], c[1], 0, 255])
            .collect(),
        _ => return None,
    };
    image::RgbaImage::from_raw(data.width, data.height, px)
}

/// Loads `path` (`.gltf` with its buffers, or `.glb`).
pub fn load(path: &Path) -> Result<Model, GltfError> {
    let bytes = std::fs::read(path).map_err(|e| GltfError {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let base = path.parent().unwrap_or(Path::new("./"));
    from_import(path, guard::import(path, &bytes, Some(base))?)
}

/// Loads a `.glb`, or a `.gltf` whose buffers and images are data URIs,
/// from memory; `name` names it in errors.
pub fn load_bytes(name: &Path, bytes: &[u8]) -> Result<Model, GltfError> {
    from_import(name, guard::import(name, bytes, None)?)
}

fn from_import(path: &Path, (doc, buffers, images): Imported) -> Result<Model, GltfError> {
    let fail = |message: String| GltfError {
        file: path.to_path_buf(),
        message,
    };
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| fail("the file has no scene".into()))?;
    let mut primitives = Vec::new();
    let mut stack: Vec<(gltf::Node, Mat4)> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
    while let Some((node, parent)) = stack.pop() {
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        for child in node.children() {
            stack.push((child, world));
        }
        let Some(mesh) = node.mesh() else { continue };
        for prim in mesh.primitives() {
            let topology = match prim.mode() {
                gltf::mesh::Mode::Triangles => Topology::TRIANGLE_LIST,
                gltf::mesh::Mode::TriangleStrip => Topology::TRIANGLE_STRIP,
                other => return Err(fail(format!("mesh '{}': primitive mode {other:?} is not supported (triangles and strips are)", mesh.name().unwrap_or("?")))),
            };
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let positions: Vec<Vec3> = reader
                .read_positions()
                .ok_or_else(|| {
                    fail(format!(
                        "mesh '{}' has a primitive without positions",
                        mesh.name().unwrap_or("?")
                    ))
                })?
                .map(Vec3::from)
                .collect();
            let indices = reader.read_indices().map(|i| match i {
                gltf::mesh::util::ReadIndices::U8(it) => Indices::U16(it.map(u16::from).collect()),
                gltf::mesh::util::ReadIndices::U16(it) => Indices::U16(it.collect()),
                gltf::mesh::util::ReadIndices::U32(it) => Indices::U32(it.collect()),
            });
            if let Some(i) = &indices {
                let max = match i {
                    Indices::U16(v) => v.iter().map(|&x| x as usize).max(),
                    Indices::U32(v) => v.iter().map(|&x| x as usize).max(),
                };
                if max.is_some_and(|m| m >= positions.len()) {
                    return Err(fail(format!(
                        "mesh '{}': an index is past its {} vertices",
                        mesh.name().unwrap_or("?"),
                        positions.len()
                    )));
                }
            }
            let uvs: Vec<Vec2> = match reader.read_tex_coords(0) {
                Some(t) => t.into_f32().map(Vec2::from).collect(),
                None => vec![Vec2::ZERO; positions.len()],
            };
            let normals: Vec<Vec3> = match reader.read_normals() {
                Some(n) => n.map(Vec3::from).collect(),
                None => computed_normals(&positions, indices.as_ref(), topology),
            };
            let tangents: Option<Vec<Vec4>> =
                reader.read_tangents().map(|t| t.map(Vec4::from).collect());
            if normals.len() != positions.len() || uvs.len() != positions.len() {
                return Err(fail(format!(
                    "mesh '{}': attribute counts differ",
                    mesh.name().unwrap_or("?")
                )));
            }
            // Bake the node transform.
            let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
            let p: Vec<Vec3> = positions
                .iter()
                .map(|&q| world.transform_point3(q))
                .collect();
            let n: Vec<Vec3> = normals
                .iter()
                .map(|&q| (normal_matrix * q).normalize_or_zero())
                .collect();

            let pbr = prim.material().pbr_metallic_roughness();
            let base = Vec4::from(pbr.base_color_factor()).truncate();
            let roughness = pbr.roughness_factor().clamp(0.05, 1.0);
            let material = Material {
                diffuse: base,
                specular: Vec3::splat(0.5 * (1.0 - roughness)),
                exponent: (2.0 / roughness.powi(4) - 2.0).clamp(1.0, 1024.0),
                ambient: base,
                emission: Vec3::from(prim.material().emissive_factor()),
                model: Specular::BlinnPhong,
            };
            let texture = |t: Option<gltf::texture::Texture>| {
                t.and_then(|t| images.get(t.source().index()))
                    .and_then(to_rgba)
            };
            let diffuse_texture = texture(pbr.base_color_texture().map(|i| i.texture()));
            let emission_texture = texture(prim.material().emissive_texture().map(|i| i.texture()));
            let geometry =
                if tangents.is_some() || diffuse_texture.is_some() || emission_texture.is_some() {
                    let t =
                        tangents.unwrap_or_else(|| vec![Vec4::new(1.0, 0.0, 0.0, 1.0); p.len()]);
                    let m3 = Mat3::from_mat4(world);
                    Geometry::Tangent(
                        (0..p.len())
                            .map(|i| TangentVertex {
                                position: p[i],
                                normal: n[i],
                                tangent: (m3 * t[i].truncate()).normalize_or_zero().extend(t[i].w),
                                uv: uvs[i],
                            })
                            .collect(),
                    )
                } else {
                    Geometry::Lit(
                        (0..p.len())
                            .map(|i| LitVertex {
                                position: p[i],
                                normal: n[i],
                                uv: uvs[i],
                            })
                            .collect(),
                    )
                };
            primitives.push(Primitive {
                geometry,
                indices,
                topology,
                material,
                diffuse_texture,
                emission_texture,
            });
        }
    }
    if primitives.is_empty() {
        return Err(fail("the scene has no mesh".into()));
    }
    Ok(Model { primitives })
}

/// Area-weighted vertex normals of a triangle list or strip.
fn computed_normals(p: &[Vec3], indices: Option<&Indices>, topology: Topology) -> Vec<Vec3> {
    let idx: Vec<u32> = match indices {
        Some(Indices::U16(v)) => v.iter().map(|&x| x as u32).collect(),
        Some(Indices::U32(v)) => v.clone(),
        None => (0..p.len() as u32).collect(),
    };
    let list = if topology.primitive == lanterna::Primitive::TriangleStrip {
        match strip_to_list(&Indices::U32(idx)) {
            Indices::U32(v) => v,
            Indices::U16(v) => v.into_iter().map(u32::from).collect(),
        }
    } else {
        idx
    };
    let mut n = vec![Vec3::ZERO; p.len()];
    for t in list.chunks_exact(3) {
        let (a, b, c) = (t[0] as usize, t[1] as usize, t[2] as usize);
        let face = (p[b] - p[a]).cross(p[c] - p[a]);
        for v in [a, b, c] {
            n[v] += face;
        }
    }
    n.into_iter().map(|v| v.normalize_or_zero()).collect()
}

/// Standard base64 (with padding), for data URIs in written glTF files.
pub fn base64(data: &[u8]) -> String {
    const T: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(data.len().div_ceil(3) * 4);
    for c in data.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(T[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// Writes the viewer's demo model: a UV sphere (positions, normals, uvs,
/// u32 indices) twice — one red and rough, one blue, shiny and glowing,
/// moved and scaled by its node — in one self-contained `.gltf`.
pub fn write_demo_model(path: &Path) -> std::io::Result<()> {
    use serde_json::json;
    let (v, i) = lanterna_passes::shapes::uv_sphere(1.0, 48, 24);
    let mut bin: Vec<u8> = Vec::new();
    for q in &v {
        bin.extend(
            [q.position.x, q.position.y, q.position.z]
                .iter()
                .flat_map(|f| f.to_le_bytes()),
        );
    }
    let normals_at = bin.len();
    for q in &v {
        bin.extend(
            [q.normal.x, q.normal.y, q.normal.z]
                .iter()
                .flat_map(|f| f.to_le_bytes()),
        );
    }
    let uvs_at = bin.len();
    for q in &v {
        bin.extend([q.uv.x, q.uv.y].iter().flat_map(|f| f.to_le_bytes()));
    }
    let indices_at = bin.len();
    bin.extend(i.iter().flat_map(|x| x.to_le_bytes()));
    let n = v.len();
    let doc = json!({
        "asset": {"version": "2.0", "generator": "lanterna-samples"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [
            {"name": "red", "mesh": 0, "translation": [-1.1, 0.0, 0.0]},
            {"name": "blue", "mesh": 1, "translation": [1.2, 0.2, 0.0], "scale": [0.8, 0.8, 0.8]}
        ],
        "materials": [
            {"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.25, 0.2, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.9}},
            {"pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.35, 0.8, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.35}, "emissiveFactor": [0.0, 0.03, 0.08]}
        ],
        "meshes": [
            {"name": "sphere", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]},
            {"name": "sphere", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 1}]}
        ],
        "buffers": [{"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64(&bin))}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": normals_at},
            {"buffer": 0, "byteOffset": normals_at, "byteLength": uvs_at - normals_at},
            {"buffer": 0, "byteOffset": uvs_at, "byteLength": indices_at - uvs_at},
            {"buffer": 0, "byteOffset": indices_at, "byteLength": bin.len() - indices_at}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": [-1.0, -1.0, -1.0], "max": [1.0, 1.0, 1.0]},
            {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": n, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5125, "count": i.len(), "type": "SCALAR"}
        ]
    });
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(
        path,
        serde_json::to_string(&doc).map_err(std::io::Error::other)?,
    )
}
