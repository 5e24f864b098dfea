//! The scene checker's core: an error at a span of the file (as
//! file:line:column), a value checked against a range, a field a kind
//! needs.

use std::path::Path;

use toml::Spanned;

use crate::SceneError;

/// 1-based line and column of byte `offset` in `text`.
pub(crate) fn position(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

/// Checks one scene file's values, each error placed in the file.
pub(crate) struct Checker<'a> {
    pub(crate) file: &'a Path,
    pub(crate) text: &'a str,
}

impl Checker<'_> {
    /// An error at `span` of the file (0..0: the file as a whole).
    pub(crate) fn error_at(&self, span: std::ops::Range<usize>, message: String) -> SceneError {
        let (line, column) = if span.is_empty() && span.start == 0 {
            (0, 0)
        } else {
            position(self.text, span.start)
        };
        SceneError {
            file: self.file.to_path_buf(),
            line,
            column,
            message,
        }
    }

    /// `v` when it lies in `lo..=hi` (NaN does not), else an error naming
    /// `what`.
    pub(crate) fn range<T: PartialOrd + Copy + std::fmt::Display>(
        &self,
        v: &Spanned<T>,
        lo: T,
        hi: T,
        what: &str,
    ) -> Result<T, SceneError> {
        let x = *v.get_ref();
        // Written so that NaN, which compares neither way, fails too.
        use std::cmp::Ordering::{Greater, Less};
        let below = matches!(x.partial_cmp(&lo), Some(Less) | None);
        let above = matches!(x.partial_cmp(&hi), Some(Greater) | None);
        if below || above {
            return Err(self.error_at(v.span(), format!("{what} is {x}, expected {lo} to {hi}")));
        }
        Ok(x)
    }

    /// `v` when every component lies in `lo..=hi` (NaN does not), else an
    /// error at `span` naming `what`.
    pub(crate) fn vec_range(
        &self,
        v: [f32; 3],
        span: std::ops::Range<usize>,
        (lo, hi): (f32, f32),
        what: &str,
    ) -> Result<lanterna::glam::Vec3, SceneError> {
        if v.iter().all(|x| (lo..=hi).contains(x)) {
            return Ok(lanterna::glam::Vec3::from(v));
        }
        Err(self.error_at(
            span,
            format!("{what} is {v:?}, expected each component {lo} to {hi}"),
        ))
    }

    /// `v` as a unit direction, when it is finite and not zero (or too
    /// small to point anywhere), else an error at `span` naming `what`.
    pub(crate) fn direction(
        &self,
        v: [f32; 3],
        span: std::ops::Range<usize>,
        what: &str,
    ) -> Result<lanterna::glam::Vec3, SceneError> {
        let d = lanterna::glam::Vec3::from(v);
        let length = d.length();
        if d.is_finite() && length.is_finite() && length > 1e-6 {
            return Ok(d / length);
        }
        Err(self.error_at(
            span,
            format!("{what} is {v:?}, which points nowhere: give a non-zero, finite direction"),
        ))
    }

    /// `v`, which the kind named at `at` needs as `field`.
    pub(crate) fn need<T: Copy>(
        &self,
        v: Option<T>,
        at: &Spanned<String>,
        field: &str,
    ) -> Result<T, SceneError> {
        v.ok_or_else(|| {
            self.error_at(
                at.span(),
                format!("'{}' needs the field '{field}'", at.get_ref()),
            )
        })
    }
}
