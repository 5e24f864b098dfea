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
    bytes: &[u8],
    base: Option<&Path>,
) -> Result<Imported, GltfError> {
    let fail = |message: String| GltfError::new(path, message);
    let unchecked =
        gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| fail(e.to_string()))?;
    precheck(path, unchecked.document.as_json())?;
    if let Some(base) = base {
        check_files(path, base, unchecked.document.as_json())?;
    }
    let mut json = unchecked.document.into_json();
    // Lanterna reads quantized attributes itself; the gltf crate (1.4)
    // refuses the extension when it is required.
    json.extensions_required
        .retain(|e| e != "KHR_mesh_quantization");
    catch(path, move || {
        let document = gltf::Document::from_json(json)?;
        let buffers = gltf::import_buffers(&document, base, unchecked.blob)?;
        let images = gltf::import_images(&document, base, &buffers)?;
        Ok((document, buffers, images))
    })
}

/// What the gltf crate (1.4) does not check before it indexes: a
/// primitive's POSITION accessor out of range panics inside its validation
/// (found by fuzzing: fuzz_inputs.rs). Such files are refused here first.
fn precheck(path: &Path, root: &gltf::json::Root) -> Result<(), GltfError> {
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
            if !percent_decodes_to_utf8(uri) {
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
    Ok(())
}

/// Every buffer and image a relative URI names can be read: an error
/// names that file (and the glTF that refers to it), not only the glTF, as
/// the gltf crate's own error would.
fn check_files(path: &Path, base: &Path, root: &gltf::json::Root) -> Result<(), GltfError> {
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
        let Some(uri) = uri.filter(|u| !u.contains(':')) else {
            continue;
        };
        let Some(relative) = percent_decode(uri) else {
            continue; // refused by the precheck already
        };
        let file = base.join(relative);
        if let Err(e) = std::fs::File::open(&file) {
            return Err(GltfError::new(
                &file,
                format!(
                    "cannot read it ({e}); {what}[{i}] of {} refers to it as '{uri}'",
                    path.display()
                ),
            ));
        }
    }
    Ok(())
}

/// `uri` with its `%XX` escapes decoded, if that is valid UTF-8.
fn percent_decode(uri: &str) -> Option<String> {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        match (
            b[i],
            b.get(i + 1).copied().and_then(hex),
            b.get(i + 2).copied().and_then(hex),
        ) {
            (b'%', Some(h), Some(l)) => {
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            (c, ..) => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8(out).ok()
}

/// Whether `%XX` escapes in `uri` decode to valid UTF-8.
fn percent_decodes_to_utf8(uri: &str) -> bool {
    percent_decode(uri).is_some()
}

pub(super) type Imported = (
    gltf::Document,
    Vec<gltf::buffer::Data>,
    Vec<gltf::image::Data>,
);

/// Runs the gltf crate's import, turning its errors, and any panic inside
/// it, into a [`GltfError`]: a broken file never takes the program down.
fn catch(
    path: &Path,
    import: impl FnOnce() -> gltf::Result<Imported> + std::panic::UnwindSafe,
) -> Result<Imported, GltfError> {
    let fail = |message: String| GltfError::new(path, message);
    match std::panic::catch_unwind(import) {
        Ok(Ok(imported)) => Ok(imported),
        Ok(Err(e)) => Err(fail(e.to_string())),
        Err(_) => Err(fail("the glTF importer failed on this file".to_string())),
    }
}
