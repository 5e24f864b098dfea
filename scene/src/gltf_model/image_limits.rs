//! Image sizes bounded before any image is decoded, and only the images a
//! material uses decoded: the gltf crate decodes every image of a file,
//! used or not, and a 1 MB PNG (or a 4 KB JPEG) can claim 10000 x 10000
//! texels; 24 images sharing it asked for gigabytes. Each used image's
//! width and height come from its header alone, and the file is refused
//! when one exceeds [`MAX_IMAGE_SIDE`] or all of them together would decode
//! to more than the model's image limit.

use std::path::Path;

use super::{GltfError, LoadOptions};

/// The widest and tallest image a model may hold (texels): what Vulkan
/// devices commonly allow for a 2D image.
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// Decoded image bytes a model may hold unless
/// [`LoadOptions::max_image_bytes`] says otherwise: 1 GiB.
pub const IMAGE_BYTES_LIMIT: u64 = 1 << 30;

/// Which of `document`'s images a material of a mesh primitive (its own or
/// a variant's) samples
/// (through the five texture slots Lanterna draws), by image index.
pub(super) fn used(document: &gltf::Document, raw: &serde_json::Value) -> Vec<bool> {
    let mut used = vec![false; document.images().len()];
    let mut mark = |t: Option<gltf::Texture>| {
        if let Some(u) = t.and_then(|t| used.get_mut(t.source().index())) {
            *u = true;
        }
    };
    for mesh in document.meshes() {
        for prim in mesh.primitives() {
            // Its own material and those of its KHR_materials_variants.
            for m in std::iter::once(prim.material()).chain(prim.mappings().map(|x| x.material())) {
                let raw_material = m.index().and_then(|i| raw.get("materials")?.get(i));
                for &(_, extension, key) in super::material::EXTENSION_TEXTURES {
                    let index = raw_material
                        .and_then(|r| super::material::extension_texture_index(r, extension, key));
                    mark(index.and_then(|i| document.textures().nth(i as usize)));
                }
                let pbr = m.pbr_metallic_roughness();
                mark(pbr.base_color_texture().map(|t| t.texture()));
                mark(pbr.metallic_roughness_texture().map(|t| t.texture()));
                mark(m.normal_texture().map(|t| t.texture()));
                mark(m.occlusion_texture().map(|t| t.texture()));
                mark(m.emissive_texture().map(|t| t.texture()));
            }
        }
    }
    used
}

/// Decodes the images marked in `used` (the others are `None`).
pub(super) fn decode(
    path: &Path,
    document: &gltf::Document,
    base: Option<&Path>,
    buffers: &[gltf::buffer::Data],
    used: &[bool],
) -> Result<Vec<Option<gltf::image::Data>>, GltfError> {
    let mut out = Vec::with_capacity(used.len());
    for image in document.images() {
        if !used.get(image.index()).copied().unwrap_or(false) {
            out.push(None);
            continue;
        }
        let i = image.index();
        let decoded = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            gltf::image::Data::from_source(image.source(), base, buffers)
        }));
        match decoded {
            Ok(Ok(data)) => out.push(Some(data)),
            Ok(Err(e)) => {
                return Err(GltfError::new(
                    path,
                    format!("images[{i}] cannot be decoded: {e}"),
                ))
            }
            Err(_) => {
                return Err(GltfError::new(
                    path,
                    format!("images[{i}] cannot be decoded (the image decoder failed)"),
                ))
            }
        }
    }
    Ok(out)
}

/// Checks every image of `document` marked in `used` (its bytes from a
/// buffer view, a data URI or a file beside the model under `base`).
pub(super) fn check(
    path: &Path,
    document: &gltf::Document,
    base: Option<&Path>,
    buffers: &[gltf::buffer::Data],
    options: &LoadOptions,
    used: &[bool],
) -> Result<(), GltfError> {
    let limit = options.max_image_bytes.unwrap_or(IMAGE_BYTES_LIMIT);
    let mut total: u64 = 0;
    for image in document.images() {
        let i = image.index();
        if !used.get(i).copied().unwrap_or(false) {
            continue;
        }
        let bytes: Option<Vec<u8>> = match image.source() {
            gltf::image::Source::View { view, .. } => {
                buffers.get(view.buffer().index()).and_then(|b| {
                    b.0.get(view.offset()..view.offset().saturating_add(view.length()))
                        .map(<[u8]>::to_vec)
                })
            }
            gltf::image::Source::Uri { uri, .. } => {
                if let Some(data) = uri.strip_prefix("data:") {
                    data.split_once(";base64,")
                        .and_then(|(_, b64)| decode_base64(b64))
                } else if let Some(base) = base {
                    // The file was checked to be regular and within the
                    // file limit; its header is all that is read.
                    let file = base.join(super::uri::percent_decode(uri).unwrap_or_default());
                    lanterna::files::read_bounded(&file, options.file_limit()).ok()
                } else {
                    None
                }
            }
        };
        let Some(bytes) = bytes else {
            continue; // the importer reports what it cannot read
        };
        let Ok(reader) =
            image::ImageReader::new(std::io::Cursor::new(&bytes)).with_guessed_format()
        else {
            continue;
        };
        let Ok((w, h)) = reader.into_dimensions() else {
            continue; // not an image the importer can decode: it says so
        };
        if w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
            return Err(GltfError::new(
                path,
                format!("images[{i}] is {w} x {h} texels, more than {MAX_IMAGE_SIDE} on a side"),
            ));
        }
        if w == 0 || h == 0 {
            return Err(GltfError::new(
                path,
                format!("images[{i}] is {w} x {h} texels: an image has at least one"),
            ));
        }
        // Decoded as 8-bit RGBA (16-bit images at twice that).
        total = total.saturating_add(w as u64 * h as u64 * 8);
        if total > limit {
            return Err(GltfError::new(
                path,
                format!(
                    "its images would decode to more than the limit of {limit} bytes (reached \
                     at images[{i}], {w} x {h}); LoadOptions::max_image_bytes raises it"
                ),
            ));
        }
    }
    Ok(())
}

/// Standard base64 (padding optional); `None` for any other character.
fn decode_base64(text: &str) -> Option<Vec<u8>> {
    let value = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        } as u32)
    };
    let bytes: Vec<u8> = text.bytes().filter(|&c| c != b'=').collect();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for chunk in bytes.chunks(4) {
        let mut n = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            n |= value(c)? << (18 - 6 * k);
        }
        out.push((n >> 16) as u8);
        if chunk.len() > 2 {
            out.push((n >> 8) as u8);
        }
        if chunk.len() > 3 {
            out.push(n as u8);
        }
    }
    Some(out)
}
