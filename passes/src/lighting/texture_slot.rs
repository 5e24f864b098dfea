//! The texture slots of a glTF material: the five of the core material and
//! those of the KHR_materials extensions, in the shader's order, and how a
//! material reads each ([`TextureUse`]). `gltf.frag` binds slot `k`'s texture
//! and sampler by the names [`TextureSlot::texture_name`] and [`TextureSlot::sampler_name`]
//! give (the core's at bindings 5 + k and 10 + k, the extensions' at
//! 15 + k and 35 + k).

use lanterna::glam::Mat3;

/// The texture slots of a glTF material, in the shader's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TextureSlot {
    /// Base colour (sRGB).
    BaseColor = 0,
    /// Metallic (B) and roughness (G), linear.
    MetallicRoughness = 1,
    /// Tangent-space normal, linear.
    Normal = 2,
    /// Occlusion (R), linear.
    Occlusion = 3,
    /// Emission (sRGB).
    Emissive = 4,
    /// KHR_materials_specular's `specularColorTexture` (sRGB RGB).
    SpecularColor = 5,
    /// KHR_materials_specular's `specularTexture` (A).
    Specular = 6,
    /// KHR_materials_clearcoat's `clearcoatTexture` (R).
    Clearcoat = 7,
    /// KHR_materials_clearcoat's `clearcoatRoughnessTexture` (G).
    ClearcoatRoughness = 8,
    /// KHR_materials_clearcoat's `clearcoatNormalTexture`.
    ClearcoatNormal = 9,
    /// KHR_materials_transmission's `transmissionTexture` (R).
    Transmission = 10,
    /// KHR_materials_volume's `thicknessTexture` (G).
    Thickness = 11,
    /// KHR_materials_sheen's `sheenColorTexture` (sRGB RGB).
    SheenColor = 12,
    /// KHR_materials_sheen's `sheenRoughnessTexture` (A).
    SheenRoughness = 13,
    /// KHR_materials_iridescence's `iridescenceTexture` (R).
    Iridescence = 14,
    /// KHR_materials_iridescence's `iridescenceThicknessTexture` (G).
    IridescenceThickness = 15,
    /// KHR_materials_anisotropy's `anisotropyTexture` (RG direction, B strength).
    Anisotropy = 16,
    /// KHR_materials_diffuse_transmission's `diffuseTransmissionTexture` (A).
    DiffuseTransmission = 17,
    /// KHR_materials_diffuse_transmission's `diffuseTransmissionColorTexture` (sRGB RGB).
    DiffuseTransmissionColor = 18,
}

impl TextureSlot {
    /// How many slots there are.
    pub const COUNT: usize = 19;

    /// How many of them the core material has (the first five); the
    /// others are the KHR_materials extensions'.
    pub const CORE: usize = 5;

    /// Every slot, in order.
    pub const ALL: [TextureSlot; TextureSlot::COUNT] = [
        TextureSlot::BaseColor,
        TextureSlot::MetallicRoughness,
        TextureSlot::Normal,
        TextureSlot::Occlusion,
        TextureSlot::Emissive,
        TextureSlot::SpecularColor,
        TextureSlot::Specular,
        TextureSlot::Clearcoat,
        TextureSlot::ClearcoatRoughness,
        TextureSlot::ClearcoatNormal,
        TextureSlot::Transmission,
        TextureSlot::Thickness,
        TextureSlot::SheenColor,
        TextureSlot::SheenRoughness,
        TextureSlot::Iridescence,
        TextureSlot::IridescenceThickness,
        TextureSlot::Anisotropy,
        TextureSlot::DiffuseTransmission,
        TextureSlot::DiffuseTransmissionColor,
    ];

    /// Whether the slot's texels are sRGB-encoded colour (glTF: base
    /// colour, emissive, and the extensions' colours); the others hold
    /// linear data.
    pub fn is_srgb(self) -> bool {
        matches!(
            self,
            TextureSlot::BaseColor
                | TextureSlot::Emissive
                | TextureSlot::SpecularColor
                | TextureSlot::SheenColor
                | TextureSlot::DiffuseTransmissionColor
        )
    }

    /// Its texture's binding name in `gltf.frag`.
    pub fn texture_name(self) -> &'static str {
        [
            "baseColorTexture",
            "metallicRoughnessTexture",
            "normalTexture",
            "occlusionTexture",
            "emissiveTexture",
            "specularColorTexture",
            "specularTexture",
            "clearcoatTexture",
            "clearcoatRoughnessTexture",
            "clearcoatNormalTexture",
            "transmissionTexture",
            "thicknessTexture",
            "sheenColorTexture",
            "sheenRoughnessTexture",
            "iridescenceTexture",
            "iridescenceThicknessTexture",
            "anisotropyTexture",
            "diffuseTransmissionTexture",
            "diffuseTransmissionColorTexture",
        ][self as usize]
    }

    /// Its sampler's binding name in `gltf.frag`.
    pub fn sampler_name(self) -> &'static str {
        [
            "baseColorSampler",
            "metallicRoughnessSampler",
            "normalSampler",
            "occlusionSampler",
            "emissiveSampler",
            "specularColorSampler",
            "specularSampler",
            "clearcoatSampler",
            "clearcoatRoughnessSampler",
            "clearcoatNormalSampler",
            "transmissionSampler",
            "thicknessSampler",
            "sheenColorSampler",
            "sheenRoughnessSampler",
            "iridescenceSampler",
            "iridescenceThicknessSampler",
            "anisotropySampler",
            "diffuseTransmissionSampler",
            "diffuseTransmissionColorSampler",
        ][self as usize]
    }
}

/// How a material reads one of its textures: the uv set (`texCoord`) and
/// KHR_texture_transform's matrix (identity without it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextureUse {
    /// 0: TEXCOORD_0, 1: TEXCOORD_1.
    pub tex_coord: u32,
    /// uv' = transform · (u, v, 1).
    pub transform: Mat3,
}

impl Default for TextureUse {
    fn default() -> Self {
        TextureUse {
            tex_coord: 0,
            transform: Mat3::IDENTITY,
        }
    }
}
