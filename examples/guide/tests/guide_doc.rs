//! docs/guide.md shows the code this crate runs: every ```rust block of
//! the guide is a piece of src/main.rs, and every step of the file is in
//! the guide.

#[test]
fn every_code_block_of_the_guide_is_in_the_program() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let guide = std::fs::read_to_string(root.join("../../docs/guide.md")).unwrap();
    let program = std::fs::read_to_string(root.join("src/main.rs")).unwrap();
    let blocks: Vec<&str> = guide
        .split("```rust\n")
        .skip(1)
        .map(|b| b.split("\n```").next().unwrap())
        .collect();
    assert_eq!(blocks.len(), 4, "one block a step");
    for b in &blocks {
        assert!(program.contains(b), "not in src/main.rs:\n{b}");
    }
    let steps = program.matches("// --- step ").count();
    assert_eq!(
        steps,
        blocks.len(),
        "every step of the program is in the guide"
    );
}

#[test]
fn the_program_runs_its_four_steps_clean() {
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("guide");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_guide"))
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    for step in ["1-clear", "2-model", "3-framed"] {
        assert!(out.join(format!("{step}.png")).is_file(), "{step}");
    }
}
