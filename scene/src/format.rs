//! The scene file format (TOML, read with serde): what each field means and
//! what values it takes. Unknown fields are errors.

use serde::Deserialize;
use toml::Spanned;

/// A whole scene file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Image size.
    #[serde(default)]
    pub output: OutputDesc,
    /// The camera.
    pub camera: CameraDesc,
    /// Lights (at most 8).
    #[serde(default)]
    pub lights: Vec<LightDesc>,
    /// The ambient model.
    pub ambient: AmbientDesc,
    /// Materials by name.
    #[serde(default)]
    pub materials: std::collections::BTreeMap<String, Spanned<MaterialDesc>>,
    /// Meshes by name.
    #[serde(default)]
    pub meshes: std::collections::BTreeMap<String, MeshDesc>,
    /// What is drawn: a mesh with a material, translated.
    #[serde(default)]
    pub instances: Vec<InstanceDesc>,
    /// Ray-traced shadows and ambient occlusion (none by default).
    #[serde(default)]
    pub ray_tracing: RayTracingDesc,
}

/// `[ray_tracing]`: `shadows = true` for shadows of every light (hard, or
/// soft for a light with a `radius` or `angular_radius`, with
/// `shadow_strata`² rays a pixel, 1 to 16, default 4);
/// `ambient_occlusion = true` for ambient occlusion of the ambient and
/// image-based terms, with `occlusion_radius` (world units, above 0;
/// default 1) and `occlusion_strata` (strata² rays a pixel, 1 to 64;
/// default 4). Only glTF and `model = "pbr"` triangles cast and receive;
/// a device without ray queries draws without, after a warning.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RayTracingDesc {
    /// Shadows.
    #[serde(default)]
    pub shadows: bool,
    /// Strata a side of a soft shadow's rays.
    pub shadow_strata: Option<Spanned<u32>>,
    /// Ambient occlusion.
    #[serde(default)]
    pub ambient_occlusion: bool,
    /// How far an occluder counts.
    pub occlusion_radius: Option<Spanned<f32>>,
    /// Strata a side of the rays.
    pub occlusion_strata: Option<Spanned<u32>>,
}

/// `[output]`: width and height in pixels (1 to 8192), and the tone map
/// (`none`, the default: the radiance clamped, as the seed's lessons
/// compare it; `neutral`, `aces`, `aces-boost`) with its `exposure`
/// (default 1).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputDesc {
    /// Width.
    pub width: Spanned<u32>,
    /// Height.
    pub height: Spanned<u32>,
    /// Tone map.
    pub tonemap: Option<Spanned<String>>,
    /// Exposure factor (1e-4 to 1e4).
    pub exposure: Option<Spanned<f32>>,
}

impl Default for OutputDesc {
    fn default() -> Self {
        OutputDesc {
            width: Spanned::new(0..0, 512),
            height: Spanned::new(0..0, 512),
            tonemap: None,
            exposure: None,
        }
    }
}

/// `[camera]`: a right-handed perspective camera (Vulkan clip space).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDesc {
    /// Eye position.
    pub eye: [f32; 3],
    /// Point looked at.
    pub target: [f32; 3],
    /// Up vector (default +Y).
    #[serde(default = "up")]
    pub up: [f32; 3],
    /// Vertical field of view in degrees, 1 to 179 (default 45).
    #[serde(default = "fov")]
    pub fov: Spanned<f32>,
    /// Near plane (default 0.1).
    #[serde(default = "near")]
    pub near: Spanned<f32>,
    /// Far plane (default 100).
    #[serde(default = "far")]
    pub far: Spanned<f32>,
}

fn up() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}
fn fov() -> Spanned<f32> {
    Spanned::new(0..0, 45.0)
}
fn near() -> Spanned<f32> {
    Spanned::new(0..0, 0.1)
}
fn far() -> Spanned<f32> {
    Spanned::new(0..0, 100.0)
}

/// `[[lights]]`: `type` is `directional` (toward, color), `point`
/// (position, color, range) or `spot` (position, direction, color, range,
/// inner, outer in degrees). With `[ray_tracing] shadows = true`, a point
/// or spot light's `radius` or a directional light's `angular_radius`
/// (degrees) makes its shadow soft.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightDesc {
    /// `directional`, `point` or `spot`.
    #[serde(rename = "type")]
    pub kind: Spanned<String>,
    /// Toward the light (directional).
    pub toward: Option<[f32; 3]>,
    /// Position (point, spot).
    pub position: Option<[f32; 3]>,
    /// Direction the spot points along.
    pub direction: Option<[f32; 3]>,
    /// Color.
    pub color: [f32; 3],
    /// Range, > 0 (point, spot).
    pub range: Option<Spanned<f32>>,
    /// Inner cone angle, degrees (spot).
    pub inner: Option<Spanned<f32>>,
    /// Outer cone angle, degrees (spot; more than inner, under 90).
    pub outer: Option<Spanned<f32>>,
    /// The ball it is (point, spot; world units, default 0: a point): its
    /// ray-traced shadow is soft.
    pub radius: Option<Spanned<f32>>,
    /// The disc it is (directional; degrees, 0 to 45, default 0): its
    /// ray-traced shadow is soft.
    pub angular_radius: Option<Spanned<f32>>,
}

/// `[ambient]`: `model` is `constant` (color), `hemispheric` (up, down,
/// direction), `sh1` (base, dx, dy, dz), `sh2` or `cubemap` (environment).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AmbientDesc {
    /// The model.
    pub model: Spanned<String>,
    /// `l_A` (constant).
    pub color: Option<[f32; 3]>,
    /// `l_U` (hemispheric).
    pub up: Option<[f32; 3]>,
    /// `l_D` (hemispheric).
    pub down: Option<[f32; 3]>,
    /// `d` (hemispheric; default +Y).
    pub direction: Option<[f32; 3]>,
    /// `l_C` (sh1).
    pub base: Option<[f32; 3]>,
    /// `Δl_x` (sh1).
    pub dx: Option<[f32; 3]>,
    /// `Δl_y` (sh1).
    pub dy: Option<[f32; 3]>,
    /// `Δl_z` (sh1).
    pub dz: Option<[f32; 3]>,
    /// The environment (sh2, cubemap).
    pub environment: Option<EnvironmentDesc>,
    /// Draw the environment behind the scene (sh2, cubemap; default false).
    pub background: Option<Spanned<bool>>,
}

/// An environment: `kind` is `file` (path, relative to the scene file;
/// equirectangular, e.g. Radiance .hdr; `rotation` in degrees about +Y,
/// default 90, as the Khronos Sample Renderer's environment rotation),
/// `sky_ground` (sky, ground) or `sunny_sky` (sun, radiance, radius in
/// degrees).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentDesc {
    /// The kind.
    pub kind: Spanned<String>,
    /// Image path (file).
    pub path: Option<Spanned<String>>,
    /// Turn about +Y in degrees (file; default 90, the Khronos Sample
    /// Renderer's default environment rotation).
    pub rotation: Option<Spanned<f32>>,
    /// Sky radiance (sky_ground).
    pub sky: Option<[f32; 3]>,
    /// Ground radiance (sky_ground).
    pub ground: Option<[f32; 3]>,
    /// Toward the sun (sunny_sky).
    pub sun: Option<[f32; 3]>,
    /// Sun radiance (sunny_sky).
    pub radiance: Option<[f32; 3]>,
    /// Sun angular radius, degrees (sunny_sky; default 5).
    pub radius: Option<f32>,
}

/// `[materials.NAME]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialDesc {
    /// `phong` (default: docs/lighting.md's Phong or Blinn–Phong material) or `pbr`
    /// (glTF's metallic–roughness: `base_color`, `metallic`, `roughness`,
    /// `emission`).
    pub model: Option<Spanned<String>>,
    /// `m_D` (phong; required).
    pub diffuse: Option<[f32; 3]>,
    /// Base colour `b` (pbr; required).
    pub base_color: Option<[f32; 3]>,
    /// Metallic, 0 to 1 (pbr; default 0).
    pub metallic: Option<Spanned<f32>>,
    /// Roughness, 0 to 1 (pbr; default 0.5).
    pub roughness: Option<Spanned<f32>>,
    /// `m_S` (default 0).
    #[serde(default)]
    pub specular: [f32; 3],
    /// `γ` (default 32; ≥ 1).
    #[serde(default = "exponent")]
    pub exponent: Spanned<f32>,
    /// `m_A` (default `m_D`).
    pub ambient: Option<[f32; 3]>,
    /// `m_E` (default 0).
    #[serde(default)]
    pub emission: [f32; 3],
    /// `phong` (default) or `blinn_phong`.
    #[serde(default)]
    pub specular_model: SpecularModel,
}

fn exponent() -> Spanned<f32> {
    Spanned::new(0..0, 32.0)
}

/// The specular model.
#[derive(Debug, Default, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SpecularModel {
    /// Phong.
    #[default]
    Phong,
    /// Blinn–Phong.
    BlinnPhong,
}

/// `[meshes.NAME]`: `shape` is `sphere` (radius, segments, rings),
/// `plane` (size), `cube` (size), `torus` (major, minor, segments, sides)
/// or `gltf` (path, relative to the scene file; the file's materials are
/// used unless the instance names one).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshDesc {
    /// `sphere` or `plane`.
    pub shape: Spanned<String>,
    /// Sphere radius (> 0, default 0.5).
    pub radius: Option<Spanned<f32>>,
    /// Sphere longitude segments (3 to 1024, default 64).
    pub segments: Option<Spanned<u32>>,
    /// Sphere latitude rings (2 to 1024, default 32).
    pub rings: Option<Spanned<u32>>,
    /// Plane or cube side length (> 0).
    pub size: Option<Spanned<f32>>,
    /// Torus ring radius (> 0, default 1).
    pub major: Option<Spanned<f32>>,
    /// Torus tube radius (> 0, less than major; default 0.3).
    pub minor: Option<Spanned<f32>>,
    /// Torus sides around the tube (3 to 1024, default 16).
    pub sides: Option<Spanned<u32>>,
    /// glTF file.
    pub path: Option<Spanned<String>>,
}

/// `[[instances]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstanceDesc {
    /// A mesh name.
    pub mesh: Spanned<String>,
    /// A material name (required for procedural meshes; for glTF meshes it
    /// replaces the file's materials).
    pub material: Option<Spanned<String>>,
    /// Translation (default 0).
    #[serde(default)]
    pub translation: [f32; 3],
    /// Rotation in degrees about X, then Y, then Z (default 0).
    #[serde(default)]
    pub rotation: [f32; 3],
    /// Uniform scale, 0.0001 to 10000 (default 1).
    #[serde(default = "one")]
    pub scale: Spanned<f32>,
}

fn one() -> Spanned<f32> {
    Spanned::new(0..0, 1.0)
}
