//! glTF 2.0 models (the gltf crate), as real files use them: every
//! primitive mode (fans become lists, line loops strips), every attribute
//! format (floats, and KHR_mesh_quantization's normalized and integer
//! ones), sparse accessors, node transforms baked into the vertices (a
//! mirroring one flips the winding), flat normals where the file has none,
//! MikkTSpace tangents where a normal texture needs them, COLOR_0 and two uv
//! sets, every core material property and the common extensions
//! ([`PbrMaterial`], drawn with the metallic–roughness pass), samplers,
//! images of every bit depth, cameras, and the file's `scene` (or another
//! by index). What is not supported is refused or warned about
//! ([`extensions`]).

use std::path::Path;

use lanterna::glam::{Mat4, Vec3};
use lanterna::mesh::Indices;
use lanterna::Topology;
use lanterna_passes::lighting::{GltfVertex, PbrMaterial};
use serde_json::Value;

mod animation;
mod budget;
mod camera;
mod demo;
mod error;
mod extension_numbers;
pub mod extensions;
mod guard;
mod image_limits;
mod lights;
mod material;
pub mod names;
mod number_rules;
mod options;
mod primitive;
mod rules;
mod spec_rules;
mod uri;
mod variants;

pub use camera::{ModelCamera, Projection};
pub use demo::{base64, write_demo_model};
pub use material::TextureRef;

pub use error::GltfError;
use guard::Imported;
pub use options::{LoadOptions, MODEL_FILE_LIMIT};

/// One drawable primitive, in world space.
#[derive(Debug, Clone)]
pub struct GltfPrimitive {
    /// Its vertices.
    pub vertices: Vec<GltfVertex>,
    /// Its indices (u16 where they fit).
    pub indices: Option<Indices>,
    /// Its topology: triangle list or strip, line list or strip, points.
    pub topology: Topology,
    /// Its material's values.
    pub material: PbrMaterial,
    /// Its material's textures, by [`TextureSlot`](lanterna_passes::lighting::TextureSlot).
    pub textures: [Option<TextureRef>; lanterna_passes::lighting::TextureSlot::COUNT],
    /// Its node transform has a negative determinant: the winding flips.
    pub mirrored: bool,
    /// The centre of its bounding box (blended primitives are drawn back to
    /// front by it).
    pub center: Vec3,
}

/// A loaded model: the primitives of one scene, the images they sample,
/// the scene's cameras, and what the file uses that is not rendered.
#[derive(Debug, Clone)]
pub struct Model {
    /// The primitives.
    pub primitives: Vec<GltfPrimitive>,
    /// Decoded images (RGBA8), by the file's image index; `None` for an
    /// image no material samples (never decoded) or of a format that is
    /// not read.
    pub images: Vec<Option<image::RgbaImage>>,
    /// The cameras placed in the scene, in node order.
    pub cameras: Vec<ModelCamera>,
    /// The KHR_lights_punctual lights placed in the scene, in node order
    /// (at most [`MAX_LIGHTS`](lanterna_passes::lighting::MAX_LIGHTS); a
    /// warning names the rest), as the lighting passes take them: a
    /// light's colour is its `color · intensity / π`.
    pub lights: Vec<lanterna_passes::lighting::Light>,
    /// One line each (`warning: FILE uses EXT (2 materials): ignored`):
    /// what a program should print once.
    pub warnings: Vec<String>,
    /// The scene drawn (its index in the file).
    pub scene: usize,
    /// The file's KHR_materials_variants names, in its order (empty
    /// without the extension).
    pub variants: Vec<String>,
    /// The variant drawn (an index into `variants`); `None`: the default
    /// materials.
    pub variant: Option<usize>,
    /// The file's animations, to pose it at other times; `None` without.
    pub animation: Option<std::sync::Arc<Animator>>,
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
            .flat_map(|p| p.vertices.iter().map(|v| Vec3::from(v.position)))
    }
}

pub use budget::{INSTANCE_LIMIT, TRIANGLE_LIMIT, VERTEX_LIMIT};
pub use image_limits::{IMAGE_BYTES_LIMIT, MAX_IMAGE_SIDE};
pub use primitive::{MAX_VERTEX_COLOR, MAX_VERTEX_COORDINATE};

/// Loads `path` (`.gltf` with its buffers, or `.glb`), its default scene.
pub fn load(path: &Path) -> Result<Model, GltfError> {
    load_with(path, LoadOptions::default())
}

/// Loads `path` with `options`.
pub fn load_with(path: &Path, options: LoadOptions) -> Result<Model, GltfError> {
    if let Some(t) = options.time.filter(|t| !t.is_finite()) {
        return Err(GltfError::new(
            path,
            format!("the time to pose it at is {t}: give a finite number of seconds"),
        ));
    }
    let bytes = lanterna::files::read_bounded(path, options.file_limit())
        .map_err(|e| GltfError::new(path, e.reason()))?;
    let base = path.parent().unwrap_or(Path::new("./"));
    load_from(path, &bytes, Some(base), options)
}

/// Loads a `.glb`, or a `.gltf` whose buffers and images are data URIs,
/// from memory; `name` names it in errors.
pub fn load_bytes(name: &Path, bytes: &[u8]) -> Result<Model, GltfError> {
    load_from(name, bytes, None, LoadOptions::default())
}

fn load_from(
    path: &Path,
    bytes: &[u8],
    base: Option<&Path>,
    options: LoadOptions,
) -> Result<Model, GltfError> {
    let raw = extensions::raw_json(bytes).unwrap_or(Value::Null);
    check_version(path, &raw)?;
    let warnings = extensions::check(path, &raw)?;
    lights::check(path, &raw)?;
    variants::check(path, &raw)?;
    let imported = guard::import(path, (bytes, &raw), base, &options)?;
    from_import(path, imported, &raw, warnings, options)
}

/// glTF 2.0 only: a glTF 1.0 file (or one whose `minVersion` asks for
/// more than 2.0) is named as such rather than failing on its first
/// unfamiliar field.
fn check_version(path: &Path, raw: &Value) -> Result<(), GltfError> {
    let asset = raw.get("asset");
    let field = |name: &str| asset.and_then(|a| a.get(name)).and_then(Value::as_str);
    if let Some(v) = field("version").filter(|v| !v.starts_with("2.")) {
        return Err(GltfError::new(
            path,
            format!(
                "asset.version is '{v}': only glTF 2.0 files are read (convert a glTF 1.0 file \
                 to 2.0 first, for example with gltf-pipeline)"
            ),
        ));
    }
    if let Some(v) = field("minVersion").filter(|v| *v != "2.0") {
        return Err(GltfError::new(
            path,
            format!("asset.minVersion is '{v}': this loader reads glTF 2.0"),
        ));
    }
    Ok(())
}

fn from_import(
    path: &Path,
    (doc, buffers, images): Imported,
    raw: &Value,
    warnings: Vec<String>,
    options: LoadOptions,
) -> Result<Model, GltfError> {
    let fail = |message: String| GltfError::new(path, message);
    let scene = match options.scene {
        Some(k) => doc.scenes().nth(k).ok_or_else(|| {
            fail(format!(
                "there is no scene {k}: the file has {} (0 to {})",
                doc.scenes().len(),
                doc.scenes().len().saturating_sub(1)
            ))
        })?,
        None => doc
            .default_scene()
            .or_else(|| doc.scenes().next())
            .ok_or_else(|| fail("the file has no scene".into()))?,
    };
    let mut warnings = warnings;
    let animations = doc.animations().len();
    if animations > 0 && options.time.is_none() {
        warnings.push(format!(
            "note: {} has {animations} animation(s) of {:.2} s: drawn in its rest pose; \
             --time SECONDS poses it",
            path.file_name().unwrap_or_default().to_string_lossy(),
            animation::duration(&doc)
        ));
    }
    budget::check_scene(path, &doc, &scene, &options)?;
    let scene_index = scene.index();
    let variant_names = variants::names(raw);
    let variant = options
        .variant
        .as_deref()
        .map(|name| variants::choose(path, &variant_names, name))
        .transpose()?;
    if variant.is_none() && !variant_names.is_empty() {
        warnings.push(format!(
            "note: {} has {} material variant(s) ({}): drawn with its default materials; \
             --variant NAME draws one",
            path.file_name().unwrap_or_default().to_string_lossy(),
            variant_names.len(),
            variant_names
                .iter()
                .map(|n| format!("'{n}'"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let Built {
        primitives,
        cameras,
        mut lights,
    } = build(&doc, &buffers, raw, (scene_index, variant), options.time).map_err(fail)?;
    lights::limit(path, &mut lights, &mut warnings);
    if primitives.is_empty() {
        return Err(fail("the scene has no mesh".into()));
    }
    let animation = (animations > 0).then(|| {
        std::sync::Arc::new(Animator {
            duration: animation::duration(&doc),
            doc: doc.clone(),
            buffers: buffers.clone(),
            raw: raw.clone(),
            scene: scene_index,
            variant,
        })
    });
    Ok(Model {
        primitives,
        images,
        cameras,
        lights,
        warnings,
        scene: scene_index,
        variants: variant_names,
        variant,
        animation,
    })
}

/// What a scene places: its primitives, cameras and lights, in node order.
struct Built {
    primitives: Vec<GltfPrimitive>,
    cameras: Vec<ModelCamera>,
    lights: Vec<lanterna_passes::lighting::Light>,
}

/// The primitives, cameras and lights of scene `scene_index` posed at
/// `time`, its primitives drawn with material variant `variant`.
fn build(
    doc: &gltf::Document,
    buffers: &[gltf::buffer::Data],
    raw: &Value,
    (scene_index, variant): (usize, Option<usize>),
    time: Option<f32>,
) -> Result<Built, String> {
    let Some(scene) = doc.scenes().nth(scene_index) else {
        return Err(format!("there is no scene {scene_index}"));
    };
    let raw_materials = raw.get("materials").and_then(Value::as_array);
    let pose = animation::pose(doc, buffers, scene.nodes(), time)?;
    let mut primitives = Vec::new();
    let mut cameras = Vec::new();
    let mut lights = Vec::new();
    let mut stack: Vec<gltf::Node> = scene.nodes().collect();
    stack.reverse();
    while let Some(node) = stack.pop() {
        let mut world = pose.world[node.index()];
        let first = stack.len();
        stack.extend(node.children());
        stack[first..].reverse();
        // A skinned mesh's vertices go through its joints, not its node.
        let joints = node
            .skin()
            .map(|skin| animation::joint_matrices(&skin, buffers, &pose))
            .transpose()?;
        let node_world = world;
        if joints.is_some() {
            world = Mat4::IDENTITY;
        }
        if let Some(c) = node.camera() {
            cameras.push(camera::read(&c, node_world));
        }
        if let Some(l) = node.light() {
            lights.push(lights::read(&l, node_world));
        }
        let Some(mesh) = node.mesh() else { continue };
        for prim in mesh.primitives() {
            let at = match mesh.name() {
                Some(name) => format!(
                    "meshes[{}] ('{name}').primitives[{}]",
                    mesh.index(),
                    prim.index()
                ),
                None => format!("meshes[{}].primitives[{}]", mesh.index(), prim.index()),
            };
            let gm = variants::material(&prim, variant);
            let raw_material = gm.index().and_then(|i| raw_materials?.get(i));
            let (mut material, textures) = material::read(doc, &gm, raw_material);
            // KHR_materials_volume's thickness is in the mesh's space: in
            // world units under the node's (mean) scale.
            material.thickness *= world.determinant().abs().cbrt();
            let cx = primitive::ReadContext {
                buffers,
                world,
                joints: joints.as_deref(),
                // Normal textures (the clearcoat's too) and
                // KHR_materials_anisotropy's grain lie in the tangent frame.
                needs_tangents: {
                    use lanterna_passes::lighting::TextureSlot;
                    textures[TextureSlot::Normal as usize].is_some()
                        || textures[TextureSlot::ClearcoatNormal as usize].is_some()
                        || material.anisotropy_strength > 0.0
                },
            };
            let geometry = primitive::read(&prim, &at, &cx)?;
            // Finite data under finite transforms can still overflow
            // (1e30 scaled by 1e30), or land where projection does (a
            // translation of 3e38): refused, not drawn as nothing.
            let placed = primitive::MAX_VERTEX_COORDINATE;
            if let Some(k) = geometry.vertices.iter().position(|v| {
                !v.position
                    .iter()
                    .all(|x| x.is_finite() && x.abs() <= placed)
            }) {
                return Err(format!(
                    "{at}: vertex {k} is at {:?} once placed by nodes[{}] (its transforms or \
                     joints carry it past ±{placed:e}, where projection overflows 32-bit floats)",
                    geometry.vertices[k].position,
                    node.index()
                ));
            }
            // Nothing to draw (no vertices, or an index list of none).
            if geometry.vertices.is_empty()
                || geometry.indices.as_ref().is_some_and(|i| i.is_empty())
            {
                continue;
            }
            let (lo, hi) = geometry.vertices.iter().fold(
                (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
                |(lo, hi), v| (lo.min(v.position.into()), hi.max(v.position.into())),
            );
            primitives.push(GltfPrimitive {
                vertices: geometry.vertices,
                indices: geometry.indices,
                topology: geometry.topology,
                material,
                textures,
                mirrored: world.determinant() < 0.0,
                center: (lo + hi) / 2.0,
            });
        }
    }
    Ok(Built {
        primitives,
        cameras,
        lights,
    })
}

/// A model's animations, kept to pose it again at other times (a window
/// plays them): the document and its buffers.
pub struct Animator {
    doc: gltf::Document,
    buffers: Vec<gltf::buffer::Data>,
    raw: Value,
    scene: usize,
    variant: Option<usize>,
    /// The longest animation's length, seconds.
    pub duration: f32,
}

impl std::fmt::Debug for Animator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Animator")
            .field("duration", &self.duration)
            .finish_non_exhaustive()
    }
}

impl Animator {
    /// Every primitive's vertices at `time` (seconds, clamped to the
    /// keys), in the order and with the counts of [`Model::primitives`].
    pub fn pose(&self, time: f32) -> Result<Vec<Vec<GltfVertex>>, String> {
        let built = build(
            &self.doc,
            &self.buffers,
            &self.raw,
            (self.scene, self.variant),
            Some(time),
        )?;
        Ok(built.primitives.into_iter().map(|p| p.vertices).collect())
    }
}
