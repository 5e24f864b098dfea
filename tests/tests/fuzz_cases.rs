//! The in-tree fuzz cases (the coverage-guided targets are in fuzz/, run by
//! `ci/fuzz MINUTES`): mutated SPIR-V modules and random render-graph
//! declarations, valid and invalid. Each must give a result or an error,
//! never a panic, and finish (a loop would hang the test).
//!
//! `LANTERNA_FUZZ_CASES=N` sets the reflection cases (10,000 by default) and
//! the graph cases (a fifth of that).

use std::path::Path;

use lanterna::graph::{DepthLoad, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::reflect::reflect;
use lanterna::vk;

fn cases() -> usize {
    std::env::var("LANTERNA_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000)
}

fn corpus(rel: &str) -> Vec<u32> {
    let root = std::env::var_os("LANTERNA_CORPUS")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/corpus/spirv-sascha-willems")
        });
    std::fs::read(root.join(rel))
        .unwrap()
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

/// A tiny deterministic generator, so a failure names the case.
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

/// One mutation of `w` (never empty after the header).
fn mutate(rng: &mut Lcg, w: &mut Vec<u32>, case: usize) {
    let body = |rng: &mut Lcg, w: &Vec<u32>| 5 + rng.below(w.len() - 5);
    match case % 8 {
        0 => {
            let i = rng.below(w.len());
            w[i] ^= 1 << (rng.next() % 32);
        }
        1 => w.truncate(rng.below(w.len())),
        2 => {
            // An instruction's word count set to something wild.
            let i = body(rng, w);
            w[i] = (w[i] & 0xffff) | (((rng.next() % 0xffff) as u32) << 16);
        }
        3 => {
            // An id operand out of range.
            let i = body(rng, w);
            w[i] = 0x7fff_0000 | (rng.next() as u32 & 0xffff);
        }
        4 => {
            // The id bound in the header, anywhere up to u32::MAX.
            w[3] = rng.next() as u32;
        }
        5 => {
            // A stretch of words duplicated elsewhere (instructions out of
            // their sections, doubled definitions).
            let (a, b) = (body(rng, w), body(rng, w));
            let (lo, hi) = (a.min(b), a.max(b).min(a.min(b) + 64));
            let chunk: Vec<u32> = w[lo..hi].to_vec();
            let at = body(rng, w);
            w.splice(at..at, chunk);
        }
        6 => {
            // A stretch deleted.
            let a = body(rng, w);
            let n = 1 + rng.below(32);
            w.drain(a..(a + n).min(w.len()));
        }
        _ => {
            for _ in 0..8 {
                let i = rng.below(w.len());
                w[i] = rng.next() as u32;
            }
        }
    }
}

#[test]
fn mutated_modules_are_errors_or_reflections_never_panics() {
    let seeds = [
        "bloom/phongpass.vert.spv",
        "bloom/gaussblur.frag.spv",
        "computeheadless/headless.comp.spv",
        "base/uioverlay.vert.spv",
        "pbrtexture/pbrtexture.frag.spv",
        "raytracingbasic/raygen.rgen.spv",
        "meshshader/meshshader.mesh.spv",
        "tessellation/pntriangles.tesc.spv",
    ];
    let seeds: Vec<(&str, Vec<u32>)> = seeds
        .iter()
        .filter(|s| {
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../shared/corpus/spirv-sascha-willems")
                .join(s)
                .exists()
        })
        .map(|s| (*s, corpus(s)))
        .collect();
    assert!(seeds.len() >= 4, "the corpus seeds are there");
    let total = cases();
    let mut rng = Lcg(0x5eed);
    let (mut ok, mut refused) = (0usize, 0usize);
    for case in 0..total {
        let (seed, words) = &seeds[case % seeds.len()];
        let mut w = words.clone();
        // One to three mutations on top of each other.
        for k in 0..=(case / seeds.len()) % 3 {
            if w.len() > 5 {
                mutate(&mut rng, &mut w, case / seeds.len() + k);
            }
        }
        let name = format!("{seed}#{case}");
        match reflect(&w, &name) {
            Ok(_) => ok += 1,
            Err(e) => {
                assert!(!e.to_string().is_empty(), "{name}: an empty error");
                // Always a reflection error naming the module.
                let module = match e.reflect_error() {
                    Some(r) => r.module(),
                    None => panic!("{name}: not a reflection error: {e}"),
                };
                assert_eq!(module, name);
                refused += 1;
            }
        }
    }
    println!("reflection: {total} mutated modules, {ok} reflected, {refused} refused");
    assert_eq!(ok + refused, total);
    assert!(refused > total / 4, "the mutations do break modules");
}

/// Random declarations: images and buffers (some of size zero), passes of
/// every kind with random uses (some that do not fit the resource, some of a
/// handle from another graph), `after` edges to existing, unknown or later
/// passes (cycles), and random outputs.
#[test]
fn random_graph_declarations_compile_or_are_refused_never_panic() {
    let total = (cases() / 5).max(1);
    let mut rng = Lcg(0x9a7f);
    let (mut compiled, mut refused) = (0usize, 0usize);
    let formats = [
        vk::Format::R8G8B8A8_UNORM,
        vk::Format::R16G16B16A16_SFLOAT,
        vk::Format::D32_SFLOAT,
    ];
    for case in 0..total {
        let mut foreign = RenderGraph::new();
        let stranger = foreign.image("stranger", ImageInfo::new_2d(formats[0], 4, 4));
        let mut g = RenderGraph::new();
        // Even cases are careful (mostly valid: sizes ≥ 1, uses that fit,
        // reads of what was written); odd ones are anything goes.
        let careful = case % 2 == 0;
        let mut images = Vec::new();
        let mut buffers = Vec::new();
        for i in 0..1 + rng.below(5) {
            let w = rng.below(5) as u32 + careful as u32; // 0 is invalid
            let format = formats[rng.below(3)];
            let info = ImageInfo::new_2d(format, w, 4).mips(1 + rng.below(3) as u32);
            images.push((g.image(&format!("img{i}"), info), format));
        }
        for i in 0..rng.below(4) {
            let size = (rng.below(3) as u64 + careful as u64) * 64;
            buffers.push(g.buffer(&format!("buf{i}"), size));
        }
        let mut written = vec![false; images.len()];
        let passes = 1 + rng.below(12);
        for p in 0..passes {
            let name = format!("p{p}");
            let kind = rng.below(3);
            let mut b = match kind {
                0 => g.add_pass(&name),
                1 => g.add_compute_pass(&name),
                _ => g.add_transfer_pass(&name),
            };
            for _ in 0..1 + rng.below(4) {
                let k = rng.below(images.len());
                let (img, format) = images[k];
                if careful {
                    let depth = format == vk::Format::D32_SFLOAT;
                    b = match (kind, written[k], depth) {
                        (0, true, false) if rng.below(2) == 0 => b.read(img),
                        (0, _, true) => b.depth(img, DepthLoad::Clear(1.0)),
                        (0, _, false) => b.write_color(img, LoadOp::Clear([0.0; 4])),
                        (1, _, false) => b.storage_write(img),
                        (2, _, _) => b.copy_dst(img),
                        _ => continue,
                    };
                    written[k] = true;
                    continue;
                }
                let img = if rng.below(20) == 0 { stranger } else { img };
                b = match (rng.below(10), buffers.is_empty()) {
                    (0, _) => b.read(img),
                    (1, _) => b.write_color(img, LoadOp::Clear([0.0; 4])),
                    (2, _) => b.depth(img, DepthLoad::Clear(1.0)),
                    (3, _) => b.storage_write(img),
                    (4, _) => b.read_mip(img, rng.below(4) as u32),
                    (5, _) => b.copy_dst(img),
                    (6, false) => b.storage_read(buffers[rng.below(buffers.len())]),
                    (7, false) => b.storage_write(buffers[rng.below(buffers.len())]),
                    (8, false) => b.uniform(buffers[rng.below(buffers.len())]),
                    _ => b.copy_src(img),
                };
            }
            if rng.below(4) == 0 {
                // An earlier pass, a later one (a possible cycle) or none.
                let to = if careful {
                    rng.below(p.max(1))
                } else {
                    rng.below(passes + 2)
                };
                b = b.after(&format!("p{to}"));
            }
            let _ = b;
        }
        let images: Vec<_> = images.into_iter().map(|(h, _)| h).collect();
        for _ in 0..1 + rng.below(2) {
            let img = images[rng.below(images.len())];
            g.output(
                img,
                [Output::Readback, Output::Present, Output::Export(None)][rng.below(3)],
            );
        }
        match g.compile() {
            Ok(plan) => {
                compiled += 1;
                // The order runs each kept pass once.
                let mut seen = plan.order.clone();
                seen.sort_unstable();
                seen.dedup();
                assert_eq!(
                    seen.len(),
                    plan.order.len(),
                    "case {case}: {:?}",
                    plan.order
                );
                assert!(plan.order.iter().all(|&p| p < passes), "case {case}");
                assert_eq!(plan.barriers.len(), plan.order.len(), "case {case}");
            }
            Err(e) => {
                assert!(!e.to_string().is_empty(), "case {case}: an empty error");
                refused += 1;
            }
        }
    }
    println!("graphs: {total} random declarations, {compiled} compiled, {refused} refused");
    assert!(
        compiled > 0 && refused > 0,
        "{compiled} compiled, {refused} refused"
    );
}

/// Inputs cargo fuzz found (tests/fuzz-regressions/): each is refused with
/// an error at once.
#[test]
fn what_cargo_fuzz_found_stays_fixed() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz-regressions");
    // A mutated tessellation shader whose access chains form a cycle: the
    // reflector followed it forever.
    let bytes = std::fs::read(dir.join("reflect-access-chain-cycle.spv")).unwrap();
    let words: Vec<u32> = bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    let e = reflect(&words, "cycle.tesc").unwrap_err();
    assert!(
        matches!(e.reflect_error(), Some(lanterna::ReflectError::Malformed { module, .. }) if module == "cycle.tesc"),
        "{e}"
    );
    assert!(
        e.to_string().contains("through access chains, on itself"),
        "{e}"
    );
    // A module cut inside an instruction, and bytes that are no module.
    let vert = lanterna_shaders::TRIANGLE_VERT;
    let mut at = 5;
    while (vert[at] >> 16) < 3 {
        at += (vert[at] >> 16) as usize;
    }
    let cut = reflect(&vert[..at + 1], "cut.vert").unwrap_err();
    assert!(
        matches!(cut.reflect_error(), Some(lanterna::ReflectError::Malformed { word, .. }) if *word == at),
        "{cut}"
    );
    let text = lanterna::reflect::reflect_bytes(b"not spir-v!!", "text.spv").unwrap_err();
    assert!(
        matches!(
            text.reflect_error(),
            Some(lanterna::ReflectError::NotSpirv { .. })
        ),
        "{text}"
    );
}
