//! Lengths in a file never decide how much is allocated: a SPIR-V header
//! that claims millions of ids, a glTF buffer that claims 100 MB, and a
//! GLB chunk whose length field says 100 MB are refused (or reflected)
//! while the process allocates no more than a few megabytes for them. A
//! counting allocator measures the peak.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc(layout);
        if !p.is_null() {
            let now = CURRENT.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        System.dealloc(p, layout);
        CURRENT.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The most bytes allocated at once above the starting point while `f` runs.
fn peak_during<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = CURRENT.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let value = f();
    (value, PEAK.load(Ordering::Relaxed).saturating_sub(base))
}

const LIMIT: usize = 8 << 20;

fn corpus_words(rel: &str) -> Vec<u32> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/corpus/spirv-sascha-willems")
        .join(rel);
    std::fs::read(path)
        .unwrap()
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

// One test: the allocator's counters are process-wide.
#[test]
fn claimed_lengths_do_not_allocate() {
    // SPIR-V: the largest id bound the scan accepts, and far past it.
    let mut words = corpus_words("bloom/phongpass.vert.spv");
    for bound in [0x3f_ffff, 0xffff_ffff] {
        words[3] = bound;
        let (result, peak) = peak_during(|| lanterna::reflect::reflect(&words, "bound.vert"));
        println!(
            "SPIR-V id bound {bound:#x}: {} after {peak} bytes",
            result.is_ok()
        );
        assert!(peak < LIMIT, "id bound {bound:#x}: {peak} bytes");
    }

    let dir = std::env::temp_dir().join(format!("lanterna-alloc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // glTF: a buffer claiming 100 MB, holding 12 bytes.
    let gltf = dir.join("claims.gltf");
    std::fs::write(
        &gltf,
        r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
"nodes":[{"mesh":0}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
"accessors":[{"bufferView":0,"componentType":5126,"count":8000000,"type":"VEC3",
"min":[0,0,0],"max":[1,1,1]}],
"bufferViews":[{"buffer":0,"byteLength":96000000}],
"buffers":[{"byteLength":100000000,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAA"}]}"#,
    )
    .unwrap();
    let (result, peak) = peak_during(|| lanterna_scene::gltf_model::load(&gltf));
    let e = result.expect_err("a 12-byte buffer cannot hold 100 MB");
    println!("glTF buffer claiming 100 MB: '{e}' after {peak} bytes");
    assert!(peak < LIMIT, "glTF: {peak} bytes");
    // GLB: a BIN chunk whose length field says 100 MB.
    let json = br#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":100000000}]}  "#;
    let mut glb = Vec::new();
    glb.extend_from_slice(b"glTF");
    glb.extend_from_slice(&2u32.to_le_bytes());
    let total = 12 + 8 + json.len() + 8 + 16;
    glb.extend_from_slice(&(total as u32).to_le_bytes());
    glb.extend_from_slice(&(json.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"JSON");
    glb.extend_from_slice(json);
    glb.extend_from_slice(&100_000_000u32.to_le_bytes());
    glb.extend_from_slice(b"BIN\0");
    glb.extend_from_slice(&[0u8; 16]);
    let path = dir.join("claims.glb");
    std::fs::write(&path, &glb).unwrap();
    let (result, peak) = peak_during(|| lanterna_scene::gltf_model::load(&path));
    let e = result.expect_err("a 16-byte chunk cannot hold 100 MB");
    println!("GLB chunk claiming 100 MB: '{e}' after {peak} bytes");
    assert!(peak < LIMIT, "GLB: {peak} bytes");
}
