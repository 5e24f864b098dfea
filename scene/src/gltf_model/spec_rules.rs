//! More of the glTF 2.0 specification's MUST rules (issue 34), each of
//! which a file broke with nothing said: a GLB whose header length is not
//! the file's or with a second BIN chunk, a scene listing a root twice, a
//! node matrix that is not a transform (all zeros), a `weights` animation
//! on a node whose mesh has no morph targets; and one warning for a textured
//! material on a primitive without the TEXCOORD set the texture reads
//! (glTF-Validator's error, but files in the wild do it: the texture is
//! then read at texture coordinate 0).

use std::path::Path;

use gltf::json::validation::Checked;

use super::GltfError;

/// The GLB container's structure: version 2, the header's length the
/// file's, chunks within it, a JSON chunk first and at most one BIN chunk,
/// second.
pub(super) fn check_glb(path: &Path, bytes: &[u8]) -> Result<(), GltfError> {
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    let fail = |m: String| GltfError::new(path, format!("the GLB container: {m}"));
    let word = |at: usize| {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err(fail("its 12-byte header is cut short".into()));
    };
    if version != 2 {
        return Err(fail(format!(
            "version {version}: only GLB version 2 is read"
        )));
    }
    if length as usize != bytes.len() {
        return Err(fail(format!(
            "its header says {length} bytes, but the file has {} (glTF: the length is the \
             whole file's)",
            bytes.len()
        )));
    }
    const JSON: u32 = 0x4E4F_534A;
    const BIN: u32 = 0x004E_4942;
    let (mut at, mut index, mut bins) = (12usize, 0usize, 0usize);
    while at < bytes.len() {
        let (Some(size), Some(kind)) = (word(at), word(at + 4)) else {
            return Err(fail(format!("chunk {index}'s header is cut short")));
        };
        let end = at + 8 + size as usize;
        if end > bytes.len() {
            return Err(fail(format!(
                "chunk {index} of {size} bytes runs past the file's end"
            )));
        }
        match (index, kind) {
            (0, JSON) => {}
            (0, _) => return Err(fail("its first chunk is not JSON".into())),
            (_, JSON) => return Err(fail(format!("chunk {index} is a second JSON chunk"))),
            (1, BIN) => bins += 1,
            (_, BIN) => {
                return Err(fail(format!(
                    "chunk {index} is a BIN chunk: the one BIN chunk is the second{}",
                    if bins > 0 { " (and there is one)" } else { "" }
                )))
            }
            // Chunks of other types are ignored, as glTF requires.
            _ => {}
        }
        at = end;
        index += 1;
    }
    Ok(())
}

/// The JSON rules: unique scene roots, decomposable matrices, `weights`
/// targets with morph targets; a warning for textured materials without
/// their TEXCOORD sets.
pub(super) fn check(path: &Path, root: &gltf::json::Root) -> Result<(), GltfError> {
    let fail = |message: String| GltfError::new(path, message);
    for (s, scene) in root.scenes.iter().enumerate() {
        let mut seen = std::collections::HashSet::new();
        for (k, node) in scene.nodes.iter().enumerate() {
            if !seen.insert(node.value()) {
                return Err(fail(format!(
                    "scenes[{s}].nodes[{k}] lists node {} again: a scene's roots are unique",
                    node.value()
                )));
            }
        }
    }
    for (i, node) in root.nodes.iter().enumerate() {
        if let Some(m) = &node.matrix {
            // A TRS matrix has a last row of 0, 0, 0, 1 and three
            // non-zero scales; all zeros (or another projective row) is no
            // transform at all.
            let last_row = [m[3], m[7], m[11], m[15]];
            let column =
                |c: usize| (m[4 * c].powi(2) + m[4 * c + 1].powi(2) + m[4 * c + 2].powi(2)).sqrt();
            if last_row != [0.0, 0.0, 0.0, 1.0] || (0..3).any(|c| column(c) < 1e-12) {
                return Err(fail(format!(
                    "nodes[{i}].matrix is {m:?}: glTF node matrices are translation, rotation \
                     and scale (last row 0, 0, 0, 1, no zero scale)"
                )));
            }
        }
    }
    for (a, animation) in root.animations.iter().enumerate() {
        for (c, channel) in animation.channels.iter().enumerate() {
            let weights = matches!(
                channel.target.path,
                Checked::Valid(gltf::json::animation::Property::MorphTargetWeights)
            );
            if !weights {
                continue;
            }
            let node = root.nodes.get(channel.target.node.value());
            let targets = node
                .and_then(|n| n.mesh)
                .and_then(|m| root.meshes.get(m.value()))
                .is_some_and(|m| {
                    m.primitives
                        .iter()
                        .any(|p| p.targets.as_ref().is_some_and(|t| !t.is_empty()))
                });
            if !targets {
                return Err(fail(format!(
                    "animations[{a}].channels[{c}] animates the weights of node {}, whose mesh \
                     has no morph targets",
                    channel.target.node.value()
                )));
            }
        }
    }
    if let Some(w) = missing_texcoords(root) {
        log::warn!("{}: {w}", path.display());
    }
    Ok(())
}

/// The first texture a primitive's material samples whose TEXCOORD set the
/// primitive lacks, and how many such primitives there are.
pub(super) fn missing_texcoords(root: &gltf::json::Root) -> Option<String> {
    let mut first = None;
    let mut count = 0usize;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let Some(material) = prim.material.and_then(|i| root.materials.get(i.value())) else {
                continue;
            };
            let pbr = &material.pbr_metallic_roughness;
            let sets = [
                pbr.base_color_texture
                    .as_ref()
                    .map(|t| ("baseColorTexture", t.tex_coord)),
                pbr.metallic_roughness_texture
                    .as_ref()
                    .map(|t| ("metallicRoughnessTexture", t.tex_coord)),
                material
                    .normal_texture
                    .as_ref()
                    .map(|t| ("normalTexture", t.tex_coord)),
                material
                    .occlusion_texture
                    .as_ref()
                    .map(|t| ("occlusionTexture", t.tex_coord)),
                material
                    .emissive_texture
                    .as_ref()
                    .map(|t| ("emissiveTexture", t.tex_coord)),
            ];
            for (what, set) in sets.into_iter().flatten() {
                let has = prim.attributes.keys().any(|k| {
                    matches!(k, Checked::Valid(gltf::json::mesh::Semantic::TexCoords(n)) if *n == set)
                });
                if !has {
                    count += 1;
                    first.get_or_insert_with(|| {
                        format!(
                            "meshes[{m}].primitives[{p}] has no TEXCOORD_{set}, which its \
                             material's {what} reads"
                        )
                    });
                    break;
                }
            }
        }
    }
    first.map(|f| {
        format!(
            "{f} (and {} more primitives): read at texture coordinate 0",
            count - 1
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_textured_material_without_its_texcoord_set_is_named_once() {
        let root: gltf::json::Root = serde_json::from_value(serde_json::json!({
            "asset": {"version": "2.0"},
            "meshes": [{"primitives": [
                {"attributes": {"POSITION": 0}, "material": 0},
                {"attributes": {"POSITION": 0}, "material": 0},
                {"attributes": {"POSITION": 0, "TEXCOORD_0": 0}, "material": 0}
            ]}],
            "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
            "textures": [{"source": 0}],
            "images": [{"uri": "a.png"}],
            "accessors": [{"componentType": 5126, "count": 3, "type": "VEC3"}]
        }))
        .unwrap();
        let w = missing_texcoords(&root).expect("two primitives lack TEXCOORD_0");
        assert_eq!(
            w,
            "meshes[0].primitives[0] has no TEXCOORD_0, which its material's baseColorTexture \
             reads (and 1 more primitives): read at texture coordinate 0"
        );
    }
}
