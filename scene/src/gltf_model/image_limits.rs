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

/// Decodes the images marked in `used` (the others are `None`) straight
/// into RGBA8, each into one buffer of its final size: 8-bit images are
/// decoded into its first bytes and spread out in place, so a 10000²
/// image peaks at its 400 MB and its file, not at several copies
/// (issue 34: 1.77 GB).
pub(super) fn decode(
    path: &Path,
    document: &gltf::Document,
    base: Option<&Path>,
    buffers: &[gltf::buffer::Data],
    (used, options): (&[bool], &LoadOptions),
) -> Result<Vec<Option<image::RgbaImage>>, GltfError> {
    let mut out = Vec::with_capacity(used.len());
    for image in document.images() {
        if !used.get(image.index()).copied().unwrap_or(false) {
            out.push(None);
            continue;
        }
        let i = image.index();
        let fail =
            |why: String| GltfError::new(path, format!("images[{i}] cannot be decoded: {why}"));
        let owned;
        let bytes: &[u8] = match image.source() {
            gltf::image::Source::View { view, .. } => buffers
                .get(view.buffer().index())
                .and_then(|b| {
                    b.0.get(view.offset()..view.offset().saturating_add(view.length()))
                })
                .ok_or_else(|| fail("its buffer view lies outside its buffer".into()))?,
            gltf::image::Source::Uri { uri, .. } => {
                owned = if let Some(data) = uri.strip_prefix("data:") {
                    data.split_once(";base64,")
                        .and_then(|(_, b64)| decode_base64(b64))
                        .ok_or_else(|| fail("its data URI is not base64".into()))?
                } else {
                    let base = base.ok_or_else(|| {
                        fail("it names a file, and the model has no folder".into())
                    })?;
                    let name = super::uri::percent_decode(uri)
                        .ok_or_else(|| fail(format!("its uri '{uri}' has a broken escape")))?;
                    lanterna::files::read_bounded(&base.join(name), options.file_limit())
                        .map_err(|e| fail(e.to_string()))?
                };
                &owned
            }
        };
        let decoded = std::panic::catch_unwind(|| decode_rgba(bytes));
        match decoded {
            Ok(Ok(rgba)) => out.push(Some(rgba)),
            Ok(Err(e)) => return Err(fail(e)),
            Err(_) => return Err(fail("the image decoder failed".into())),
        }
    }
    Ok(out)
}

/// `bytes` (a PNG or JPEG, by their signature) decoded into RGBA8 as glTF
/// reads images: grey fills RGB, a missing alpha is 1, 16-bit channels are
/// rounded to 8 bits.
fn decode_rgba(bytes: &[u8]) -> Result<image::RgbaImage, String> {
    use image::{ColorType, ImageDecoder};
    let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| e.to_string())?;
    let decoder = reader.into_decoder().map_err(|e| e.to_string())?;
    let (w, h) = decoder.dimensions();
    let texels = w as usize * h as usize;
    let color = decoder.color_type();
    let channels = usize::from(color.channel_count());
    let mut rgba = vec![0u8; texels * 4];
    match color {
        ColorType::L8 | ColorType::La8 | ColorType::Rgb8 | ColorType::Rgba8 => {
            decoder
                .read_image(&mut rgba[..texels * channels])
                .map_err(|e| e.to_string())?;
            spread(&mut rgba, channels, texels);
        }
        ColorType::L16 | ColorType::La16 | ColorType::Rgb16 | ColorType::Rgba16 => {
            let mut wide = vec![0u8; texels * channels * 2];
            decoder.read_image(&mut wide).map_err(|e| e.to_string())?;
            for (k, c) in wide.chunks_exact(2).enumerate() {
                let v = u16::from_ne_bytes([c[0], c[1]]);
                rgba[k] = ((u32::from(v) * 255 + 32767) / 65535) as u8;
            }
            spread(&mut rgba, channels, texels);
        }
        _ => {
            let image = image::DynamicImage::from_decoder(decoder).map_err(|e| e.to_string())?;
            return Ok(image.to_rgba8());
        }
    }
    image::RgbaImage::from_raw(w, h, rgba).ok_or_else(|| "its size overflows".to_string())
}

/// `buf`'s first `texels · channels` bytes (grey, grey and alpha, RGB or
/// RGBA) spread out in place into RGBA8, from the last texel back, so no
/// texel is overwritten before it is read.
fn spread(buf: &mut [u8], channels: usize, texels: usize) {
    if channels == 4 {
        return;
    }
    for k in (0..texels).rev() {
        let c = &buf[k * channels..k * channels + channels];
        let px = match channels {
            1 => [c[0], c[0], c[0], 255],
            2 => [c[0], c[0], c[0], c[1]],
            _ => [c[0], c[1], c[2], 255],
        };
        buf[k * 4..k * 4 + 4].copy_from_slice(&px);
    }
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
        let bytes: Option<std::borrow::Cow<[u8]>> = match image.source() {
            gltf::image::Source::View { view, .. } => {
                buffers.get(view.buffer().index()).and_then(|b| {
                    b.0.get(view.offset()..view.offset().saturating_add(view.length()))
                        .map(std::borrow::Cow::Borrowed)
                })
            }
            gltf::image::Source::Uri { uri, .. } => {
                if let Some(data) = uri.strip_prefix("data:") {
                    data.split_once(";base64,")
                        .and_then(|(_, b64)| decode_base64(b64))
                        .map(std::borrow::Cow::Owned)
                } else if let Some(base) = base {
                    // The file was checked to be regular and within the
                    // file limit; its header is all that is read.
                    let file = base.join(super::uri::percent_decode(uri).unwrap_or_default());
                    lanterna::files::read_bounded(&file, options.file_limit())
                        .ok()
                        .map(std::borrow::Cow::Owned)
                } else {
                    None
                }
            }
        };
        let Some(bytes) = bytes else {
            continue; // the importer reports what it cannot read
        };
        let Ok(reader) =
            image::ImageReader::new(std::io::Cursor::new(&bytes[..])).with_guessed_format()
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
