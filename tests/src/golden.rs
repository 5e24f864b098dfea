//! Golden images: stored PNGs under tests/goldens/, compared with a
//! tolerance; on failure the actual image and a heat map of the difference
//! are written under target/golden-diffs/ and the HTML report is rebuilt.

use std::path::{Path, PathBuf};

use image::RgbaImage;

use crate::compare::{compare, Tolerance};
use crate::report;

/// Why a golden comparison failed.
#[derive(Debug, thiserror::Error)]
pub enum GoldenFailure {
    /// No golden image exists yet; none is created without being asked.
    #[error(
        "no golden image {golden}: look at {actual}, and if it is right, accept it \
         with LANTERNA_UPDATE_GOLDENS=1"
    )]
    Missing {
        /// Where the golden should be.
        golden: PathBuf,
        /// The actual image, written for inspection.
        actual: PathBuf,
    },
    /// The images have different sizes.
    #[error("'{name}': golden is {golden:?}, actual image is {actual:?} (written to {path})")]
    SizeMismatch {
        /// Test image name.
        name: String,
        /// Golden width and height.
        golden: (u32, u32),
        /// Actual width and height.
        actual: (u32, u32),
        /// The actual image.
        path: PathBuf,
    },
    /// The images differ by more than the tolerance.
    #[error(
        "'{name}' differs from its expectation: {summary}\n  actual: {actual}\n  diff:   {diff}"
    )]
    Mismatch {
        /// Test image name.
        name: String,
        /// What was measured.
        summary: String,
        /// The actual image.
        actual: PathBuf,
        /// The heat map of the difference.
        diff: PathBuf,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        #[source]
        source: image::ImageError,
    },
    /// The name cannot be a file name.
    #[error("golden name '{0}' must be letters, digits, '-' and '_' only")]
    BadName(String),
}

/// Where goldens live and where failures go.
#[derive(Debug, Clone)]
pub struct Goldens {
    /// Folder of the golden PNGs.
    pub dir: PathBuf,
    /// Folder for `NAME-actual.png`, `NAME-diff.png` and `NAME-expected.png`.
    pub diff_dir: PathBuf,
    /// The HTML report rebuilt after every failure.
    pub report: PathBuf,
    /// Rewrite goldens instead of comparing (`LANTERNA_UPDATE_GOLDENS=1`).
    pub update: bool,
}

impl Goldens {
    /// The workspace's: tests/goldens/, target/golden-diffs/ and
    /// target/golden-report.html (`CARGO_TARGET_DIR` is honored).
    pub fn workspace() -> Self {
        let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
        let target = std::env::var_os("CARGO_TARGET_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| manifest.parent().unwrap_or(manifest).join("target"));
        Goldens {
            dir: manifest.join("goldens"),
            diff_dir: target.join("golden-diffs"),
            report: target.join("golden-report.html"),
            update: std::env::var("LANTERNA_UPDATE_GOLDENS").as_deref() == Ok("1"),
        }
    }

    /// Compares `image` with the golden `NAME.png`.
    pub fn check(
        &self,
        name: &str,
        image: &RgbaImage,
        tolerance: Tolerance,
    ) -> Result<(), GoldenFailure> {
        check_name(name)?;
        let golden_path = self.dir.join(format!("{name}.png"));
        if self.update {
            return self.update_golden(name, &golden_path, image, tolerance);
        }
        if !golden_path.exists() {
            let actual = self.diff_dir.join(format!("{name}-actual.png"));
            save(image, &actual)?;
            self.note(name, &format!("no golden image {}", golden_path.display()));
            return Err(GoldenFailure::Missing {
                golden: golden_path,
                actual,
            });
        }
        let golden = image::open(&golden_path)
            .map_err(|source| GoldenFailure::Io {
                path: golden_path.clone(),
                source,
            })?
            .into_rgba8();
        if golden.dimensions() != image.dimensions() {
            let path = self.diff_dir.join(format!("{name}-actual.png"));
            save(image, &path)?;
            self.note(name, "sizes differ");
            return Err(GoldenFailure::SizeMismatch {
                name: name.to_string(),
                golden: golden.dimensions(),
                actual: image.dimensions(),
                path,
            });
        }
        self.compare_and_record(name, &golden, image, None, tolerance)
    }

    /// `LANTERNA_UPDATE_GOLDENS=1`: rewrites the golden only where the
    /// image no longer passes against it (a new driver re-blesses only the
    /// pictures it changed), keeping the old one beside the diff images as
    /// `NAME-old.png` to look at side by side.
    fn update_golden(
        &self,
        name: &str,
        golden_path: &Path,
        image: &RgbaImage,
        tolerance: Tolerance,
    ) -> Result<(), GoldenFailure> {
        let old = image::open(golden_path).ok().map(|i| i.into_rgba8());
        let why = match &old {
            None => "new".to_string(),
            Some(old) if old.dimensions() != image.dimensions() => "its size changed".to_string(),
            Some(old) => {
                let result = compare(old, image, None, tolerance);
                if result.passed {
                    return Ok(());
                }
                result.summary
            }
        };
        if let Some(old) = &old {
            save(old, &self.diff_dir.join(format!("{name}-old.png")))?;
        }
        save(image, golden_path)?;
        eprintln!("golden {} updated: {why}", golden_path.display());
        Ok(())
    }

    /// Checks every pixel of `image` against `expected(x, y)`; `None` means
    /// "don't care" (edges, silhouettes). `name` names the failure files.
    pub fn check_pixels(
        &self,
        name: &str,
        image: &RgbaImage,
        expected: impl Fn(u32, u32) -> Option<[u8; 4]>,
        tolerance: Tolerance,
    ) -> Result<(), GoldenFailure> {
        check_name(name)?;
        let (w, h) = image.dimensions();
        let mut mask = Vec::with_capacity((w * h) as usize);
        let reference = RgbaImage::from_fn(w, h, |x, y| match expected(x, y) {
            Some(c) => {
                mask.push(true);
                image::Rgba(c)
            }
            None => {
                mask.push(false);
                *image.get_pixel(x, y)
            }
        });
        self.compare_and_record(name, &reference, image, Some(&mask), tolerance)
    }

    fn compare_and_record(
        &self,
        name: &str,
        expected: &RgbaImage,
        actual: &RgbaImage,
        mask: Option<&[bool]>,
        tolerance: Tolerance,
    ) -> Result<(), GoldenFailure> {
        let result = compare(expected, actual, mask, tolerance);
        if result.passed {
            return Ok(());
        }
        let actual_path = self.diff_dir.join(format!("{name}-actual.png"));
        let diff_path = self.diff_dir.join(format!("{name}-diff.png"));
        save(actual, &actual_path)?;
        save(&result.diff, &diff_path)?;
        save(
            expected,
            &self.diff_dir.join(format!("{name}-expected.png")),
        )?;
        self.note(name, &result.summary);
        Err(GoldenFailure::Mismatch {
            name: name.to_string(),
            summary: result.summary,
            actual: actual_path,
            diff: diff_path,
        })
    }

    /// Records a failure's one-line summary and rebuilds the report.
    fn note(&self, name: &str, summary: &str) {
        let _ = std::fs::create_dir_all(&self.diff_dir);
        let _ = std::fs::write(self.diff_dir.join(format!("{name}.txt")), summary);
        if let Err(e) = report::write(&self.diff_dir, &self.report) {
            eprintln!("could not write {}: {e}", self.report.display());
        }
    }
}

fn check_name(name: &str) -> Result<(), GoldenFailure> {
    let ok = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if ok {
        Ok(())
    } else {
        Err(GoldenFailure::BadName(name.to_string()))
    }
}

fn save(image: &RgbaImage, path: &Path) -> Result<(), GoldenFailure> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| GoldenFailure::Io {
            path: dir.to_path_buf(),
            source: image::ImageError::IoError(e),
        })?;
    }
    image.save(path).map_err(|source| GoldenFailure::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Compares `image` with tests/goldens/NAME.png under `tolerance` and fails
/// the test when it is off, naming the actual and diff images written under
/// target/golden-diffs/. A missing golden fails; `LANTERNA_UPDATE_GOLDENS=1`
/// writes it.
#[track_caller]
pub fn assert_golden(name: &str, image: &RgbaImage, tolerance: Tolerance) {
    if let Err(e) = Goldens::workspace().check(name, image, tolerance) {
        panic!("{e}");
    }
}

/// Checks every pixel of `image` against `expected(x, y)` (`None`: not
/// checked) under `tolerance`, failing the test with pictures when off. The
/// failure files are named after the running test.
#[track_caller]
pub fn assert_pixels(
    image: &RgbaImage,
    expected: impl Fn(u32, u32) -> Option<[u8; 4]>,
    tolerance: Tolerance,
) {
    let name = test_name();
    if let Err(e) = Goldens::workspace().check_pixels(&name, image, expected, tolerance) {
        panic!("{e}");
    }
}

/// With `LANTERNA_SAVE_IMAGES=1`, writes `image` to
/// target/test-images/NAME.png so a person can look at what a test drew.
pub fn save_for_inspection(name: &str, image: &RgbaImage) {
    if std::env::var("LANTERNA_SAVE_IMAGES").as_deref() != Ok("1") {
        return;
    }
    let dir = Goldens::workspace().diff_dir.with_file_name("test-images");
    if let Err(e) = save(image, &dir.join(format!("{name}.png"))) {
        eprintln!("could not save {name}: {e}");
    }
}

/// The running test's name (libtest names each test's thread after it), made
/// into a file name.
fn test_name() -> String {
    let thread = std::thread::current();
    let raw = thread.name().unwrap_or("pixels");
    let cleaned: String = raw
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("pixels-{cleaned}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgba;

    fn temp_goldens(tag: &str) -> Goldens {
        let root =
            std::env::temp_dir().join(format!("lanterna-golden-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        Goldens {
            dir: root.join("goldens"),
            diff_dir: root.join("diffs"),
            report: root.join("report.html"),
            update: false,
        }
    }

    fn gradient() -> RgbaImage {
        RgbaImage::from_fn(16, 16, |x, y| {
            Rgba([(x * 16) as u8, (y * 16) as u8, 0, 255])
        })
    }

    #[test]
    fn missing_golden_fails_and_is_not_created() {
        let g = temp_goldens("missing");
        let err = g.check("probe", &gradient(), Tolerance::EXACT).unwrap_err();
        assert!(matches!(err, GoldenFailure::Missing { .. }), "{err}");
        assert!(!g.dir.join("probe.png").exists());
        assert!(g.diff_dir.join("probe-actual.png").exists());
        assert!(err.to_string().contains("LANTERNA_UPDATE_GOLDENS=1"));
    }

    #[test]
    fn update_writes_then_compare_passes_and_mismatch_writes_pictures() {
        let mut g = temp_goldens("cycle");
        g.update = true;
        g.check("grad", &gradient(), Tolerance::EXACT).unwrap();
        assert!(g.dir.join("grad.png").exists());
        g.update = false;
        g.check("grad", &gradient(), Tolerance::EXACT).unwrap();

        let mut off = gradient();
        off.put_pixel(5, 5, Rgba([0, 0, 255, 255]));
        let err = g.check("grad", &off, Tolerance::channel(2)).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("grad-actual.png") && text.contains("grad-diff.png"),
            "{text}"
        );
        assert!(g.diff_dir.join("grad-actual.png").exists());
        assert!(g.diff_dir.join("grad-diff.png").exists());
        let html = std::fs::read_to_string(&g.report).unwrap();
        assert!(html.contains("grad-actual.png") && html.contains("grad-expected.png"));
    }

    #[test]
    fn size_mismatch_is_a_failure() {
        let mut g = temp_goldens("size");
        g.update = true;
        g.check("s", &gradient(), Tolerance::EXACT).unwrap();
        g.update = false;
        let err = g
            .check("s", &RgbaImage::new(4, 4), Tolerance::EXACT)
            .unwrap_err();
        assert!(matches!(err, GoldenFailure::SizeMismatch { .. }), "{err}");
    }

    #[test]
    fn pixel_expectations_check_only_what_they_name() {
        let g = temp_goldens("pixels");
        let img = gradient();
        g.check_pixels(
            "ok",
            &img,
            |x, y| Some([(x * 16) as u8, (y * 16) as u8, 0, 255]),
            Tolerance::EXACT,
        )
        .unwrap();
        // Wrong everywhere except where it does not care.
        let err = g
            .check_pixels(
                "bad",
                &img,
                |x, _| (x > 8).then_some([1, 2, 3, 255]),
                Tolerance::channel(1),
            )
            .unwrap_err();
        assert!(err.to_string().contains("112 of 112 pixels"), "{err}");
        assert!(matches!(
            g.check_pixels("bad name", &img, |_, _| None, Tolerance::EXACT),
            Err(GoldenFailure::BadName(_))
        ));
    }
}
