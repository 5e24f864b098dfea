//! target/golden-report.html: every failed image comparison, with the
//! expected, actual and difference images side by side.

use std::fmt::Write as _;
use std::path::Path;

/// Rebuilds `report` from the failures recorded in `diff_dir` (each a
/// `NAME.txt` summary beside `NAME-expected.png`, `NAME-actual.png` and
/// `NAME-diff.png`). Written to a temporary file and renamed, so tests
/// failing at once in several processes never leave half a page.
pub fn write(diff_dir: &Path, report: &Path) -> std::io::Result<()> {
    let mut names: Vec<String> = std::fs::read_dir(diff_dir)?
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.strip_suffix(".txt").map(str::to_string)
        })
        .collect();
    names.sort();

    let rel = relative_dir(diff_dir, report);
    let mut html = String::from(
        "<!doctype html>\n<meta charset=\"utf-8\">\n<title>Lanterna: failed image comparisons</title>\n\
         <style>body{font-family:sans-serif;background:#222;color:#eee}\
         figure{display:inline-block;margin:4px}img{max-width:420px;image-rendering:pixelated;\
         border:1px solid #555}h2{margin-top:2em}code{color:#fc6}</style>\n\
         <h1>Failed image comparisons</h1>\n",
    );
    let _ = writeln!(
        html,
        "<p>{} failure(s), written by the golden harness.</p>",
        names.len()
    );
    for name in &names {
        let summary =
            std::fs::read_to_string(diff_dir.join(format!("{name}.txt"))).unwrap_or_default();
        let _ = writeln!(
            html,
            "<h2>{}</h2>\n<p><code>{}</code></p>",
            escape(name),
            escape(&summary)
        );
        for (label, suffix) in [
            ("expected", "expected"),
            ("actual", "actual"),
            ("difference", "diff"),
        ] {
            let file = format!("{name}-{suffix}.png");
            if diff_dir.join(&file).exists() {
                let _ = writeln!(
                    html,
                    "<figure><img src=\"{rel}{file}\" alt=\"{label}\"><figcaption>{label}</figcaption></figure>"
                );
            }
        }
    }
    if let Some(dir) = report.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = report.with_extension(format!("html.{}.tmp", std::process::id()));
    std::fs::write(&tmp, html)?;
    std::fs::rename(&tmp, report)
}

/// The path from the report's folder to `diff_dir`, ending in '/'.
fn relative_dir(diff_dir: &Path, report: &Path) -> String {
    match report.parent().and_then(|p| diff_dir.strip_prefix(p).ok()) {
        Some(rel) if !rel.as_os_str().is_empty() => format!("{}/", rel.display()),
        Some(_) => String::new(),
        None => format!("file://{}/", diff_dir.display()),
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
