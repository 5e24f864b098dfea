//! What the gltf crate (1.4) does not guard against, guarded here: inputs
//! that make it panic are refused first with a [`GltfError`], and its
//! import runs under `catch_unwind` as a backstop. Both were found by
//! fuzzing (samples/tests/fuzz_inputs.rs, fuzz/fuzz_targets/gltf.rs).

use std::path::Path;

use super::GltfError;

/// Imports a glTF held in `bytes` (external files resolved against `base`;
/// none: data URIs and the GLB chunk only): parsed once without
/// validation, pre-checked, then validated and its buffers and images
/// loaded by the gltf crate under `catch_unwind`.
pub(super) fn import(
    path: &Path,
    (bytes, raw): (&[u8], &serde_json::Value),
    base: Option<&Path>,
    options: &super::LoadOptions,
) -> Result<Imported, GltfError> {
    let fail = |message: String| GltfError::new(path, message);
    super::spec_rules::check_glb(path, bytes)?;
    let unchecked = parse(bytes, raw).map_err(|e| fail(e.to_string()))?;
    precheck(path, unchecked.document.as_json(), options.file_limit())?;
    check_uris(path, base, unchecked.document.as_json(), options)?;
    let mut json = unchecked.document.into_json();
    // Lanterna reads quantized attributes itself; the gltf crate (1.4)
    // refuses the extension when it is required.
    json.extensions_required
        .retain(|e| e != "KHR_mesh_quantization");
    let (document, buffers) = catch(path, move || {
        let document = gltf::Document::from_json(json)?;
        let buffers = gltf::import_buffers(&document, base, unchecked.blob)?;
        Ok((document, buffers))
    })?;
    super::budget::check_sparse(path, document.as_json(), &buffers)?;
    // Every used image's size from its header, before any is decoded;
    // images no material samples are never decoded.
    let used = super::image_limits::used(&document, raw);
    super::image_limits::check(path, &document, base, &buffers, options, &used)?;
    let images = super::image_limits::decode(path, &document, base, &buffers, (&used, options))?;
    Ok((document, buffers, images))
}

/// The file parsed without validation, as the gltf crate's
/// `from_slice_without_validation`, but with every `extras` removed first:
/// glTF allows extras of any JSON type, and the gltf crate (1.4, without
/// its `extras` feature) refuses any but an object.
/// `raw` is the file's JSON as the loader already parsed it (`Null` when
/// it did not parse: then it is parsed again here for the error).
fn parse(bytes: &[u8], raw: &serde_json::Value) -> gltf::Result<gltf::Gltf> {
    let (json, blob) = if bytes.starts_with(b"glTF") {
        let glb = gltf::Glb::from_slice(bytes)?;
        (glb.json, glb.bin.map(std::borrow::Cow::into_owned))
    } else {
        (std::borrow::Cow::Borrowed(bytes), None)
    };
    let mut value: serde_json::Value = if raw.is_null() {
        serde_json::from_slice(&json).map_err(gltf::Error::Deserialize)?
    } else {
        raw.clone()
    };
    drop_extras(&mut value);
    let root: gltf::json::Root = serde_json::from_value(value).map_err(gltf::Error::Deserialize)?;
    Ok(gltf::Gltf {
        document: gltf::Document::from_json_without_validation(root),
        blob,
    })
}

/// Removes every `extras` member of every object in `value`.
fn drop_extras(value: &mut serde_json::Value) {
    match value {
        serde_json::Value::Object(map) => {
            map.remove("extras");
            map.values_mut().for_each(drop_extras);
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(drop_extras),
        _ => {}
    }
}

/// What the gltf crate (1.4) does not check before it indexes: a
/// primitive's POSITION accessor out of range panics inside its validation
/// (found by fuzzing: fuzz_inputs.rs). Such files are refused here first.
fn precheck(path: &Path, root: &gltf::json::Root, limit: u64) -> Result<(), GltfError> {
    let fail = |message: String| GltfError::new(path, message);
    // A relative URI whose percent-escapes decode to invalid UTF-8 panics
    // in the importer (an unwrap; found by cargo fuzz).
    let uris = root
        .buffers
        .iter()
        .map(|b| ("buffer", b.uri.as_deref()))
        .chain(root.images.iter().map(|i| ("image", i.uri.as_deref())));
    for (k, (what, uri)) in uris.enumerate() {
        if let Some(uri) = uri.filter(|u| !u.contains(':')) {
            if super::uri::percent_decode(uri).is_none() {
                return Err(fail(format!(
                    "{what} uri '{uri}' (entry {k}) is not valid percent-encoded UTF-8"
                )));
            }
        }
    }
    let count = root.accessors.len();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let accessors = prim
                .attributes
                .values()
                .chain(prim.indices.iter())
                .map(|i| i.value());
            for a in accessors {
                if a >= count {
                    return Err(fail(format!(
                        "meshes[{m}].primitives[{p}] uses accessor {a}, but the file has {count}"
                    )));
                }
            }
        }
    }
    super::rules::check(path, root, limit)
}

/// Every buffer and image URI is checked before the gltf crate reads
/// anything: a URI with a scheme other than `data:` (`file://`, `http:`),
/// an absolute path or one whose `..` climbs out of the model's folder is
/// refused with its name unless [`LoadOptions::allow_outside_uris`]; the
/// file a relative URI names must be a regular file within the size
/// limit (a FIFO would block the read, `/dev/zero` would never end). An
/// error names that file and the glTF that refers to it.
///
/// [`LoadOptions::allow_outside_uris`]: super::LoadOptions::allow_outside_uris
fn check_uris(
    path: &Path,
    base: Option<&Path>,
    root: &gltf::json::Root,
    options: &super::LoadOptions,
) -> Result<(), GltfError> {
    let uris = root
        .buffers
        .iter()
        .enumerate()
        .map(|(i, b)| ("buffers", i, b.uri.as_deref()))
        .chain(
            root.images
                .iter()
                .enumerate()
                .map(|(i, im)| ("images", i, im.uri.as_deref())),
        );
    for (what, i, uri) in uris {
        let Some(uri) = uri else {
            continue;
        };
        if let Some(data) = uri.strip_prefix("data:") {
            if let Some((_, b64)) = data.split_once(";base64,") {
                if let Some(k) = b64
                    .bytes()
                    .position(|c| !(c.is_ascii_alphanumeric() || b"+/=".contains(&c)))
                {
                    return Err(GltfError::new(
                        path,
                        format!(
                            "{what}[{i}] has a data URI whose base64 text is broken at character \
                             {k} ({:?})",
                            b64[k..].chars().next().unwrap_or('?')
                        ),
                    ));
                }
            } else {
                // glTF's data URIs are base64 (RFC 2397's percent-encoded
                // form is not): say so, not "Invalid byte 44, offset 0".
                let media = data.split(',').next().unwrap_or("");
                return Err(GltfError::new(
                    path,
                    format!(
                        "{what}[{i}] has a data URI without ';base64' ('data:{}', ...): glTF \
                         embeds data as base64, 'data:<type>;base64,<text>'",
                        super::names::shortened(media)
                    ),
                ));
            }
            continue;
        }
        let refuse = |why: &str| {
            GltfError::new(
                path,
                format!(
                    "{what}[{i}] has the uri '{uri}', which {why}: only files in the model's \
                     folder are read (--allow-outside-uris to read it anyway)"
                ),
            )
        };
        let relative = if let Some(scheme) = uri.split_once(':').map(|(s, _)| s).filter(|s| {
            s.len() > 1
                && s.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
        }) {
            if !options.allow_outside_uris {
                return Err(refuse(&format!("uses the '{scheme}:' scheme")));
            }
            continue; // the gltf crate reads (or refuses) it
        } else {
            let Some(relative) = super::uri::percent_decode(uri) else {
                continue; // refused by the precheck already
            };
            relative
        };
        if !options.allow_outside_uris {
            if relative.starts_with('/') || relative.starts_with('\\') {
                return Err(refuse("is an absolute path"));
            }
            if climbs_out(&relative) {
                return Err(refuse("climbs out of the model's folder"));
            }
        }
        let Some(base) = base else {
            continue;
        };
        let file = base.join(&relative);
        match lanterna::files::open_regular(&file) {
            Ok((_, size)) if size > options.file_limit() => {
                return Err(GltfError::new(
                    &file,
                    format!(
                        "holds {size} bytes, more than the limit of {} bytes; {what}[{i}] of {} \
                         refers to it as '{uri}'",
                        options.file_limit(),
                        path.display()
                    ),
                ))
            }
            Ok(_) => {}
            Err(e) => {
                return Err(GltfError::new(
                    &file,
                    format!(
                        "cannot read it ({}); {what}[{i}] of {} refers to it as '{uri}'",
                        e.reason(),
                        path.display()
                    ),
                ))
            }
        }
    }
    Ok(())
}

/// Whether the relative path `p` leaves its starting folder at some point
/// (`a/../../b`, `../x`).
fn climbs_out(p: &str) -> bool {
    let mut depth = 0i64;
    for part in p.split(['/', '\\']) {
        match part {
            "" | "." => {}
            ".." => {
                depth -= 1;
                if depth < 0 {
                    return true;
                }
            }
            _ => depth += 1,
        }
    }
    false
}

/// The document, its buffers, and its images (decoded where a material
/// uses them).
pub(super) type Imported = (
    gltf::Document,
    Vec<gltf::buffer::Data>,
    Vec<Option<image::RgbaImage>>,
);

/// Runs the gltf crate's import, turning its errors, and any panic inside
/// it, into a [`GltfError`]: a broken file never takes the program down.
fn catch<T>(
    path: &Path,
    import: impl FnOnce() -> gltf::Result<T> + std::panic::UnwindSafe,
) -> Result<T, GltfError> {
    let fail = |message: String| GltfError::new(path, message);
    match std::panic::catch_unwind(import) {
        Ok(Ok(imported)) => Ok(imported),
        Ok(Err(e)) => Err(fail(e.to_string())),
        Err(_) => Err(fail("the glTF importer failed on this file".to_string())),
    }
}
