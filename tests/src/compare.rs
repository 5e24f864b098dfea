//! Comparing two images under a tolerance, and drawing their difference.

use image::{Rgba, RgbaImage};

/// How far an image may be from what is expected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tolerance {
    /// Per channel (RGBA): at most `fraction` of the pixels may differ by
    /// more than `max_diff` in any channel (Filament uses 5/255 on 0.1 %).
    PerChannel {
        /// Largest per-channel difference that counts as equal, 0 to 255.
        max_diff: u8,
        /// Fraction of pixels (0 to 1) allowed over `max_diff`.
        fraction: f64,
    },
    /// NVIDIA FLIP, the perceptual metric wgpu's tests use: the mean error and
    /// the error at a percentile must both stay under their limits.
    Flip {
        /// Largest allowed mean FLIP error (0 to 1).
        mean: f32,
        /// Which percentile to check, 0 to 1 (e.g. 0.99).
        percentile: f32,
        /// Largest allowed FLIP error at that percentile.
        at_percentile: f32,
    },
}

impl Tolerance {
    /// Every channel of every pixel equal.
    pub const EXACT: Tolerance = Tolerance::PerChannel {
        max_diff: 0,
        fraction: 0.0,
    };

    /// Per channel within `max_diff`, on every pixel.
    pub const fn channel(max_diff: u8) -> Tolerance {
        Tolerance::PerChannel {
            max_diff,
            fraction: 0.0,
        }
    }
}

/// The result of comparing an actual image with an expected one.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// Whether the tolerance was met.
    pub passed: bool,
    /// The largest per-channel difference over the compared pixels.
    pub max_diff: u8,
    /// Pixels over the per-channel limit (for `PerChannel`) or with a
    /// non-zero difference (for `Flip`).
    pub over: u64,
    /// Pixels compared (pixels masked out by an expectation are not).
    pub compared: u64,
    /// FLIP mean and percentile value, for `Flip`.
    pub flip: Option<(f32, f32)>,
    /// A heat map of the difference: black where equal, bright where far.
    pub diff: RgbaImage,
    /// One line a person can read.
    pub summary: String,
}

/// Compares `actual` with `expected`, counting only pixels where `mask` is
/// true (all pixels when `None`). Both images must have the same size.
pub fn compare(
    expected: &RgbaImage,
    actual: &RgbaImage,
    mask: Option<&[bool]>,
    tolerance: Tolerance,
) -> Comparison {
    assert_eq!(
        expected.dimensions(),
        actual.dimensions(),
        "compare: sizes differ"
    );
    let lut = magma();
    let (w, h) = actual.dimensions();
    let mut diff = RgbaImage::new(w, h);
    let mut max_diff = 0u8;
    let mut over = 0u64;
    let mut compared = 0u64;
    let limit = match tolerance {
        Tolerance::PerChannel { max_diff, .. } => max_diff,
        Tolerance::Flip { .. } => 0,
    };
    for (i, ((e, a), d)) in expected
        .pixels()
        .zip(actual.pixels())
        .zip(diff.pixels_mut())
        .enumerate()
    {
        if mask.is_some_and(|m| !m[i]) {
            *d = Rgba([0, 40, 0, 255]); // masked out: dark green
            continue;
        }
        compared += 1;
        let px = (0..4).map(|c| e.0[c].abs_diff(a.0[c])).max().unwrap_or(0);
        max_diff = max_diff.max(px);
        if px > limit {
            over += 1;
        }
        // Small differences show: 1/255 is already a visible red.
        let heat = if px == 0 {
            0
        } else {
            (64 + px as u32 * 8).min(255)
        } as usize;
        *d = Rgba([lut[heat][0], lut[heat][1], lut[heat][2], 255]);
    }
    let fraction = if compared == 0 {
        0.0
    } else {
        over as f64 / compared as f64
    };
    match tolerance {
        Tolerance::PerChannel {
            max_diff: limit,
            fraction: allowed,
        } => {
            let passed = fraction <= allowed;
            Comparison {
                passed,
                max_diff,
                over,
                compared,
                flip: None,
                diff,
                summary: format!(
                    "{over} of {compared} pixels ({:.4} %) differ by more than {limit}/255 \
                     (allowed {:.4} %); largest difference {max_diff}/255",
                    fraction * 100.0,
                    allowed * 100.0
                ),
            }
        }
        Tolerance::Flip {
            mean,
            percentile,
            at_percentile,
        } => {
            let (m, p, flip_diff) = flip(expected, actual, percentile);
            let passed = m <= mean && p <= at_percentile;
            Comparison {
                passed,
                max_diff,
                over,
                compared,
                flip: Some((m, p)),
                diff: flip_diff,
                summary: format!(
                    "FLIP mean {m:.5} (allowed {mean}), {:.1}th percentile {p:.5} \
                     (allowed {at_percentile}); largest channel difference {max_diff}/255",
                    percentile * 100.0
                ),
            }
        }
    }
}

/// FLIP mean, FLIP value at `percentile`, and the FLIP error map in magma.
fn flip(expected: &RgbaImage, actual: &RgbaImage, percentile: f32) -> (f32, f32, RgbaImage) {
    let (w, h) = expected.dimensions();
    let rgb = |img: &RgbaImage| {
        let data: Vec<u8> = img
            .pixels()
            .flat_map(|p| [p.0[0], p.0[1], p.0[2]])
            .collect();
        nv_flip::FlipImageRgb8::with_data(w, h, &data)
    };
    let error = nv_flip::flip(
        rgb(expected),
        rgb(actual),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let mut pool = nv_flip::FlipPool::from_image(&error);
    let mean = pool.mean();
    let p = pool.get_percentile(percentile, true);
    let colored = error.apply_color_lut(&nv_flip::magma_lut()).to_vec();
    let diff = RgbaImage::from_fn(w, h, |x, y| {
        let i = ((y * w + x) * 3) as usize;
        Rgba([colored[i], colored[i + 1], colored[i + 2], 255])
    });
    (mean, p, diff)
}

/// The magma color map, 256 entries.
fn magma() -> Vec<[u8; 3]> {
    nv_flip::magma_lut()
        .to_vec()
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(w: u32, h: u32, c: [u8; 4]) -> RgbaImage {
        RgbaImage::from_pixel(w, h, Rgba(c))
    }

    #[test]
    fn identical_images_pass_exactly() {
        let a = solid(8, 8, [10, 20, 30, 255]);
        let c = compare(&a, &a, None, Tolerance::EXACT);
        assert!(c.passed, "{}", c.summary);
        assert_eq!((c.max_diff, c.over, c.compared), (0, 0, 64));
    }

    #[test]
    fn one_pixel_over_fails_unless_fraction_allows_it() {
        let a = solid(10, 10, [100, 100, 100, 255]);
        let mut b = a.clone();
        b.put_pixel(3, 4, Rgba([110, 100, 100, 255]));
        let strict = compare(&a, &b, None, Tolerance::channel(5));
        assert!(!strict.passed);
        assert_eq!((strict.max_diff, strict.over), (10, 1));
        assert_ne!(strict.diff.get_pixel(3, 4).0, strict.diff.get_pixel(0, 0).0);
        let loose = compare(
            &a,
            &b,
            None,
            Tolerance::PerChannel {
                max_diff: 5,
                fraction: 0.01,
            },
        );
        assert!(loose.passed, "{}", loose.summary);
        assert!(compare(&a, &b, None, Tolerance::channel(10)).passed);
    }

    #[test]
    fn masked_pixels_are_not_compared() {
        let a = solid(4, 1, [0, 0, 0, 255]);
        let b = RgbaImage::from_fn(4, 1, |x, _| Rgba([if x == 0 { 255 } else { 0 }, 0, 0, 255]));
        let mask = [false, true, true, true];
        let c = compare(&a, &b, Some(&mask), Tolerance::EXACT);
        assert!(c.passed, "{}", c.summary);
        assert_eq!(c.compared, 3);
    }

    #[test]
    fn flip_separates_near_from_far() {
        let a = RgbaImage::from_fn(64, 64, |x, y| {
            Rgba([(x * 4) as u8, (y * 4) as u8, 128, 255])
        });
        let mut near = a.clone();
        near.put_pixel(10, 10, Rgba([41, 40, 128, 255]));
        let far = solid(64, 64, [255, 255, 255, 255]);
        let tol = Tolerance::Flip {
            mean: 0.01,
            percentile: 0.99,
            at_percentile: 0.1,
        };
        let c = compare(&a, &near, None, tol);
        assert!(c.passed, "{}", c.summary);
        let c = compare(&a, &far, None, tol);
        assert!(!c.passed, "{}", c.summary);
        assert!(c.flip.unwrap().0 > 0.1);
    }
}
