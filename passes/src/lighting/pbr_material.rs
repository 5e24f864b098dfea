//! glTF 2.0 materials on the metallic–roughness pass: the vertex every glTF
//! primitive is drawn with ([`GltfVertex`]), the material's factors, modes
//! and texture slots ([`PbrMaterial`]) and its uniform block; the declared
//! draw with the pipeline state the material asks for is
//! [`PbrLighting::draw`](super::PbrLighting::draw) (`pbr_draw.rs`).

use lanterna::glam::{Vec3, Vec4};
use lanterna::{Image, Sampler, Vertex};

pub use super::texture_slot::{TextureSlot, TextureUse};

/// The vertex of glTF primitives (72 bytes): position, normal, tangent
/// (w: handedness), TEXCOORD_0, TEXCOORD_1 and COLOR_0. Feeds `gltf.vert`'s
/// `inPosition`, `inNormal`, `inTangent`, `inUV0`, `inUV1`, `inColor`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Vertex)]
pub struct GltfVertex {
    /// Position (world space once node transforms are baked).
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
    /// Unit tangent along +u, w = ±1 the bitangent's sign; zero when the
    /// material has no normal texture.
    pub tangent: [f32; 4],
    /// TEXCOORD_0.
    pub uv0: [f32; 2],
    /// TEXCOORD_1.
    pub uv1: [f32; 2],
    /// COLOR_0 (white when absent).
    pub color: [f32; 4],
}

impl From<&crate::shapes::LitVertex> for GltfVertex {
    /// A procedural shape's vertex drawn by the metallic–roughness pass:
    /// white, both uv sets the shape's, no tangent.
    fn from(v: &crate::shapes::LitVertex) -> Self {
        GltfVertex {
            position: v.position.to_array(),
            normal: v.normal.to_array(),
            uv0: v.uv.to_array(),
            uv1: v.uv.to_array(),
            color: [1.0; 4],
            ..GltfVertex::default()
        }
    }
}

/// glTF's `alphaMode`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum AlphaMode {
    /// Alpha ignored.
    #[default]
    Opaque,
    /// Fragments with alpha below the cutoff are discarded, the rest opaque.
    Mask(f32),
    /// Blended over what is behind ("over"), depth not written.
    Blend,
}

/// A glTF 2.0 material's values (the textures themselves are bound at
/// draw time, [`PbrTextures`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PbrMaterial {
    /// `baseColorFactor` (linear RGBA).
    pub base_color: Vec4,
    /// `metallicFactor`.
    pub metallic: f32,
    /// `roughnessFactor`.
    pub roughness: f32,
    /// `emissiveFactor` × KHR_materials_emissive_strength.
    pub emissive: Vec3,
    /// `normalTexture.scale`.
    pub normal_scale: f32,
    /// `occlusionTexture.strength`.
    pub occlusion_strength: f32,
    /// `alphaMode` (with `alphaCutoff`).
    pub alpha: AlphaMode,
    /// `doubleSided`: no culling, back faces lit from behind.
    pub double_sided: bool,
    /// KHR_materials_unlit: base colour only.
    pub unlit: bool,
    /// KHR_materials_ior's index of refraction (1.5: the dielectric's f0 is
    /// 0.04).
    pub ior: f32,
    /// KHR_materials_specular's `specularFactor` (the dielectric's specular
    /// weight).
    pub specular: f32,
    /// KHR_materials_specular's `specularColorFactor` (linear RGB, scaling
    /// the dielectric's f0).
    pub specular_color: Vec3,
    /// KHR_materials_clearcoat's `clearcoatFactor` (0: no layer).
    pub clearcoat: f32,
    /// KHR_materials_clearcoat's `clearcoatRoughnessFactor`.
    pub clearcoat_roughness: f32,
    /// KHR_materials_clearcoat's `clearcoatNormalTexture.scale`.
    pub clearcoat_normal_scale: f32,
    /// KHR_materials_transmission's `transmissionFactor` (0: opaque): the
    /// share of the dielectric's diffuse light replaced by light through
    /// the surface (a thin wall: the scene behind, unrefracted).
    pub transmission: f32,
    /// KHR_materials_volume's `thicknessFactor`, in world units (the
    /// loader scales the file's mesh-space thickness by its node's scale);
    /// 0: a thin wall.
    pub thickness: f32,
    /// KHR_materials_volume's `attenuationDistance` (infinite: no
    /// attenuation).
    pub attenuation_distance: f32,
    /// KHR_materials_volume's `attenuationColor` (linear RGB): what white
    /// light becomes over the attenuation distance.
    pub attenuation_color: Vec3,
    /// KHR_materials_dispersion's `dispersion` (0: none): how far the
    /// index of refraction spreads over the three channels of the light
    /// through a volume.
    pub dispersion: f32,
    /// KHR_materials_iridescence's `iridescenceFactor` (0: no film).
    pub iridescence: f32,
    /// KHR_materials_iridescence's `iridescenceIor`: the film's index.
    pub iridescence_ior: f32,
    /// The film's thickness in nanometres (KHR_materials_iridescence's
    /// `iridescenceThicknessMaximum`, which holds where no thickness
    /// texture says otherwise).
    pub iridescence_thickness: f32,
    /// KHR_materials_iridescence's `iridescenceThicknessMinimum` (nm): the
    /// thickness where the thickness texture reads 0.
    pub iridescence_thickness_minimum: f32,
    /// KHR_materials_anisotropy's `anisotropyStrength` (0: isotropic).
    pub anisotropy_strength: f32,
    /// KHR_materials_anisotropy's `anisotropyRotation`: radians from the
    /// tangent toward the bitangent.
    pub anisotropy_rotation: f32,
    /// KHR_materials_diffuse_transmission's `diffuseTransmissionFactor`
    /// (0: none): the share of the diffuse light that passes through,
    /// scattered.
    pub diffuse_transmission: f32,
    /// KHR_materials_diffuse_transmission's
    /// `diffuseTransmissionColorFactor` (linear RGB).
    pub diffuse_transmission_color: Vec3,
    /// KHR_materials_sheen's `sheenColorFactor` (linear RGB; black: no
    /// sheen).
    pub sheen_color: Vec3,
    /// KHR_materials_sheen's `sheenRoughnessFactor`.
    pub sheen_roughness: f32,
    /// How each slot's texture is read, when the material has one.
    pub textures: [Option<TextureUse>; TextureSlot::COUNT],
    /// Draw a MASK cut-out with alpha-to-coverage (set by a renderer that
    /// draws with MSAA): its edges smoothed instead of cut per pixel.
    pub alpha_to_coverage: bool,
}

impl Default for PbrMaterial {
    /// glTF's default material: white, fully metallic and rough, opaque,
    /// single-sided.
    fn default() -> Self {
        PbrMaterial {
            base_color: Vec4::ONE,
            metallic: 1.0,
            roughness: 1.0,
            emissive: Vec3::ZERO,
            normal_scale: 1.0,
            occlusion_strength: 1.0,
            alpha: AlphaMode::Opaque,
            double_sided: false,
            unlit: false,
            ior: 1.5,
            specular: 1.0,
            specular_color: Vec3::ONE,
            clearcoat: 0.0,
            clearcoat_roughness: 0.0,
            clearcoat_normal_scale: 1.0,
            transmission: 0.0,
            thickness: 0.0,
            attenuation_distance: f32::INFINITY,
            attenuation_color: Vec3::ONE,
            dispersion: 0.0,
            iridescence: 0.0,
            iridescence_ior: 1.3,
            iridescence_thickness: 400.0,
            iridescence_thickness_minimum: 100.0,
            anisotropy_strength: 0.0,
            anisotropy_rotation: 0.0,
            diffuse_transmission: 0.0,
            diffuse_transmission_color: Vec3::ONE,
            sheen_color: Vec3::ZERO,
            sheen_roughness: 0.0,
            textures: [None; TextureSlot::COUNT],
            alpha_to_coverage: false,
        }
    }
}

impl PbrMaterial {
    /// An opaque, single-sided material of base colour `base_color`
    /// (linear RGB), `metallic` and `roughness`, untextured, with glTF's
    /// defaults for everything else (ior 1.5: `f0` 0.04).
    pub fn new(base_color: Vec3, metallic: f32, roughness: f32) -> Self {
        PbrMaterial {
            base_color: base_color.extend(1.0),
            metallic,
            roughness,
            ..PbrMaterial::default()
        }
    }

    /// The dielectric's reflectance at normal incidence:
    /// `min(((ior − 1) / (ior + 1))² × specular colour, 1)`
    /// (KHR_materials_ior, KHR_materials_specular).
    pub fn f0_dielectric(&self) -> Vec3 {
        let r = (self.ior - 1.0) / (self.ior + 1.0);
        (Vec3::splat(r * r) * self.specular_color).min(Vec3::ONE)
    }

    /// Whether the material uses a KHR_materials extension that only
    /// `gltf_extended.frag` draws: any but ior, the factors of specular,
    /// emissive_strength and unlit.
    pub fn uses_extensions(&self) -> bool {
        self.clearcoat > 0.0
            || self.transmission > 0.0
            || self.diffuse_transmission > 0.0
            || self.iridescence > 0.0
            || self.anisotropy_strength > 0.0
            || self.sheen_color.max_element() > 0.0
            || self.textures[TextureSlot::CORE..]
                .iter()
                .any(Option::is_some)
    }

    /// The clearcoat layer's reflectance at normal incidence,
    /// `((ior − 1) / (ior + 1))²` (KHR_materials_clearcoat with
    /// KHR_materials_ior).
    pub fn f0_clearcoat(&self) -> f32 {
        let r = (self.ior - 1.0) / (self.ior + 1.0);
        (r * r).min(1.0)
    }
}

/// The material block of `gltf.frag` (std140).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct PbrMaterialBlock {
    base_color: [f32; 4],
    emissive: [f32; 4],
    params: [f32; 4],
    alpha: [f32; 4],
    more: [u32; 4],
    dielectric: [f32; 4],
    layers: [f32; 4],
    volume: [f32; 4],
    attenuation: [f32; 4],
    iridescence: [f32; 4],
    anisotropy: [f32; 4],
    diffuse_through: [f32; 4],
    sheen: [f32; 4],
    uv_sets: [[u32; 4]; 5],
    transform: [[f32; 4]; 2 * TextureSlot::COUNT],
}

impl From<&PbrMaterial> for PbrMaterialBlock {
    fn from(m: &PbrMaterial) -> Self {
        let (cutoff, mode) = match m.alpha {
            AlphaMode::Opaque => (0.0, 0.0),
            AlphaMode::Mask(c) => (c, 1.0),
            AlphaMode::Blend => (0.0, 2.0),
        };
        let mut bits = 0u32;
        let mut uv_sets = [[0u32; 4]; 5];
        let mut transform = [[0.0; 4]; 2 * TextureSlot::COUNT];
        for s in TextureSlot::ALL {
            let t = m.textures[s as usize].unwrap_or_default();
            if m.textures[s as usize].is_some() {
                bits |= 1 << s as u32;
            }
            uv_sets[s as usize / 4][s as usize % 4] = t.tex_coord;
            // Rows of the 2×3 affine part (glam is column-major).
            let c = t.transform.to_cols_array_2d();
            transform[2 * s as usize] = [c[0][0], c[1][0], c[2][0], 0.0];
            transform[2 * s as usize + 1] = [c[0][1], c[1][1], c[2][1], 0.0];
        }
        let e = m.emissive;
        PbrMaterialBlock {
            base_color: m.base_color.to_array(),
            emissive: [e.x, e.y, e.z, m.ior],
            params: [
                m.metallic,
                m.roughness,
                m.normal_scale,
                m.occlusion_strength,
            ],
            alpha: [
                cutoff,
                mode,
                m.unlit as u32 as f32,
                m.double_sided as u32 as f32,
            ],
            more: [
                0,
                bits,
                (m.alpha_to_coverage && matches!(m.alpha, AlphaMode::Mask(_))) as u32,
                0,
            ],
            dielectric: m.f0_dielectric().extend(m.specular).to_array(),
            layers: [
                m.clearcoat,
                m.clearcoat_roughness,
                m.f0_clearcoat(),
                m.transmission,
            ],
            volume: [
                m.thickness,
                if m.attenuation_distance.is_finite() {
                    m.attenuation_distance
                } else {
                    0.0
                },
                m.dispersion,
                m.clearcoat_normal_scale,
            ],
            attenuation: m.attenuation_color.extend(0.0).to_array(),
            iridescence: [
                m.iridescence,
                m.iridescence_ior,
                m.iridescence_thickness,
                m.iridescence_thickness_minimum,
            ],
            anisotropy: [
                m.anisotropy_rotation.cos(),
                m.anisotropy_rotation.sin(),
                m.anisotropy_strength,
                0.0,
            ],
            diffuse_through: m
                .diffuse_transmission_color
                .extend(m.diffuse_transmission)
                .to_array(),
            sheen: m.sheen_color.extend(m.sheen_roughness).to_array(),
            uv_sets,
            transform,
        }
    }
}

/// The images and samplers of a material's textures, by [`TextureSlot`]; the
/// images in `SHADER_READ_ONLY_OPTIMAL`, sRGB formats for the colour
/// slots. A slot the material uses must have one.
#[derive(Debug, Clone, Copy, Default)]
pub struct PbrTextures<'a> {
    /// By slot.
    pub slots: [Option<(&'a Image, &'a Sampler)>; TextureSlot::COUNT],
}

/// The pipeline state a draw of a primitive needs besides its material.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Orientation {
    /// Its node transform has a negative determinant (mirrored): the
    /// front faces wind clockwise.
    pub mirrored: bool,
}
