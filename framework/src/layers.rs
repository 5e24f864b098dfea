//! The crate's layers, lowest first, and a test that holds the code to
//! them: a module may `use crate::` only modules of lower rank, and the
//! files of one directory may not import each other in a circle
//! (`file_circles.rs` checks that for every file of every crate).
//!
//! | rank | modules | what |
//! |---|---|---|
//! | 0 | `files`, `stage`, `error`, `lru`, `fault` | reading input files with a bound, shader stages, errors, a bounded map, fault injection |
//! | 1 | `context`, `memory` | the device: instance, queue, allocator, buffers, images |
//! | 2 | `reflect`, `shader`, `vertex`, `mesh`, `pipeline`, `descriptors` | shaders and pipelines |
//! | 3 | `commands`, `target` | recording and submitting commands, uploads, offscreen targets |
//! | 4 | `present`, `graph` | windows beside the render graph |
//! | 5 | `testing`, `prelude` | test helpers; what an application uses first |
//!
//! Within a rank the order of the table holds too (`shader` uses
//! `reflect`, never the other way).
//!
//! The render graph's folders are its phases, one way too:
//! `graph/declare/` (what the application says) ← `graph/compile/` (the
//! plan) ← `graph/run/` (the device). A file of one may name only its own
//! phase and those before it, by their real paths (`crate::graph::declare::…`),
//! never the graph's root re-exports.

/// The render graph's phase folders in their order: a file of one may use
/// those before it.
#[cfg(test)]
pub(crate) const GRAPH_PHASES: &[&str] = &["declare", "compile", "run"];

/// Every top-level module in its order: a module may use those before it.
#[cfg(test)]
pub(crate) const ORDER: &[&str] = &[
    "files",
    "stage",
    "error",
    "lru",
    "fault",
    "context",
    "memory",
    "reflect",
    "shader",
    "reload",
    "vertex",
    "mesh",
    "pipeline",
    "descriptors",
    "commands",
    "target",
    "present",
    "graph",
    "testing",
    "prelude",
];

#[cfg(test)]
mod tests {
    use std::path::{Path, PathBuf};

    use super::ORDER;

    fn files(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                files(&p, out);
            } else if p.extension().is_some_and(|e| e == "rs") {
                out.push(p);
            }
        }
    }

    /// The paths a file's `use` statements (`pub` or not, over several
    /// lines or one) bring in, one per name inside braces:
    /// `use super::{a, b::c}` gives `super::a` and `super::b`.
    fn uses(text: &str) -> Vec<String> {
        let mut out = Vec::new();
        let mut current: Option<String> = None;
        for line in text.lines() {
            let l = line.trim_start();
            if current.is_none() {
                let l = l
                    .strip_prefix("pub(crate) ")
                    .or_else(|| l.strip_prefix("pub "))
                    .unwrap_or(l);
                if let Some(rest) = l.strip_prefix("use ") {
                    current = Some(String::new());
                    current.as_mut().unwrap().push_str(rest);
                } else {
                    continue;
                }
            } else if let Some(c) = current.as_mut() {
                c.push_str(l);
            }
            if current.as_deref().is_some_and(|c| c.contains(';')) {
                let stmt = current.take().unwrap();
                let stmt = stmt.trim_end_matches(';').replace(' ', "");
                match stmt.split_once("::{") {
                    Some((root, inner)) => {
                        let inner = inner.trim_end_matches('}');
                        // Names at the top level of the braces.
                        let mut depth = 0;
                        let mut name = String::new();
                        for ch in inner.chars().chain(std::iter::once(',')) {
                            match ch {
                                '{' => depth += 1,
                                '}' => depth -= 1,
                                ',' if depth == 0 => {
                                    let first = name.split("::").next().unwrap_or("");
                                    if !first.is_empty() {
                                        out.push(format!("{root}::{first}"));
                                    }
                                    name.clear();
                                    continue;
                                }
                                _ => {}
                            }
                            if depth == 0 {
                                name.push(ch);
                            }
                        }
                    }
                    None => out.push(stmt),
                }
            }
        }
        out
    }

    #[test]
    fn the_graphs_phases_import_one_way() {
        use super::GRAPH_PHASES;
        let graph = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/graph");
        let mut wrong = Vec::new();
        let mut seen = 0;
        for (rank, phase) in GRAPH_PHASES.iter().enumerate() {
            let mut all = Vec::new();
            files(&graph.join(phase), &mut all);
            assert!(!all.is_empty(), "graph/{phase}/ has files");
            for file in &all {
                seen += 1;
                let text = std::fs::read_to_string(file).unwrap();
                for (n, line) in text.lines().enumerate() {
                    let code = line.split("//").next().unwrap_or("");
                    let mut rest = code;
                    while let Some(i) = rest.find("crate::graph::") {
                        let after = &rest[i + "crate::graph::".len()..];
                        let name: String = after
                            .chars()
                            .take_while(|c| c.is_alphanumeric() || *c == '_')
                            .collect();
                        match GRAPH_PHASES.iter().position(|p| *p == name) {
                            Some(r) if r <= rank => {}
                            Some(_) => wrong.push(format!(
                                "{}:{}: graph/{phase}/ uses the later phase {name}",
                                file.display(),
                                n + 1
                            )),
                            None => wrong.push(format!(
                                "{}:{}: graph/{phase}/ uses the graph's root (crate::graph::{name}); \
                                 name the phase folder's module",
                                file.display(),
                                n + 1
                            )),
                        }
                        rest = after;
                    }
                    // `super::super::` from a phase's own file reaches the root.
                    if file.parent() == Some(&graph.join(phase)) && code.contains("super::super::")
                    {
                        wrong.push(format!(
                            "{}:{}: reaches the graph's root",
                            file.display(),
                            n + 1
                        ));
                    }
                }
            }
        }
        assert!(seen > 30, "the graph's files were found ({seen})");
        assert!(
            wrong.is_empty(),
            "imports against the graph's phases:\n{}",
            wrong.join("\n")
        );
    }

    #[test]
    fn modules_use_only_lower_layers() {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut all = Vec::new();
        files(&src, &mut all);
        let rank = |m: &str| ORDER.iter().position(|o| *o == m);
        let mut wrong = Vec::new();
        for file in &all {
            let rel = file.strip_prefix(&src).unwrap();
            let top = rel
                .components()
                .next()
                .unwrap()
                .as_os_str()
                .to_string_lossy()
                .trim_end_matches(".rs")
                .to_string();
            let text = std::fs::read_to_string(file).unwrap();
            for u in uses(&text) {
                if let Some(rest) = u.strip_prefix("crate::") {
                    let target: String = rest
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    match (rank(&top), rank(&target)) {
                        _ if top == target => {}
                        (Some(a), Some(b)) if b < a => {}
                        (None, _) => {} // lib.rs, layers.rs
                        _ => wrong.push(format!("{}: use {u}", rel.display())),
                    }
                }
            }
        }
        assert!(
            wrong.is_empty(),
            "imports against the layers of layers.rs:\n{}",
            wrong.join("\n")
        );
        assert!(ORDER.len() >= 15, "the table lists every module");
    }
}
