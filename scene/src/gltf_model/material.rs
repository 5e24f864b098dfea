//! glTF materials, textures, samplers and images: every core material
//! property onto [`PbrMaterial`], KHR_materials_emissive_strength,
//! KHR_materials_unlit and KHR_texture_transform (read from the file's JSON,
//! so that it applies to every texture slot, normal and occlusion
//! included), glTF samplers onto [`SamplerDesc`], and decoded images of
//! every format the gltf crate yields (8- and 16-bit, 1 to 4 channels)
//! as RGBA8.

use lanterna::glam::{Mat3, Vec2, Vec3, Vec4};
use lanterna::{vk, SamplerDesc};
use lanterna_passes::lighting::{AlphaMode, PbrMaterial, TextureSlot, TextureUse};
use serde_json::Value;

/// A material's texture: which image, and how it is sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextureRef {
    /// Index into [`Model::images`](super::Model::images).
    pub image: usize,
    /// The glTF sampler (default: repeat, linear, mipmapped).
    pub sampler: SamplerDesc,
}

impl TextureRef {
    /// Whether the sampler's minification filter uses mipmaps (which are
    /// then generated on the GPU).
    pub fn mipmaps(&self) -> bool {
        self.sampler.mipmap.is_some()
    }
}

/// The KHR_materials extensions' textures: each slot, its extension and
/// the texture info's key in the extension's object.
pub(super) const EXTENSION_TEXTURES: &[(TextureSlot, &str, &str)] = &[
    (
        TextureSlot::SpecularColor,
        "KHR_materials_specular",
        "specularColorTexture",
    ),
    (
        TextureSlot::Specular,
        "KHR_materials_specular",
        "specularTexture",
    ),
    (
        TextureSlot::Clearcoat,
        "KHR_materials_clearcoat",
        "clearcoatTexture",
    ),
    (
        TextureSlot::ClearcoatRoughness,
        "KHR_materials_clearcoat",
        "clearcoatRoughnessTexture",
    ),
    (
        TextureSlot::ClearcoatNormal,
        "KHR_materials_clearcoat",
        "clearcoatNormalTexture",
    ),
    (
        TextureSlot::Transmission,
        "KHR_materials_transmission",
        "transmissionTexture",
    ),
    (
        TextureSlot::Thickness,
        "KHR_materials_volume",
        "thicknessTexture",
    ),
    (
        TextureSlot::SheenColor,
        "KHR_materials_sheen",
        "sheenColorTexture",
    ),
    (
        TextureSlot::SheenRoughness,
        "KHR_materials_sheen",
        "sheenRoughnessTexture",
    ),
    (
        TextureSlot::Iridescence,
        "KHR_materials_iridescence",
        "iridescenceTexture",
    ),
    (
        TextureSlot::IridescenceThickness,
        "KHR_materials_iridescence",
        "iridescenceThicknessTexture",
    ),
    (
        TextureSlot::Anisotropy,
        "KHR_materials_anisotropy",
        "anisotropyTexture",
    ),
    (
        TextureSlot::DiffuseTransmission,
        "KHR_materials_diffuse_transmission",
        "diffuseTransmissionTexture",
    ),
    (
        TextureSlot::DiffuseTransmissionColor,
        "KHR_materials_diffuse_transmission",
        "diffuseTransmissionColorTexture",
    ),
];

/// The texture index the texture info `key` of `extension` in material
/// JSON `raw` names, if it names one.
pub(super) fn extension_texture_index(raw: &Value, extension: &str, key: &str) -> Option<u64> {
    raw.get("extensions")?
        .get(extension)?
        .get(key)?
        .get("index")?
        .as_u64()
}

/// `material`'s values and texture references; `raw` is its JSON object
/// (the extensions' textures are found through `doc`).
pub(super) fn read(
    doc: &gltf::Document,
    material: &gltf::Material,
    raw: Option<&Value>,
) -> (PbrMaterial, [Option<TextureRef>; TextureSlot::COUNT]) {
    let pbr = material.pbr_metallic_roughness();
    let (textures, uses) = texture_refs(doc, material, raw);
    let alpha = match material.alpha_mode() {
        gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
        gltf::material::AlphaMode::Mask => AlphaMode::Mask(material.alpha_cutoff().unwrap_or(0.5)),
        gltf::material::AlphaMode::Blend => AlphaMode::Blend,
    };
    let strength = material.emissive_strength().unwrap_or(1.0);
    let extension = |name: &str, key: &str| {
        raw.and_then(|r| r.get("extensions"))
            .and_then(|e| e.get(name))
            .and_then(|x| x.get(key))
    };
    let number = |v: Option<&Value>, d: f32| v.and_then(Value::as_f64).map_or(d, |x| x as f32);
    let ior = number(extension("KHR_materials_ior", "ior"), 1.5);
    let specular = number(extension("KHR_materials_specular", "specularFactor"), 1.0);
    let specular_color = colour(
        extension("KHR_materials_specular", "specularColorFactor"),
        Vec3::ONE,
    );
    let clearcoat = number(extension("KHR_materials_clearcoat", "clearcoatFactor"), 0.0);
    let clearcoat_roughness = number(
        extension("KHR_materials_clearcoat", "clearcoatRoughnessFactor"),
        0.0,
    );
    let transmission = number(
        extension("KHR_materials_transmission", "transmissionFactor"),
        0.0,
    );
    let volume = |key: &str, default: f32| number(extension("KHR_materials_volume", key), default);
    let attenuation_color = colour(
        extension("KHR_materials_volume", "attenuationColor"),
        Vec3::ONE,
    );
    let diffuse_transmission_color = colour(
        extension(
            "KHR_materials_diffuse_transmission",
            "diffuseTransmissionColorFactor",
        ),
        Vec3::ONE,
    );
    let sheen_color = colour(
        extension("KHR_materials_sheen", "sheenColorFactor"),
        Vec3::ZERO,
    );
    let values = PbrMaterial {
        base_color: Vec4::from(pbr.base_color_factor()),
        metallic: pbr.metallic_factor(),
        roughness: pbr.roughness_factor(),
        emissive: Vec3::from(material.emissive_factor()) * strength,
        normal_scale: material.normal_texture().map_or(1.0, |n| n.scale()),
        occlusion_strength: material.occlusion_texture().map_or(1.0, |o| o.strength()),
        alpha,
        double_sided: material.double_sided(),
        unlit: material.unlit(),
        ior,
        specular,
        specular_color,
        clearcoat,
        clearcoat_roughness,
        transmission,
        thickness: volume("thicknessFactor", 0.0),
        attenuation_distance: volume("attenuationDistance", f32::INFINITY),
        attenuation_color,
        dispersion: number(extension("KHR_materials_dispersion", "dispersion"), 0.0),
        iridescence: number(extension(IRIDESCENCE, "iridescenceFactor"), 0.0),
        iridescence_ior: number(extension(IRIDESCENCE, "iridescenceIor"), 1.3),
        iridescence_thickness: number(extension(IRIDESCENCE, "iridescenceThicknessMaximum"), 400.0),
        iridescence_thickness_minimum: number(
            extension(IRIDESCENCE, "iridescenceThicknessMinimum"),
            100.0,
        ),
        clearcoat_normal_scale: number(
            extension("KHR_materials_clearcoat", "clearcoatNormalTexture")
                .and_then(|t| t.get("scale")),
            1.0,
        ),
        anisotropy_strength: number(extension(ANISOTROPY, "anisotropyStrength"), 0.0),
        anisotropy_rotation: number(extension(ANISOTROPY, "anisotropyRotation"), 0.0),
        diffuse_transmission: number(
            extension(
                "KHR_materials_diffuse_transmission",
                "diffuseTransmissionFactor",
            ),
            0.0,
        ),
        diffuse_transmission_color,
        sheen_color,
        sheen_roughness: number(
            extension("KHR_materials_sheen", "sheenRoughnessFactor"),
            0.0,
        ),
        textures: uses,
        alpha_to_coverage: false,
    };
    (values, textures)
}

/// A colour factor (three numbers), or `default` when absent or not
/// three numbers (the validators refuse those before this reads them).
fn colour(v: Option<&Value>, default: Vec3) -> Vec3 {
    let number = |v: Option<&Value>, d: f32| v.and_then(Value::as_f64).map_or(d, |x| x as f32);
    match v.and_then(Value::as_array) {
        Some(a) if a.len() == 3 => Vec3::new(
            number(a.first(), default.x),
            number(a.get(1), default.y),
            number(a.get(2), default.z),
        ),
        _ => default,
    }
}

/// `material`'s texture references and their uses (texture coordinates
/// and transforms), slot by slot: the core textures and the extensions'
/// (found through `doc` from the JSON object `raw`).
fn texture_refs(
    doc: &gltf::Document,
    material: &gltf::Material,
    raw: Option<&Value>,
) -> (
    [Option<TextureRef>; TextureSlot::COUNT],
    [Option<TextureUse>; TextureSlot::COUNT],
) {
    let pbr = material.pbr_metallic_roughness();
    let mut textures: [Option<TextureRef>; TextureSlot::COUNT] = [None; TextureSlot::COUNT];
    let mut uses: [Option<TextureUse>; TextureSlot::COUNT] = [None; TextureSlot::COUNT];
    let mut put = |slot: TextureSlot, texture: Option<gltf::Texture>, key: &[&str]| {
        let Some(t) = texture else { return };
        textures[slot as usize] = Some(TextureRef {
            image: t.source().index(),
            sampler: sampler(&t.sampler()),
        });
        let info = raw
            .and_then(|r| key.iter().try_fold(r, |v, k| v.get(k)))
            .cloned()
            .unwrap_or(Value::Null);
        uses[slot as usize] = Some(texture_use(&info));
    };
    put(
        TextureSlot::BaseColor,
        pbr.base_color_texture().map(|i| i.texture()),
        &["pbrMetallicRoughness", "baseColorTexture"],
    );
    put(
        TextureSlot::MetallicRoughness,
        pbr.metallic_roughness_texture().map(|i| i.texture()),
        &["pbrMetallicRoughness", "metallicRoughnessTexture"],
    );
    put(
        TextureSlot::Normal,
        material.normal_texture().map(|i| i.texture()),
        &["normalTexture"],
    );
    put(
        TextureSlot::Occlusion,
        material.occlusion_texture().map(|i| i.texture()),
        &["occlusionTexture"],
    );
    put(
        TextureSlot::Emissive,
        material.emissive_texture().map(|i| i.texture()),
        &["emissiveTexture"],
    );
    for &(slot, extension, key) in EXTENSION_TEXTURES {
        let texture = raw
            .and_then(|r| extension_texture_index(r, extension, key))
            .and_then(|i| doc.textures().nth(i as usize));
        put(slot, texture, &["extensions", extension, key]);
    }
    (textures, uses)
}

const IRIDESCENCE: &str = "KHR_materials_iridescence";
const ANISOTROPY: &str = "KHR_materials_anisotropy";

/// A texture info's `texCoord` and KHR_texture_transform (whose own
/// `texCoord` overrides the info's): uv' = T · R · S · (u, v, 1).
fn texture_use(info: &Value) -> TextureUse {
    let number = |v: Option<&Value>, d: f32| v.and_then(Value::as_f64).map_or(d, |x| x as f32);
    let pair = |v: Option<&Value>, d: Vec2| match v.and_then(Value::as_array) {
        Some(a) if a.len() == 2 => Vec2::new(number(a.first(), d.x), number(a.get(1), d.y)),
        _ => d,
    };
    let mut tex_coord = number(info.get("texCoord"), 0.0) as u32;
    let mut transform = Mat3::IDENTITY;
    if let Some(t) = info
        .get("extensions")
        .and_then(|e| e.get("KHR_texture_transform"))
    {
        let offset = pair(t.get("offset"), Vec2::ZERO);
        let rotation = number(t.get("rotation"), 0.0);
        let scale = pair(t.get("scale"), Vec2::ONE);
        let (s, c) = rotation.sin_cos();
        // The extension's matrices, written here by columns.
        let translation = Mat3::from_cols(Vec3::X, Vec3::Y, offset.extend(1.0));
        let rotation = Mat3::from_cols(Vec3::new(c, -s, 0.0), Vec3::new(s, c, 0.0), Vec3::Z);
        let scale = Mat3::from_diagonal(scale.extend(1.0));
        transform = translation * rotation * scale;
        if let Some(k) = t.get("texCoord").and_then(Value::as_u64) {
            tex_coord = k as u32;
        }
    }
    TextureUse {
        tex_coord: tex_coord.min(1),
        transform,
    }
}

/// A glTF sampler as a [`SamplerDesc`]: filters as given (linear where
/// unset), mipmaps when the minification filter names a mip mode or is
/// unset ("auto", as viewers do), wrap S and T, and 16x anisotropic
/// filtering for a linear, mipmapped minification.
pub(super) fn sampler(s: &gltf::texture::Sampler) -> SamplerDesc {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let wrap = |w: WrappingMode| match w {
        WrappingMode::ClampToEdge => vk::SamplerAddressMode::CLAMP_TO_EDGE,
        WrappingMode::MirroredRepeat => vk::SamplerAddressMode::MIRRORED_REPEAT,
        WrappingMode::Repeat => vk::SamplerAddressMode::REPEAT,
    };
    let (l, n) = (vk::Filter::LINEAR, vk::Filter::NEAREST);
    let (ml, mn) = (
        vk::SamplerMipmapMode::LINEAR,
        vk::SamplerMipmapMode::NEAREST,
    );
    let (min_filter, mipmap) = match s.min_filter() {
        None => (l, Some(ml)),
        Some(MinFilter::Nearest) => (n, None),
        Some(MinFilter::Linear) => (l, None),
        Some(MinFilter::NearestMipmapNearest) => (n, Some(mn)),
        Some(MinFilter::LinearMipmapNearest) => (l, Some(mn)),
        Some(MinFilter::NearestMipmapLinear) => (n, Some(ml)),
        Some(MinFilter::LinearMipmapLinear) => (l, Some(ml)),
    };
    SamplerDesc {
        mag_filter: match s.mag_filter() {
            Some(MagFilter::Nearest) => n,
            _ => l,
        },
        min_filter,
        mipmap,
        address_u: wrap(s.wrap_s()),
        address_v: wrap(s.wrap_t()),
        // Textures at grazing angles stay sharp, as viewers draw them.
        max_anisotropy: if mipmap.is_some() && min_filter == l {
            GLTF_ANISOTROPY
        } else {
            1
        },
    }
}

/// The anisotropic samples of a glTF texture's linear, mipmapped sampler
/// (where the device filters anisotropically).
pub const GLTF_ANISOTROPY: u8 = 16;
