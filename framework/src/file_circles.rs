//! A test that no two files import each other, directly or round a longer
//! circle, in any crate of the workspace: every `crate::`, `super::` and
//! `self::` path a file names (in `use` statements and inline) is resolved
//! to the file that defines the item, following `pub use` re-exports, and
//! the files' graph must have no cycle (a file's test module, kept last,
//! is left out). A module's `pub use` of its own
//! submodules' items is their facade, not an import. Where two files need
//! each other, what both need belongs below both.

#[cfg(test)]
mod tests {
    use std::collections::{BTreeMap, BTreeSet};
    use std::path::{Path, PathBuf};

    /// A crate's modules: module path → file, and each file's module path.
    struct Tree {
        files: BTreeMap<Vec<String>, PathBuf>,
    }

    fn collect(dir: &Path, prefix: &[String], tree: &mut Tree) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            if p.is_dir() {
                if prefix.is_empty() && name == "bin" {
                    continue; // each a crate of its own, with no modules here
                }
                let mut m = prefix.to_vec();
                m.push(name);
                collect(&p, &m, tree);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let m = match name.as_str() {
                    "mod" => prefix.to_vec(),
                    "lib" | "main" if prefix.is_empty() => Vec::new(),
                    _ => {
                        let mut m = prefix.to_vec();
                        m.push(name);
                        m
                    }
                };
                tree.files.entry(m).or_insert(p);
            }
        }
    }

    /// The file up to its `#[cfg(test)] mod tests` (kept last, by the
    /// crates' convention): inside an inline module `super` means the file
    /// itself, and tests may use what they like.
    fn without_test_module(text: &str) -> String {
        let lines: Vec<&str> = text.lines().collect();
        let cut = (0..lines.len()).find(|&i| {
            lines[i].trim() == "#[cfg(test)]"
                && lines
                    .get(i + 1)
                    .is_some_and(|l| l.trim_start().starts_with("mod "))
        });
        lines[..cut.unwrap_or(lines.len())].join("\n")
    }

    /// The code of a file without comments, string and character literals
    /// (line breaks kept).
    fn code(text: &str) -> String {
        let c: Vec<char> = text.chars().collect();
        let mut out = String::with_capacity(text.len());
        let mut i = 0;
        while i < c.len() {
            let at = |k: usize| c.get(i + k).copied();
            match c[i] {
                '/' if at(1) == Some('/') => {
                    while i < c.len() && c[i] != '\n' {
                        i += 1;
                    }
                }
                '/' if at(1) == Some('*') => {
                    i += 2;
                    while i < c.len() && !(c[i] == '*' && c.get(i + 1) == Some(&'/')) {
                        i += 1;
                    }
                    i += 2;
                }
                'r' if (at(1) == Some('"') || at(1) == Some('#'))
                    && (i == 0 || !ident(c[i - 1])) =>
                {
                    // A raw string: r"..." or r#"..."#.
                    let mut hashes = 0;
                    let mut j = i + 1;
                    while c.get(j) == Some(&'#') {
                        hashes += 1;
                        j += 1;
                    }
                    if c.get(j) != Some(&'"') {
                        out.push(c[i]);
                        i += 1;
                        continue;
                    }
                    j += 1;
                    loop {
                        if j >= c.len() {
                            break;
                        }
                        if c[j] == '"' && (0..hashes).all(|h| c.get(j + 1 + h) == Some(&'#')) {
                            j += 1 + hashes;
                            break;
                        }
                        j += 1;
                    }
                    out.push_str("\"\"");
                    i = j;
                }
                '"' => {
                    i += 1;
                    while i < c.len() && c[i] != '"' {
                        if c[i] == '\\' {
                            i += 1;
                        } else if c[i] == '\n' {
                            out.push('\n');
                        }
                        i += 1;
                    }
                    i += 1;
                    out.push_str("\"\"");
                }
                '\'' if at(2) == Some('\'') => i += 3,
                '\'' if at(1) == Some('\\') && at(3) == Some('\'') => i += 4,
                ch => {
                    out.push(ch);
                    i += 1;
                }
            }
        }
        out
    }

    /// Every path the code names from `crate`, `super` or `self`, with
    /// `use` braces expanded (`use super::{a, b::{c, d}}` gives
    /// `super::a`, `super::b::c`, `super::b::d`). The second value says
    /// whether it came from a `pub use` (a re-export).
    fn paths(code: &str) -> Vec<(Vec<String>, bool)> {
        let mut out = Vec::new();
        // use statements, across lines.
        let flat = code.replace('\n', " ");
        let mut rest = flat.as_str();
        while let Some(i) = find_use(rest) {
            let before = &rest[..i];
            let public = before.trim_end().ends_with("pub") || before.trim_end().ends_with(')');
            let after = &rest[i + 4..];
            let Some(end) = after.find(';') else { break };
            let tree = after[..end].replace(" as ", "@").replace(' ', "");
            expand(&tree, &mut Vec::new(), public, &mut out);
            rest = &after[end..];
        }
        // Inline paths.
        let bytes: Vec<char> = code.chars().collect();
        let mut i = 0;
        while i < bytes.len() {
            let starts = ["crate::", "super::", "self::"]
                .iter()
                .find(|p| code_at(&bytes, i, p) && (i == 0 || !ident(bytes[i - 1])));
            if let Some(p) = starts {
                let mut j = i;
                while j < bytes.len() && (ident(bytes[j]) || bytes[j] == ':') {
                    j += 1;
                }
                let text: String = bytes[i..j].iter().collect();
                let segs: Vec<String> = text
                    .split("::")
                    .filter(|s| !s.is_empty())
                    .map(str::to_string)
                    .collect();
                if segs.len() > 1 {
                    out.push((segs, false));
                }
                i = j.max(i + p.len());
            } else {
                i += 1;
            }
        }
        out
    }

    fn ident(c: char) -> bool {
        c.is_alphanumeric() || c == '_'
    }

    fn code_at(s: &[char], i: usize, p: &str) -> bool {
        p.chars().enumerate().all(|(k, c)| s.get(i + k) == Some(&c))
    }

    /// The index of the next `use ` keyword (at a word start).
    fn find_use(s: &str) -> Option<usize> {
        let mut from = 0;
        while let Some(k) = s[from..].find("use ") {
            let at = from + k;
            let ok = at == 0 || !ident(s[..at].chars().next_back().unwrap());
            if ok {
                return Some(at);
            }
            from = at + 4;
        }
        None
    }

    /// Expands one `use` tree (spaces removed) under `prefix`.
    fn expand(
        tree: &str,
        prefix: &mut Vec<String>,
        public: bool,
        out: &mut Vec<(Vec<String>, bool)>,
    ) {
        if let Some(open) = tree.find('{') {
            let head = &tree[..open];
            let close = tree.rfind('}').filter(|&c| c > open).unwrap_or(tree.len());
            let inner = &tree[open + 1..close];
            let base = prefix.len();
            prefix.extend(
                head.split("::")
                    .filter(|s| !s.is_empty())
                    .map(str::to_string),
            );
            let mut depth = 0;
            let mut part = String::new();
            for c in inner.chars().chain(std::iter::once(',')) {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        if !part.is_empty() {
                            expand(&part, prefix, public, out);
                        }
                        part.clear();
                        continue;
                    }
                    _ => {}
                }
                part.push(c);
            }
            prefix.truncate(base);
        } else {
            // `a::B as C`: the path is a::B (a re-export under C counts as B's).
            let tree = tree.split('@').next().unwrap_or(tree);
            let mut segs = prefix.clone();
            segs.extend(
                tree.split("::")
                    .filter(|s| !s.is_empty())
                    .map(str::to_string),
            );
            if segs
                .first()
                .is_some_and(|s| s == "crate" || s == "super" || s == "self")
            {
                out.push((segs, public));
            } else if segs.len() > 1 && !segs[0].is_empty() && segs[0] != "std" {
                // `use child::X` in a mod.rs names a child module.
                let mut s = vec!["self".to_string()];
                s.extend(segs);
                out.push((s, public));
            }
        }
    }

    /// The module a path starts from, for a file of module `m`.
    fn start(m: &[String], segs: &[String]) -> Option<(Vec<String>, usize)> {
        let mut module = m.to_vec();
        let mut i = 0;
        match segs.first().map(String::as_str) {
            Some("crate") => {
                module.clear();
                i = 1;
            }
            Some("self") => i = 1,
            _ => {}
        }
        while segs.get(i).map(String::as_str) == Some("super") {
            module.pop()?;
            i += 1;
        }
        Some((module, i))
    }

    /// The file that defines what `segs` names, from module `m`.
    fn resolve(
        tree: &Tree,
        exports: &BTreeMap<Vec<String>, BTreeMap<String, Vec<String>>>,
        m: &[String],
        segs: &[String],
        depth: usize,
    ) -> Option<Vec<String>> {
        let (mut module, mut i) = start(m, segs)?;
        while i < segs.len() {
            let mut next = module.clone();
            next.push(segs[i].clone());
            if tree.files.contains_key(&next) {
                module = next;
                i += 1;
                continue;
            }
            // A name re-exported by this module's file: follow it.
            if depth < 16 {
                if let Some(target) = exports.get(&module).and_then(|e| e.get(&segs[i])) {
                    let mut rest = target.clone();
                    rest.extend(segs[i + 1..].iter().cloned());
                    return resolve(tree, exports, &module, &rest, depth + 1);
                }
            }
            break;
        }
        Some(module)
    }

    fn crate_dirs() -> Vec<PathBuf> {
        let framework = Path::new(env!("CARGO_MANIFEST_DIR"));
        let root = framework.parent().unwrap();
        let Ok(manifest) = std::fs::read_to_string(root.join("Cargo.toml")) else {
            return vec![framework.join("src")];
        };
        if !manifest.contains("[workspace]") {
            return vec![framework.join("src")];
        }
        let mut dirs = Vec::new();
        let members = manifest
            .split("members")
            .nth(1)
            .and_then(|s| s.split(']').next())
            .unwrap_or("");
        for m in members.split(',') {
            let m = m
                .trim()
                .trim_matches(|c| c == '"' || c == '[' || c == '=' || c == ' ');
            let m = m.trim().trim_matches('"');
            if !m.is_empty() && root.join(m).join("src").is_dir() {
                dirs.push(root.join(m).join("src"));
            }
        }
        dirs
    }

    /// Every file-level import edge of the crate under `src`.
    fn edges(src: &Path) -> BTreeMap<PathBuf, BTreeSet<PathBuf>> {
        let mut tree = Tree {
            files: BTreeMap::new(),
        };
        collect(src, &[], &mut tree);
        let mut parsed = BTreeMap::new();
        let mut exports: BTreeMap<Vec<String>, BTreeMap<String, Vec<String>>> = BTreeMap::new();
        for (m, file) in &tree.files {
            let text = code(&without_test_module(
                &std::fs::read_to_string(file).unwrap(),
            ));
            let ps = paths(&text);
            for (segs, public) in &ps {
                if *public {
                    if let Some(last) = segs.last() {
                        if last != "*" && last != "self" {
                            exports
                                .entry(m.clone())
                                .or_default()
                                .insert(last.clone(), segs.clone());
                        }
                    }
                }
            }
            parsed.insert(m.clone(), ps);
        }
        let mut out: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
        for (m, ps) in &parsed {
            let file = &tree.files[m];
            for (segs, public) in ps {
                let Some(target) = resolve(&tree, &exports, m, segs, 0) else {
                    continue;
                };
                // A module re-exporting its own submodules' items is their
                // facade, not their user (the re-export is followed above,
                // from whoever names the item through it).
                if *public && target.len() > m.len() && target.starts_with(m) {
                    continue;
                }
                if let Some(tf) = tree.files.get(&target) {
                    if tf != file {
                        out.entry(file.clone()).or_default().insert(tf.clone());
                    }
                }
            }
        }
        out
    }

    fn circle(edges: &BTreeMap<PathBuf, BTreeSet<PathBuf>>) -> Option<Vec<PathBuf>> {
        fn visit(
            n: &PathBuf,
            edges: &BTreeMap<PathBuf, BTreeSet<PathBuf>>,
            path: &mut Vec<PathBuf>,
            done: &mut BTreeSet<PathBuf>,
        ) -> Option<Vec<PathBuf>> {
            if let Some(i) = path.iter().position(|p| p == n) {
                let mut c = path[i..].to_vec();
                c.push(n.clone());
                return Some(c);
            }
            if !done.insert(n.clone()) {
                return None;
            }
            path.push(n.clone());
            for m in edges.get(n).into_iter().flatten() {
                if let Some(c) = visit(m, edges, path, done) {
                    return Some(c);
                }
            }
            path.pop();
            None
        }
        let mut done = BTreeSet::new();
        edges
            .keys()
            .find_map(|n| visit(n, edges, &mut Vec::new(), &mut done))
    }

    /// Every set of two or more files that reach each other (a strongly
    /// connected component), each sorted, paths relative to `root`.
    fn knots(edges: &BTreeMap<PathBuf, BTreeSet<PathBuf>>, root: &Path) -> Vec<Vec<String>> {
        let reach = |from: &PathBuf| {
            let mut seen = BTreeSet::new();
            let mut stack = vec![from.clone()];
            while let Some(n) = stack.pop() {
                for m in edges.get(&n).into_iter().flatten() {
                    if seen.insert(m.clone()) {
                        stack.push(m.clone());
                    }
                }
            }
            seen
        };
        let reached: BTreeMap<&PathBuf, BTreeSet<PathBuf>> =
            edges.keys().map(|n| (n, reach(n))).collect();
        let mut out: Vec<Vec<String>> = Vec::new();
        for (n, r) in &reached {
            if !r.contains(*n) {
                continue;
            }
            let mut knot: Vec<String> = r
                .iter()
                .filter(|m| reached.get(m).is_some_and(|back| back.contains(*n)))
                .map(|m| m.strip_prefix(root).unwrap_or(m).display().to_string())
                .collect();
            knot.sort();
            if knot.len() > 1 && !out.contains(&knot) {
                out.push(knot);
            }
        }
        out
    }

    #[test]
    fn no_files_import_each_other_in_any_crate() {
        let dirs = crate_dirs();
        assert!(
            dirs.len() > 5,
            "the workspace's crates were found: {dirs:?}"
        );
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
        let found: Vec<String> = dirs
            .iter()
            .flat_map(|src| knots(&edges(src), root))
            .map(|k| k.join(" ↔ "))
            .collect();
        assert!(
            found.is_empty(),
            "files that import each other (move what both need below both):\n{}",
            found.join("\n")
        );
    }

    #[test]
    fn the_resolver_sees_circles_through_re_exports_and_inline_paths() {
        let dir = std::env::temp_dir().join(format!("lanterna-circles-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("g")).unwrap();
        std::fs::write(dir.join("lib.rs"), "mod g;\npub use g::Thing;\n").unwrap();
        std::fs::write(dir.join("g/mod.rs"), "mod a;\nmod b;\npub use a::Thing;\n").unwrap();
        // a names b inline; b reaches a through the root's re-export.
        std::fs::write(
            dir.join("g/a.rs"),
            "pub struct Thing;\nfn f() { super::b::g(); }\n",
        )
        .unwrap();
        std::fs::write(
            dir.join("g/b.rs"),
            "use crate::Thing; // a comment naming super::a\npub fn g() {}\n",
        )
        .unwrap();
        let e = edges(&dir);
        let c = circle(&e).expect("a ↔ b is a circle");
        assert!(
            c.iter().any(|p| p.ends_with("g/a.rs")) && c.iter().any(|p| p.ends_with("g/b.rs")),
            "{c:?}"
        );
        // Broken: b defines its own Thing; no circle is left.
        std::fs::write(dir.join("g/b.rs"), "pub fn g() {}\n").unwrap();
        assert_eq!(circle(&edges(&dir)), None);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
