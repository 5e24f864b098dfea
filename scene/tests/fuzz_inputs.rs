//! In-tree fuzz cases for the files Lanterna reads that it did not write:
//! 1,000+ mutated scene files (bytes flipped, lines dropped, doubled and
//! swapped, values replaced by wrong types and out-of-range numbers,
//! truncation) and 500 mutated glTF files (JSON values replaced or deleted,
//! bytes flipped). Each is loaded or refused with an error, never a panic;
//! a scene error's position lies inside the file.
//!
//! `LANTERNA_FUZZ_CASES=N` scales both (10,000: the defaults).

use std::path::{Path, PathBuf};

use lanterna_scene::gltf_model::{load_bytes, write_demo_model};
use lanterna_scene::parse;

fn scale() -> usize {
    std::env::var("LANTERNA_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000)
}

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    fn below(&mut self, n: usize) -> usize {
        self.next() as usize % n.max(1)
    }
}

const VALUES: &[&str] = &[
    "-1",
    "0",
    "1e39",
    "-1e39",
    // Finite extremes (issue 34): they pass the finiteness rule.
    "3e38",
    "-3e38",
    "1e-40",
    "[3e38, 0.0, 0.0]",
    "[-100.0, 0.0, 0.0]",
    "[0.0, 0.0, 0.0]",
    "nan",
    "inf",
    "\"text\"",
    "[]",
    "[1, 2]",
    "[1, 2, 3, 4, 5]",
    "{}",
    "true",
    "99999999999999999999",
    "\"\u{1F600}\"",
    "[\"a\", \"b\", \"c\"]",
];

fn mutate_scene(rng: &mut Lcg, text: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let n = lines.len().max(1);
    match rng.below(7) {
        0 => {
            let mut bytes = text.as_bytes().to_vec();
            if !bytes.is_empty() {
                let i = rng.below(bytes.len());
                bytes[i] ^= 1 << rng.below(8);
            }
            return String::from_utf8_lossy(&bytes).into_owned();
        }
        1 => {
            lines.remove(rng.below(n).min(lines.len().saturating_sub(1)));
        }
        2 => {
            let i = rng.below(n).min(lines.len().saturating_sub(1));
            let l = lines[i].clone();
            lines.insert(i, l);
        }
        3 => {
            let (a, b) = (rng.below(n), rng.below(n));
            if a < lines.len() && b < lines.len() {
                lines.swap(a, b);
            }
        }
        4 | 5 => {
            // A value replaced: `key = VALUE`.
            let with_value: Vec<usize> = (0..lines.len())
                .filter(|&i| lines[i].contains(" = "))
                .collect();
            if !with_value.is_empty() {
                let i = with_value[rng.below(with_value.len())];
                let key = lines[i].split(" = ").next().unwrap_or("").to_string();
                lines[i] = format!("{key} = {}", VALUES[rng.below(VALUES.len())]);
            }
        }
        _ => {
            let cut = rng.below(text.len() + 1);
            let cut = (0..=cut)
                .rev()
                .find(|&c| text.is_char_boundary(c))
                .unwrap_or(0);
            return text[..cut].to_string();
        }
    }
    lines.join("\n")
}

/// What a scene that loaded may hold: every number within the ranges the
/// checker documents (a finite extreme that passed would draw garbage).
fn plausible(scene: &lanterna_scene::Scene, case: usize, text: &str) {
    use lanterna_passes::lighting::Light;
    let within = |v: lanterna::glam::Vec3, lo: f32, hi: f32| {
        v.cmpge(lanterna::glam::Vec3::splat(lo)).all()
            && v.cmple(lanterna::glam::Vec3::splat(hi)).all()
    };
    for l in &scene.lights {
        let (color, ok) = match l {
            Light::Directional { toward, color } => (*color, toward.is_normalized()),
            Light::Point {
                position, color, ..
            } => (*color, position.is_finite()),
            Light::Spot {
                direction, color, ..
            } => (*color, direction.is_normalized()),
        };
        assert!(
            ok && within(color, 0.0, 1e6),
            "case {case}: a light {l:?} loaded from\n{text}"
        );
    }
    for m in scene.materials.values() {
        assert!(
            within(m.diffuse, 0.0, 1.0)
                && within(m.specular, 0.0, 1.0)
                && within(m.emission, 0.0, 1e6),
            "case {case}: a material {m:?} loaded from\n{text}"
        );
    }
    for (_, _, i) in &scene.instances {
        let t = i.matrix().w_axis.truncate();
        assert!(
            within(t, -1e6, 1e6),
            "case {case}: an instance at {t} loaded from\n{text}"
        );
    }
}

#[test]
fn mutated_scene_files_are_loaded_or_refused_with_a_position() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../samples/scenes");
    let mut seeds: Vec<(PathBuf, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            let t = std::fs::read_to_string(&p).unwrap();
            (p, t)
        })
        .collect();
    seeds.sort();
    assert!(seeds.len() >= 6);
    let total = (scale() / 10).max(1) + 200;
    let mut rng = Lcg(0x5ce7e);
    let (mut loaded, mut refused) = (0usize, 0usize);
    for case in 0..total {
        let (path, text) = &seeds[case % seeds.len()];
        let mut t = text.clone();
        for _ in 0..1 + rng.below(3) {
            t = mutate_scene(&mut rng, &t);
        }
        match parse(path, &t) {
            Ok(scene) => {
                loaded += 1;
                plausible(&scene, case, &t);
            }
            Err(e) => {
                refused += 1;
                let lines = t.lines().count().max(1);
                assert!(!e.message.is_empty(), "case {case}: empty message");
                if e.line > 0 {
                    assert!(
                        e.line <= lines + 1 && e.column >= 1,
                        "case {case}: {e} is outside the {lines}-line file:\n{t}"
                    );
                }
            }
        }
    }
    println!("scenes: {total} mutated files, {loaded} loaded, {refused} refused");
    assert!(refused > total / 2, "the mutations do break files");
}

fn mutate_json(rng: &mut Lcg, v: &mut serde_json::Value, depth: usize) {
    use serde_json::Value;
    let replacement = |rng: &mut Lcg| -> Value {
        match rng.below(9) {
            0 => Value::from(-1),
            1 => Value::from(u32::MAX),
            2 => Value::from(0),
            3 => Value::from(1e30),
            4 => Value::from("x"),
            5 => Value::Null,
            6 => Value::Array(vec![]),
            7 => Value::from(rng.below(8)),
            _ => serde_json::json!({}),
        }
    };
    match v {
        Value::Object(map) if !map.is_empty() => {
            let keys: Vec<String> = map.keys().cloned().collect();
            let k = &keys[rng.below(keys.len())];
            if depth > 0 && rng.below(3) != 0 {
                mutate_json(rng, map.get_mut(k).unwrap(), depth - 1);
            } else if rng.below(3) == 0 {
                map.remove(k);
            } else {
                map.insert(k.clone(), replacement(rng));
            }
        }
        Value::Array(items) if !items.is_empty() => {
            let i = rng.below(items.len());
            if depth > 0 && rng.below(3) != 0 {
                mutate_json(rng, &mut items[i], depth - 1);
            } else {
                items[i] = replacement(rng);
            }
        }
        other => *other = replacement(rng),
    }
}

#[test]
fn mutated_gltf_files_are_loaded_or_refused_never_panic() {
    let dir = std::env::temp_dir().join(format!("lanterna-fuzz-gltf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let seed_path = dir.join("demo.gltf");
    write_demo_model(&seed_path).unwrap();
    let seed = std::fs::read(&seed_path).unwrap();
    let json: serde_json::Value = serde_json::from_slice(&seed).unwrap();
    assert!(load_bytes(&seed_path, &seed).is_ok(), "the seed loads");
    let total = (scale() / 20).max(1);
    let mut rng = Lcg(0x6175);
    let (mut loaded, mut refused) = (0usize, 0usize);
    for case in 0..total {
        let bytes = if case % 5 == 4 {
            let mut b = seed.clone();
            for _ in 0..1 + rng.below(4) {
                let i = rng.below(b.len());
                b[i] ^= 1 << rng.below(8);
            }
            b
        } else {
            let mut v = json.clone();
            for _ in 0..1 + rng.below(2) {
                mutate_json(&mut rng, &mut v, 4);
            }
            serde_json::to_vec(&v).unwrap()
        };
        match load_bytes(Path::new(&format!("case-{case}.gltf")), &bytes) {
            Ok(_) => loaded += 1,
            Err(e) => {
                assert!(!e.to_string().is_empty(), "case {case}");
                refused += 1;
            }
        }
    }
    println!("glTF: {total} mutated files, {loaded} loaded, {refused} refused");
    assert!(refused > total / 4, "the mutations do break files");
}

/// The bug the glTF cases found: the gltf crate indexes a primitive's
/// POSITION accessor before checking it exists, and panicked.
#[test]
fn a_position_accessor_out_of_range_is_an_error_not_a_panic() {
    let text = br#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
"nodes":[{"mesh":0}],"meshes":[{"primitives":[{"attributes":{"POSITION":5}}]}],
"accessors":[]}"#;
    let e = load_bytes(Path::new("bad.gltf"), text).unwrap_err();
    assert!(
        e.to_string()
            .contains("meshes[0].primitives[0] uses accessor 5, but the file has 0"),
        "{e}"
    );
}

/// The bug cargo fuzz found next: a relative URI whose escapes are not
/// UTF-8 made the gltf crate unwrap an error.
#[test]
fn a_uri_with_bad_escapes_is_an_error_not_a_panic() {
    let text = br#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"a%AA.bin"}]}"#;
    let e = load_bytes(Path::new("bad.gltf"), text).unwrap_err();
    assert!(
        e.to_string().contains("is not valid percent-encoded UTF-8"),
        "{e}"
    );
    // Valid escapes are fine (and then the file is simply missing).
    let text = br#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"a%20b.bin"}]}"#;
    let e = load_bytes(Path::new("ok.gltf"), text).unwrap_err();
    assert!(!e.to_string().contains("percent"), "{e}");
}

/// The glTF input cargo fuzz found, kept as a regression.
#[test]
fn the_fuzzed_gltf_crash_stays_fixed() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fuzz-regressions/gltf-bad-uri-escape.gltf");
    let bytes = std::fs::read(&path).unwrap();
    assert!(load_bytes(&path, &bytes).is_err());
    assert!(lanterna_scene::gltf_model::load(&path).is_err());
}
