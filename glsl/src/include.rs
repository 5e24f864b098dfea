//! `#include` for naga's GLSL front end, which has none: each
//! `#include "file"` line is replaced by that file (looked for beside the
//! including file, then along the search path; `#include <file>` along the
//! search path only), recursively, each file at most once per shader
//! (include guards are not needed, and a cycle ends). A line map takes a
//! position in the expanded text back to the file and line it came from, so
//! errors name the included file.

use std::path::{Path, PathBuf};

/// How deep includes may nest before it is called a mistake.
const MAX_DEPTH: usize = 32;

/// GLSL with its includes expanded, and where each line came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Expanded {
    /// The expanded text.
    pub text: String,
    /// For each line of `text`: the file (as named to the compiler, or its
    /// path) and its 1-based line there.
    pub lines: Vec<(String, u32)>,
    /// Every file read, for build scripts' `rerun-if-changed`.
    pub files: Vec<PathBuf>,
}

impl Expanded {
    /// The file and line that line `line` (1-based) of the expanded text
    /// came from.
    pub fn origin(&self, line: u32) -> Option<(&str, u32)> {
        self.lines
            .get((line as usize).checked_sub(1)?)
            .map(|(f, l)| (f.as_str(), *l))
    }
}

/// Why an `#include` could not be expanded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IncludeError {
    /// The file whose `#include` failed.
    pub file: String,
    /// Its 1-based line.
    pub line: u32,
    /// What went wrong (not found along which paths, unreadable, too deep).
    pub message: String,
}

/// Expands the includes of `source` (named `name`; `dir` is where it lives,
/// for includes relative to it) against `search_path`.
pub fn expand(
    source: &str,
    name: &str,
    dir: Option<&Path>,
    search_path: &[PathBuf],
) -> Result<Expanded, IncludeError> {
    let mut out = Expanded {
        text: String::with_capacity(source.len()),
        lines: Vec::new(),
        files: Vec::new(),
    };
    expand_into(source, name, dir, search_path, &mut out, 0)?;
    Ok(out)
}

/// The file an include names, and whether it was quoted (`"file"`) or
/// bracketed (`<file>`); `None` if the line is no include.
fn include_target(line: &str) -> Option<Result<(&str, bool), ()>> {
    let rest = line.trim_start().strip_prefix('#')?.trim_start();
    let rest = rest.strip_prefix("include")?.trim();
    if let Some(q) = rest.strip_prefix('"') {
        return Some(q.strip_suffix('"').map(|f| (f, true)).ok_or(()));
    }
    if let Some(b) = rest.strip_prefix('<') {
        return Some(b.strip_suffix('>').map(|f| (f, false)).ok_or(()));
    }
    Some(Err(()))
}

fn expand_into(
    source: &str,
    name: &str,
    dir: Option<&Path>,
    search_path: &[PathBuf],
    out: &mut Expanded,
    depth: usize,
) -> Result<(), IncludeError> {
    for (i, line) in source.lines().enumerate() {
        let at = |message: String| IncludeError {
            file: name.to_string(),
            line: i as u32 + 1,
            message,
        };
        let Some(target) = include_target(line) else {
            out.text.push_str(line);
            out.text.push('\n');
            out.lines.push((name.to_string(), i as u32 + 1));
            continue;
        };
        let (file, quoted) = target.map_err(|_| {
            at(format!(
                "malformed include `{}`: write #include \"file\" or #include <file>",
                line.trim()
            ))
        })?;
        if depth >= MAX_DEPTH {
            return Err(at(format!(
                "includes nest more than {MAX_DEPTH} deep at \"{file}\""
            )));
        }
        let mut candidates: Vec<PathBuf> = Vec::new();
        if quoted {
            candidates.push(dir.map_or_else(|| PathBuf::from(file), |d| d.join(file)));
        }
        candidates.extend(search_path.iter().map(|d| d.join(file)));
        let Some(path) = candidates.iter().find(|p| p.is_file()) else {
            let looked: Vec<String> = candidates.iter().map(|p| p.display().to_string()).collect();
            return Err(at(format!(
                "cannot find the included file \"{file}\" (looked at {}); add its directory \
                 to the include path",
                if looked.is_empty() {
                    "nothing: the include path is empty".to_string()
                } else {
                    looked.join(", ")
                }
            )));
        };
        // Once per shader: a second include of a file (or a cycle) adds
        // nothing, as `#pragma once` would.
        let canonical = path.canonicalize().unwrap_or_else(|_| path.clone());
        if out.files.contains(&canonical) {
            // Keep the line count: the include line becomes empty.
            out.text.push('\n');
            out.lines.push((name.to_string(), i as u32 + 1));
            continue;
        }
        let text = read_source(path)
            .map_err(|e| at(format!("cannot read \"{}\": {e}", path.display())))?;
        out.files.push(canonical);
        let shown = path.display().to_string();
        expand_into(&text, &shown, path.parent(), search_path, out, depth + 1)?;
    }
    Ok(())
}

/// The most bytes a GLSL file (or an included one) may hold: 16 MiB.
pub const SOURCE_FILE_LIMIT: u64 = 16 << 20;

/// Reads a GLSL file as hostile input: a regular file (a FIFO, a device
/// or a directory is refused at once, never read) of at most
/// [`SOURCE_FILE_LIMIT`] bytes, in UTF-8. The error says why.
pub fn read_source(path: &Path) -> Result<String, String> {
    use std::io::Read;
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if !meta.is_file() {
        return Err("it is not a regular file (a FIFO, a device or a directory)".into());
    }
    if meta.len() > SOURCE_FILE_LIMIT {
        return Err(format!(
            "it holds {} bytes, more than the {SOURCE_FILE_LIMIT} a GLSL file may",
            meta.len()
        ));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(SOURCE_FILE_LIMIT + 1).read_to_end(&mut bytes))
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > SOURCE_FILE_LIMIT {
        return Err(format!("it grew past {SOURCE_FILE_LIMIT} bytes while read"));
    }
    String::from_utf8(bytes).map_err(|_| "it is not UTF-8 text".to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A folder of the test's own: tests run in parallel, and one writing
    /// the files while another reads them read them torn.
    fn dir(test: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!(
            "lanterna-glsl-include-{}-{test}",
            std::process::id()
        ));
        std::fs::create_dir_all(d.join("lib")).unwrap();
        std::fs::write(d.join("lib/a.glsl"), "// a1\n#include \"b.glsl\"\n// a3\n").unwrap();
        std::fs::write(d.join("lib/b.glsl"), "// b1\n#include \"a.glsl\"\n").unwrap();
        d
    }

    #[test]
    fn nested_once_each_with_a_line_map() {
        let d = dir("nested");
        let e = expand(
            "// m1\n#include <a.glsl>\n#include <b.glsl>\n// m4\n",
            "main.frag",
            None,
            &[d.join("lib")],
        )
        .unwrap();
        let lines: Vec<&str> = e.text.lines().collect();
        assert_eq!(lines, ["// m1", "// a1", "// b1", "", "// a3", "", "// m4"]);
        assert_eq!(e.origin(1), Some(("main.frag", 1)));
        let a = d.join("lib/a.glsl").display().to_string();
        let b = d.join("lib/b.glsl").display().to_string();
        assert_eq!(e.origin(2), Some((a.as_str(), 1)));
        assert_eq!(e.origin(3), Some((b.as_str(), 1)));
        assert_eq!(e.origin(5), Some((a.as_str(), 3)));
        assert_eq!(e.origin(7), Some(("main.frag", 4)));
        assert_eq!(e.files.len(), 2);
    }

    #[test]
    fn a_missing_include_names_the_line_and_where_it_looked() {
        let d = dir("missing");
        let err = expand("\n#include \"nope.glsl\"\n", "m.frag", Some(&d), &[]).unwrap_err();
        assert_eq!((err.file.as_str(), err.line), ("m.frag", 2));
        assert!(err.message.contains("nope.glsl"), "{}", err.message);
        let err = expand("#include nope\n", "m.frag", None, &[]).unwrap_err();
        assert!(err.message.contains("malformed"), "{}", err.message);
    }
}
