//! What the programs write as glTF: base64 for data URIs, and the
//! viewer's demo model.

use std::path::Path;

/// Standard base64 (with padding), for data URIs in written glTF files.
pub fn base64(data: &[u8]) -> String {
    const T: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(data.len().div_ceil(3) * 4);
    for c in data.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(T[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// Writes the viewer's demo model: a UV sphere (positions, normals, uvs,
/// u32 indices) twice — one red and rough, one blue, shiny and glowing,
/// moved and scaled by its node and bobbing up and down (a two-second
/// animation) — in one self-contained `.gltf`.
pub fn write_demo_model(path: &Path) -> std::io::Result<()> {
    use serde_json::json;
    let (v, i) = lanterna_passes::shapes::uv_sphere(1.0, 48, 24);
    let mut bin: Vec<u8> = Vec::new();
    for q in &v {
        bin.extend(
            [q.position.x, q.position.y, q.position.z]
                .iter()
                .flat_map(|f| f.to_le_bytes()),
        );
    }
    let normals_at = bin.len();
    for q in &v {
        bin.extend(
            [q.normal.x, q.normal.y, q.normal.z]
                .iter()
                .flat_map(|f| f.to_le_bytes()),
        );
    }
    let uvs_at = bin.len();
    for q in &v {
        bin.extend([q.uv.x, q.uv.y].iter().flat_map(|f| f.to_le_bytes()));
    }
    let indices_at = bin.len();
    bin.extend(i.iter().flat_map(|x| x.to_le_bytes()));
    // The blue sphere bobs: up 0.4 and back over two seconds.
    let times_at = bin.len();
    bin.extend([0.0f32, 1.0, 2.0].iter().flat_map(|f| f.to_le_bytes()));
    let moves_at = bin.len();
    bin.extend(
        [1.2f32, 0.2, 0.0, 1.2, 0.6, 0.0, 1.2, 0.2, 0.0]
            .iter()
            .flat_map(|f| f.to_le_bytes()),
    );
    let n = v.len();
    let doc = json!({
        "asset": {"version": "2.0", "generator": "lanterna-samples"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [
            {"name": "red", "mesh": 0, "translation": [-1.1, 0.0, 0.0]},
            {"name": "blue", "mesh": 1, "translation": [1.2, 0.2, 0.0], "scale": [0.8, 0.8, 0.8]}
        ],
        "materials": [
            {"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.25, 0.2, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.9}},
            {"pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.35, 0.8, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.35}, "emissiveFactor": [0.0, 0.03, 0.08]}
        ],
        "meshes": [
            {"name": "sphere", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]},
            {"name": "sphere", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 1}]}
        ],
        "buffers": [{"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64(&bin))}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": normals_at},
            {"buffer": 0, "byteOffset": normals_at, "byteLength": uvs_at - normals_at},
            {"buffer": 0, "byteOffset": uvs_at, "byteLength": indices_at - uvs_at},
            {"buffer": 0, "byteOffset": indices_at, "byteLength": times_at - indices_at},
            {"buffer": 0, "byteOffset": times_at, "byteLength": moves_at - times_at},
            {"buffer": 0, "byteOffset": moves_at, "byteLength": bin.len() - moves_at}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": [-1.0, -1.0, -1.0], "max": [1.0, 1.0, 1.0]},
            {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": n, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5125, "count": i.len(), "type": "SCALAR"},
            {"bufferView": 4, "componentType": 5126, "count": 3, "type": "SCALAR", "min": [0.0], "max": [2.0]},
            {"bufferView": 5, "componentType": 5126, "count": 3, "type": "VEC3"}
        ],
        "animations": [{
            "name": "bob",
            "samplers": [{"input": 4, "output": 5}],
            "channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}]
        }]
    });
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(
        path,
        serde_json::to_string(&doc).map_err(std::io::Error::other)?,
    )
}
