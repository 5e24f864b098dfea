//! The Khronos glTF Sample Renderer as a reference: the views its images
//! were rendered with, and how a Lanterna image is compared with one.
//!
//! A reference folder (the repository's `tests/goldens/khronos/`) holds,
//! for each model, `NAME.png`: the Khronos glTF Sample Renderer's image
//! (WebGL2, tone map "none", which encodes with `pow(1/2.2)`); `views.json`:
//! for each model its file (relative to the conformance folder), scene and
//! camera (eye, target, vertical field of view, near and far planes, the
//! up axis +Y), the camera both renderers looked through; and `sky.hdr.gz`:
//! the equirectangular environment both were lit by, at that renderer's
//! default environment rotation. The images are compared as
//! `../shared/khronos-reference/compare.py` compares them: the reference
//! re-encoded to the exact sRGB curve (what Lanterna's sRGB target
//! writes), then the mean of NVIDIA FLIP's per-pixel error (LDR, 67
//! pixels a degree).

use std::path::{Path, PathBuf};

use lanterna::glam::Vec3;
use lanterna_scene::gltf_model::{Model, ModelCamera, Projection};
use lanterna_scene::view::View;

/// How one reference image was rendered.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceView {
    /// The model's name (its folder, and the image's file name).
    pub name: String,
    /// The model file, relative to the conformance folder.
    pub file: PathBuf,
    /// The scene drawn.
    pub scene: usize,
    /// Where the camera is.
    pub eye: Vec3,
    /// What it looks at.
    pub target: Vec3,
    /// Vertical field of view, radians.
    pub yfov: f32,
    /// Near plane.
    pub znear: f32,
    /// Far plane.
    pub zfar: f32,
}

/// A reference folder that cannot be read.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct ReferenceError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong.
    pub message: String,
}

/// The views of `views.json` in `folder`.
pub fn read_views(folder: &Path) -> Result<Vec<ReferenceView>, ReferenceError> {
    let path = folder.join("views.json");
    let fail = |message: String| ReferenceError {
        path: path.clone(),
        message,
    };
    let text = std::fs::read_to_string(&path).map_err(|e| fail(e.to_string()))?;
    let json: serde_json::Value = serde_json::from_str(&text).map_err(|e| fail(e.to_string()))?;
    let entries = json
        .as_array()
        .ok_or_else(|| fail("expected an array of views".into()))?;
    entries
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let number = |key: &str| {
                e.get(key)
                    .and_then(serde_json::Value::as_f64)
                    .map(|x| x as f32)
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| fail(format!("view {k}: '{key}' is not a finite number")))
            };
            let vector = |key: &str| {
                let a = e
                    .get(key)
                    .and_then(serde_json::Value::as_array)
                    .filter(|a| a.len() == 3)
                    .ok_or_else(|| fail(format!("view {k}: '{key}' is not three numbers")))?;
                let mut v = [0.0f32; 3];
                for (x, y) in v.iter_mut().zip(a) {
                    *x = y
                        .as_f64()
                        .map(|y| y as f32)
                        .filter(|y| y.is_finite())
                        .ok_or_else(|| fail(format!("view {k}: '{key}' is not three numbers")))?;
                }
                Ok(Vec3::from(v))
            };
            let text = |key: &str| {
                e.get(key)
                    .and_then(serde_json::Value::as_str)
                    .map(str::to_string)
                    .ok_or_else(|| fail(format!("view {k}: '{key}' is not a string")))
            };
            Ok(ReferenceView {
                name: text("name")?,
                file: PathBuf::from(text("file")?),
                scene: e
                    .get("scene")
                    .and_then(serde_json::Value::as_u64)
                    .unwrap_or(0) as usize,
                eye: vector("eye")?,
                target: vector("target")?,
                yfov: number("yfov")?,
                znear: number("znear")?,
                zfar: number("zfar")?,
            })
        })
        .collect()
}

/// The environment of a reference folder (`sky.hdr.gz`, decompressed).
pub fn read_environment(folder: &Path) -> Result<lanterna_passes::ibl::Environment, String> {
    use std::io::Read as _;
    let path = folder.join("sky.hdr.gz");
    let file = std::fs::File::open(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut bytes = Vec::new();
    // 64 MiB: a 4096 x 2048 RGBE panorama, twice over.
    flate2::read::GzDecoder::new(file)
        .take(64 << 20)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    lanterna_passes::ibl::Environment::decode(&bytes, &path).map_err(|e| e.to_string())
}

/// The size the reference images were rendered at.
pub const SIZE: (u32, u32) = (640, 400);

/// Samples a pixel of the Lanterna side (gltf-viewer's default).
pub const MSAA: u32 = 4;

impl ReferenceView {
    /// Loads this view's model from `models` (the conformance folder) and
    /// renders it as the reference was rendered: [`SIZE`], through the
    /// view's camera, lit by `environment` (and the file's own lights),
    /// [`MSAA`] samples a pixel, no tone map (radiance clamped, sRGB).
    ///
    /// `environment` is filtered once for every view that shares it
    /// ([`lanterna_scene::FilteredEnvironment::new`]).
    pub fn render(
        &self,
        ctx: &lanterna::Context,
        models: &Path,
        environment: &std::sync::Arc<lanterna_scene::FilteredEnvironment>,
    ) -> Result<image::RgbaImage, String> {
        let path = models.join(&self.file);
        let model = lanterna_scene::gltf_model::load_with(
            &path,
            lanterna_scene::gltf_model::LoadOptions {
                scene: Some(self.scene),
                ..Default::default()
            },
        )
        .map_err(|e| e.to_string())?;
        // The environment stands in for the filtered one: the view keeps
        // its lights and background as with an environment.
        let view = self
            .view(&model, SIZE.0, SIZE.1)
            .map_err(|e| format!("{}: {e}", path.display()))?
            .with_environment(lanterna_passes::ibl::Environment::constant(
                lanterna::glam::Vec3::ZERO,
            ))
            .with_msaa(MSAA);
        let mut scene = view.scene(&model, SIZE);
        scene.ambient = lanterna_scene::AmbientModel::Filtered(environment.clone());
        lanterna_scene::render(ctx, &scene).map_err(|e| e.to_string())
    }

    /// `model` seen as the reference was: through this camera (as a file
    /// camera, the path `gltf-viewer --camera` takes), `width` × `height`.
    pub fn view(&self, model: &Model, width: u32, height: u32) -> Result<View, String> {
        let mut model = model.clone();
        model.cameras = vec![ModelCamera {
            name: None,
            world: lanterna::glam::camera::rh::view::look_at_mat4(self.eye, self.target, Vec3::Y)
                .inverse(),
            projection: Projection::Perspective {
                yfov: self.yfov,
                aspect: Some(width as f32 / height.max(1) as f32),
                znear: self.znear,
                zfar: Some(self.zfar),
            },
        }];
        View::from_camera(&model, 0, width, height)
    }
}

/// `image` (a Khronos renderer image, encoded with `pow(1/2.2)`) re-encoded
/// with the exact sRGB curve, rounded to 8 bits: what an sRGB target
/// writes for the same clamped radiance.
pub fn gamma22_to_srgb(image: &image::RgbaImage) -> image::RgbaImage {
    let table: Vec<u8> = (0..=255u32)
        .map(|v| {
            let linear = (v as f64 / 255.0).powf(2.2);
            let s = if linear <= 0.003_130_8 {
                12.92 * linear
            } else {
                1.055 * linear.powf(1.0 / 2.4) - 0.055
            };
            (255.0 * s.clamp(0.0, 1.0)).round() as u8
        })
        .collect();
    let mut out = image.clone();
    for p in out.pixels_mut() {
        for c in &mut p.0[..3] {
            *c = table[*c as usize];
        }
    }
    out
}

/// The mean FLIP error (LDR, default 67 pixels a degree) of `test` against
/// `reference`, both sRGB; 0 is identical. Sizes must match.
pub fn flip(reference: &image::RgbaImage, test: &image::RgbaImage) -> Result<f32, String> {
    if reference.dimensions() != test.dimensions() {
        return Err(format!(
            "the images differ in size: {:?} and {:?}",
            reference.dimensions(),
            test.dimensions()
        ));
    }
    let (w, h) = reference.dimensions();
    let rgb = |i: &image::RgbaImage| -> Vec<u8> {
        i.pixels().flat_map(|p| [p.0[0], p.0[1], p.0[2]]).collect()
    };
    let a = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(reference));
    let b = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(test));
    let error = nv_flip::flip(a, b, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    Ok(nv_flip::FlipPool::from_image(&error).mean())
}

/// The mean absolute difference of two images' colour channels, in 8-bit
/// levels.
pub fn mean_abs_difference(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    let sum: u64 = a
        .pixels()
        .zip(b.pixels())
        .map(|(p, q)| (0..3).map(|k| p.0[k].abs_diff(q.0[k]) as u64).sum::<u64>())
        .sum();
    sum as f64 / (3 * a.width() as u64 * a.height() as u64).max(1) as f64
}
