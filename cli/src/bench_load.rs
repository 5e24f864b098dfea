//! `lanterna bench gltf-chain`: loading a glTF whose nodes form one chain
//! (each node the only child of the one before), at 50,000, 100,000,
//! 200,000 and 300,000 nodes: the load must grow linearly (issue 34: it
//! was quadratic, 300,000 nodes took 90 s). Medians of 3, each a fresh
//! file in the temporary directory.

use std::fmt::Write as _;
use std::time::Instant;

/// A glTF 2.0 file (JSON) of `n` nodes in one chain, a scene of the first,
/// no meshes.
pub fn chain(n: usize) -> String {
    let mut nodes = String::with_capacity(n * 24);
    for i in 0..n {
        if i > 0 {
            nodes.push(',');
        }
        if i + 1 < n {
            let _ = write!(nodes, "{{\"children\":[{}]}}", i + 1);
        } else {
            nodes.push_str("{\"mesh\":0}");
        }
    }
    // One triangle at the chain's end: a scene draws something.
    let positions: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    let data = lanterna_scene::gltf_model::base64(&positions);
    format!(
        "{{\"asset\":{{\"version\":\"2.0\"}},\"scene\":0,\"scenes\":[{{\"nodes\":[0]}}],\
         \"nodes\":[{nodes}],\
         \"meshes\":[{{\"primitives\":[{{\"attributes\":{{\"POSITION\":0}}}}]}}],\
         \"accessors\":[{{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\
         \"min\":[0,0,0],\"max\":[1,1,0]}}],\
         \"bufferViews\":[{{\"buffer\":0,\"byteLength\":36}}],\
         \"buffers\":[{{\"byteLength\":36,\"uri\":\"data:application/octet-stream;base64,{data}\"}}]}}"
    )
}

/// The table: nodes, median seconds to load, and the ratio to the size
/// before (linear: the nodes' ratio).
pub fn run() -> Result<String, String> {
    let dir = std::env::temp_dir().join(format!("lanterna-bench-chain-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let mut out = String::from(
        "| nodes | load (median of 3) | / the size before | nodes / before |\n|---|---|---|---|\n",
    );
    let mut before: Option<(usize, f64)> = None;
    for n in [50_000, 100_000, 200_000, 300_000] {
        let path = dir.join(format!("chain-{n}.gltf"));
        std::fs::write(&path, chain(n)).map_err(|e| e.to_string())?;
        let mut times = Vec::new();
        for _ in 0..3 {
            let t = Instant::now();
            lanterna_scene::gltf_model::load(&path).map_err(|e| e.to_string())?;
            times.push(t.elapsed().as_secs_f64());
        }
        times.sort_by(f64::total_cmp);
        let median = times[1];
        let (ratio, nodes) = match before {
            Some((m, t)) => (
                format!("{:.2}", median / t),
                format!("{:.2}", n as f64 / m as f64),
            ),
            None => ("-".into(), "-".into()),
        };
        let _ = writeln!(out, "| {n} | {median:.3} s | {ratio} | {nodes} |");
        before = Some((n, median));
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(out)
}
