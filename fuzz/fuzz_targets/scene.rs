//! Scene files: any text parses into a scene or an error with a position.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Err(e) = lanterna_scene::parse(std::path::Path::new("fuzz.toml"), &text) {
        assert!(!e.message.is_empty());
        assert!(e.line <= text.lines().count() + 1, "{e}");
    }
});
