//! What scene-file checking reads off the text itself: the first number
//! that is not finite (its path and where it stands), and short lists of
//! names for messages.

/// The names a scene has, for an error: the first eight quoted, then how
/// many more (a scene of 100,000 materials made a 10 MB line).
pub(crate) fn some_names<'n>(names: impl Iterator<Item = &'n String>) -> String {
    let names: Vec<&String> = names.collect();
    let mut text: Vec<String> = names.iter().take(8).map(|n| format!("{n:?}")).collect();
    if names.len() > 8 {
        text.push(format!("and {} more", names.len() - 8));
    }
    if text.is_empty() {
        "none".to_string()
    } else {
        text.join(", ")
    }
}

/// The first number in `v` that is NaN or infinite, with its path
/// (`lights[0].color[1]`).
pub(crate) fn non_finite(v: &toml::Value, at: String) -> Option<(String, f64)> {
    match v {
        toml::Value::Float(f) if !f.is_finite() => Some((at, *f)),
        toml::Value::Array(items) => items
            .iter()
            .enumerate()
            .find_map(|(k, x)| non_finite(x, format!("{at}[{k}]"))),
        toml::Value::Table(t) => t.iter().find_map(|(k, x)| {
            let path = if at.is_empty() {
                k.clone()
            } else {
                format!("{at}.{k}")
            };
            non_finite(x, path)
        }),
        _ => None,
    }
}

/// Where the first `nan` or `inf` value stands in `text` (outside comments
/// and strings, roughly), for the error's line and column.
pub(crate) fn first_non_finite_token(text: &str) -> Option<usize> {
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let code = line.split('#').next().unwrap_or("");
        for token in ["nan", "inf"] {
            if let Some(i) = code.find(token) {
                let quoted = code[..i].matches('"').count() % 2 == 1;
                if !quoted {
                    return Some(offset + i);
                }
            }
        }
        offset += line.len();
    }
    None
}
