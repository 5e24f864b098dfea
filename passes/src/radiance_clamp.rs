//! Environment texels clamped to the range the filtering sums stay finite
//! in, counted and reported once a file.

use std::path::Path;

use glam::Vec3;

/// The largest radiance an environment texel keeps (half-float's
/// largest): brighter texels (an .hdr holds up to about 1.7e38) are
/// clamped to it, so sums and products in the filtering stay finite;
/// negative ones become 0.
pub const MAX_RADIANCE: f32 = 65504.0;

/// `texels` clamped to [0, [`MAX_RADIANCE`]], and one warning (naming
/// `path` and how many) when any was out of that range: a panorama of
/// 1.7e38 texels draws white, and says why.
pub(crate) fn clamped(texels: impl Iterator<Item = Vec3>, path: &Path) -> Vec<Vec3> {
    let (mut bright, mut negative) = (0usize, 0usize);
    let out: Vec<Vec3> = texels
        .map(|t| {
            bright += usize::from(t.max_element() > MAX_RADIANCE);
            negative += usize::from(t.min_element() < 0.0);
            t.clamp(Vec3::ZERO, Vec3::splat(MAX_RADIANCE))
        })
        .collect();
    if bright + negative > 0 {
        log::warn!(
            "{}: {bright} texels brighter than {MAX_RADIANCE} were clamped to it and {negative} \
             negative ones to 0",
            path.display()
        );
        CLAMPED.with(|c| c.set(c.get() + bright + negative));
    }
    out
}

thread_local! {
    /// Texels [`Environment::decode`] clamped on this thread (for tests).
    static CLAMPED: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// How many texels the environments decoded on this thread had clamped
/// (what the warning reports), for tests.
pub fn clamped_texels() -> usize {
    CLAMPED.with(|c| c.get())
}
