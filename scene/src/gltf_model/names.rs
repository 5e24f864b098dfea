//! Names in messages, cut to a length a person reads: a glTF file's
//! names, URIs and other strings are the file's, of any length (a 10 MB
//! material name once made a 10,000,085-character line).

/// The most characters of one name (or any other unbroken run) a message
/// shows.
pub const NAME_LIMIT: usize = 80;

/// `name` itself when it has at most [`NAME_LIMIT`] characters, else its
/// start and how long it was.
pub fn shortened(name: &str) -> String {
    let count = name.chars().count();
    if count <= NAME_LIMIT {
        return name.to_string();
    }
    let start: String = name.chars().take(NAME_LIMIT - 3).collect();
    format!("{start}... ({count} characters)")
}

/// The longest run of characters without whitespace a message keeps
/// whole: a JSON path such as
/// `materials[0].pbrMetallicRoughness.baseColorTexture.extensions.KHR_texture_transform.scale`
/// is not cut; a name past this is.
pub const RUN_LIMIT: usize = 2 * NAME_LIMIT;

/// `message` with every run of characters without whitespace longer than
/// [`RUN_LIMIT`] [`shortened`] (to [`NAME_LIMIT`]).
pub fn shorten_runs(message: &str) -> String {
    if message.len() <= RUN_LIMIT {
        return message.to_string();
    }
    let mut out = String::with_capacity(message.len().min(4096));
    let mut run = String::new();
    let cut = |run: &str| {
        if run.chars().count() > RUN_LIMIT {
            shortened(run)
        } else {
            run.to_string()
        }
    };
    for c in message.chars() {
        if c.is_whitespace() {
            out.push_str(&cut(&run));
            run.clear();
            out.push(c);
        } else {
            run.push(c);
        }
    }
    out.push_str(&cut(&run));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_names_are_cut_and_short_ones_kept() {
        assert_eq!(shortened("box"), "box");
        let long = "m".repeat(10_000_000);
        let cut = shorten_runs(&format!("materials[0] ('{long}') is broken"));
        assert!(cut.len() < 200, "{}", cut.len());
        assert!(
            cut.starts_with("materials[0] ('mmm")
                && cut.ends_with("(10000004 characters) is broken"),
            "{cut}"
        );
    }
}
