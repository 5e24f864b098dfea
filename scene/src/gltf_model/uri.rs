//! A glTF URI's `%XX` escapes, decoded: what both the guard (which refuses
//! URIs that climb out of the model's folder) and the image limits (which
//! read each used image's header) need of a relative URI.

/// `uri` with its `%XX` escapes decoded, if that is valid UTF-8.
pub(super) fn percent_decode(uri: &str) -> Option<String> {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        match (
            b[i],
            b.get(i + 1).copied().and_then(hex),
            b.get(i + 2).copied().and_then(hex),
        ) {
            (b'%', Some(h), Some(l)) => {
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            (c, ..) => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    #[test]
    fn escapes_decode_and_bad_utf8_is_none() {
        assert_eq!(
            super::percent_decode("a%20b.png").as_deref(),
            Some("a b.png")
        );
        assert_eq!(super::percent_decode("100%").as_deref(), Some("100%"));
        assert_eq!(super::percent_decode("%ff"), None);
    }
}
