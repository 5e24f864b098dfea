//! Image-based lighting: environments (equirectangular HDR images, loaded
//! or procedural), their projection onto spherical harmonics of order 2
//! (on the GPU, with a CPU twin for tests), and the irradiance cubemap
//! `E(n) = (1/π) ∫ L(ω) max(0, n·ω) dω` filtered on the GPU.
//!
//! Directions: texel (i, j) of a `w`×`h` equirectangular image looks along
//! `(sin θ cos φ, cos θ, sin θ sin φ)` with `φ = 2π (i + ½)/w − π/2`,
//! `θ = π (j + ½)/h` (+Y up, θ from the zenith): the image's left edge
//! looks along −Z, a quarter across along +X, the middle along +Z, three
//! quarters along −X. This is how the Khronos glTF Sample Renderer maps a
//! panorama at its default environment rotation of 90°
//! ([`DEFAULT_ENVIRONMENT_ROTATION`]); [`Environment::rotated`] turns an
//! environment about +Y as its rotation setting does.

use std::f32::consts::PI;
use std::path::Path;

use lanterna::glam::Vec3;
use lanterna::graph::{BufferHandle, Dispatch, GraphRunner, ImageHandle, Output, RenderGraph};
use lanterna::{
    vk, ComputePipeline, Context, Error, Image, ImageDesc, ResourceState, Result, Sampler,
    SamplerDesc, ShaderModule,
};

/// An equirectangular environment of linear RGB radiance.
#[derive(Debug, Clone, PartialEq)]
pub struct Environment {
    /// Width (φ) in texels.
    pub width: u32,
    /// Height (θ) in texels.
    pub height: u32,
    /// Radiance per texel, row by row from the zenith.
    pub texels: Vec<Vec3>,
}

/// The Khronos glTF Sample Renderer's default environment rotation
/// (degrees about +Y), at which [`texel_direction`] maps a panorama as it
/// does: viewers' `--environment-rotation` defaults to it.
pub const DEFAULT_ENVIRONMENT_ROTATION: f32 = 90.0;

/// The direction of texel (i, j) and its solid angle.
pub fn texel_direction(i: u32, j: u32, width: u32, height: u32) -> (Vec3, f32) {
    let phi = 2.0 * PI * (i as f32 + 0.5) / width as f32 - PI / 2.0;
    let theta = PI * (j as f32 + 0.5) / height as f32;
    let w = Vec3::new(
        theta.sin() * phi.cos(),
        theta.cos(),
        theta.sin() * phi.sin(),
    );
    // The texel's exact solid angle, Δφ (cos θ0 − cos θ1): the midpoint
    // rule's sin θ Δθ Δφ counts 2π² for a panorama one texel high.
    let (t0, t1) = (
        PI * j as f32 / height as f32,
        PI * (j + 1) as f32 / height as f32,
    );
    (w, (2.0 * PI / width as f32) * (t0.cos() - t1.cos()))
}

/// How many cells a texel of a `width`×`height` panorama is split into
/// along each axis for the SH projection and the CPU irradiance: enough
/// that the cells form at least a 64×32 grid, so a panorama of one
/// texel, one row or one column is integrated over its area, as a
/// texel's colour covers it, not at one direction.
pub fn projection_cells(width: u32, height: u32) -> (u32, u32) {
    (
        64u32.div_ceil(width.max(1)).max(1),
        32u32.div_ceil(height.max(1)).max(1),
    )
}

impl Environment {
    /// This environment turned about +Y by `degrees` more than it is, as
    /// the Khronos Sample Renderer's environment rotation turns it (its
    /// setting minus [`DEFAULT_ENVIRONMENT_ROTATION`]): a turn is a
    /// circular shift of the columns, exact for multiples of `360 / width`
    /// degrees and linear between columns otherwise.
    pub fn rotated(&self, degrees: f32) -> Self {
        let w = self.width as usize;
        if w == 0 || !degrees.is_finite() {
            return self.clone();
        }
        // Column u of the result is column u - degrees / 360 of this one.
        let shift = (degrees / 360.0).rem_euclid(1.0) * w as f32;
        let whole = shift.floor() as usize;
        let t = shift - shift.floor();
        if whole == 0 && t == 0.0 {
            return self.clone();
        }
        let mut texels = Vec::with_capacity(self.texels.len());
        for row in self.texels.chunks_exact(w) {
            for i in 0..w {
                let a = row[(i + 2 * w - whole) % w];
                let b = row[(i + 2 * w - whole - 1) % w];
                texels.push(a.lerp(b, t));
            }
        }
        Environment {
            width: self.width,
            height: self.height,
            texels,
        }
    }

    /// Radiance `f(direction)` sampled at every texel.
    pub fn from_fn(width: u32, height: u32, f: impl Fn(Vec3) -> Vec3) -> Self {
        let mut texels = Vec::with_capacity((width * height) as usize);
        for j in 0..height {
            for i in 0..width {
                texels.push(f(texel_direction(i, j, width, height).0));
            }
        }
        Environment {
            width,
            height,
            texels,
        }
    }

    /// The same radiance everywhere.
    pub fn constant(color: Vec3) -> Self {
        Self::from_fn(64, 32, |_| color)
    }

    /// Sky above the horizon, ground below.
    pub fn sky_ground(sky: Vec3, ground: Vec3) -> Self {
        Self::from_fn(128, 64, |w| if w.y >= 0.0 { sky } else { ground })
    }

    /// A procedural sky: a vertical gradient and a sun disk of
    /// `sun_radiance` within `sun_radius` radians of `sun_direction`.
    pub fn sunny_sky(sun_direction: Vec3, sun_radiance: Vec3, sun_radius: f32) -> Self {
        let sun = sun_direction.normalize();
        Self::from_fn(256, 128, |w| {
            let sky = Vec3::new(0.25, 0.45, 0.85)
                .lerp(Vec3::new(0.8, 0.85, 0.9), (1.0 - w.y.max(0.0)).powi(3));
            let base = if w.y >= 0.0 {
                sky
            } else {
                Vec3::new(0.2, 0.17, 0.12)
            };
            if w.dot(sun) > sun_radius.cos() {
                base + sun_radiance
            } else {
                base
            }
        })
    }

    /// Loads a Radiance `.hdr` (or any image the `image` crate reads) as an
    /// equirectangular environment.
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = lanterna::files::read_bounded(path, ENVIRONMENT_FILE_LIMIT)?;
        Self::decode(&bytes, path)
    }

    /// [`Environment::load`] for a file's bytes already read; `path` names
    /// it in errors (and its extension picks the format, else the bytes
    /// do). At most [`MAX_ENVIRONMENT_SIDE`] texels on a side, every texel
    /// finite, each clamped to [0, [`MAX_RADIANCE`]].
    pub fn decode(bytes: &[u8], path: &Path) -> Result<Self> {
        let img = decode_image(bytes, path, "environment")?;
        let rgb = img.into_rgb32f();
        if let Some((k, p)) = rgb
            .pixels()
            .enumerate()
            .find(|(_, p)| !p.0.iter().all(|c| c.is_finite()))
        {
            return Err(Error::InvalidInput {
                what: format!("environment {}", path.display()),
                why: format!(
                    "texel {k} (x {}, y {}) is {:?}: every radiance must be finite",
                    k as u32 % rgb.width().max(1),
                    k as u32 / rgb.width().max(1),
                    p.0
                ),
            });
        }
        Ok(Environment {
            width: rgb.width(),
            height: rgb.height(),
            texels: clamped(
                rgb.pixels().map(|p| Vec3::new(p.0[0], p.0[1], p.0[2])),
                path,
            ),
        })
    }

    /// An environment from six cube faces (Vulkan order +X, −X, +Y, −Y, +Z,
    /// −Z, each square and of one size; [`cube_direction`] gives their
    /// orientation), resampled (nearest) into a `4n`×`2n` equirectangular
    /// image.
    pub fn from_faces(faces: &[image::Rgb32FImage; 6]) -> Result<Self> {
        let n = faces[0].width();
        if faces.iter().any(|f| f.width() != n || f.height() != n) || n == 0 {
            return Err(Error::InvalidInput {
                what: "cube faces".to_string(),
                why: "six square faces of one size are needed".to_string(),
            });
        }
        Ok(Self::from_fn(4 * n, 2 * n, |w| {
            let (face, s, t) = face_coordinates(w);
            let x = (((s + 1.0) / 2.0 * n as f32) as u32).min(n - 1);
            let y = (((t + 1.0) / 2.0 * n as f32) as u32).min(n - 1);
            let p = faces[face as usize].get_pixel(x, y).0;
            Vec3::new(p[0], p[1], p[2])
        }))
    }

    /// Loads six face images (any format the `image` crate reads).
    pub fn load_faces(paths: &[&Path; 6]) -> Result<Self> {
        let mut faces = Vec::with_capacity(6);
        for p in paths {
            faces.push(open_image(p, "cube face")?.into_rgb32f());
        }
        let faces: [image::Rgb32FImage; 6] = faces.try_into().map_err(|_| Error::InvalidInput {
            what: "cube faces".to_string(),
            why: "six faces are needed".to_string(),
        })?;
        Self::from_faces(&faces)
    }

    /// `R32G32B32A32_SFLOAT` texel bytes.
    pub fn rgba32f_bytes(&self) -> Vec<u8> {
        // One copy, no per-byte iterator chain (a 1024 x 512 panorama is
        // 8 MiB, which the chain took a quarter of a second over in debug
        // builds).
        let texels: Vec<[f32; 4]> = self.texels.iter().map(|t| [t.x, t.y, t.z, 1.0]).collect();
        bytemuck::cast_slice(&texels).to_vec()
    }

    /// The nine SH coefficients (L00, L1−1, L10, L11, L2−2, L2−1, L20, L21,
    /// L22), on the CPU.
    pub fn project_sh(&self) -> [Vec3; 9] {
        let mut l = [Vec3::ZERO; 9];
        self.for_each_cell(|w, c| {
            for (acc, b) in l.iter_mut().zip(sh_basis(w)) {
                *acc += c * b;
            }
        });
        l
    }

    /// Calls `f` with the direction and the radiance times solid angle of
    /// every cell ([`projection_cells`] a texel).
    fn for_each_cell(&self, mut f: impl FnMut(Vec3, Vec3)) {
        let (sx, sy) = projection_cells(self.width, self.height);
        let (cw, ch) = (self.width * sx, self.height * sy);
        for j in 0..ch {
            for i in 0..cw {
                let (w, dw) = texel_direction(i, j, cw, ch);
                f(
                    w,
                    self.texels[((j / sy) * self.width + i / sx) as usize] * dw,
                );
            }
        }
    }

    /// `E(n) = (1/π) Σ L(ω) max(0, n·ω) dω` over every texel, on the CPU.
    pub fn irradiance(&self, n: Vec3) -> Vec3 {
        let n = n.normalize();
        let mut sum = Vec3::ZERO;
        self.for_each_cell(|w, c| sum += c * n.dot(w).max(0.0));
        sum / PI
    }
}

/// The nine real SH basis functions at `w`.
pub fn sh_basis(w: Vec3) -> [f32; 9] {
    [
        0.282095,
        0.488603 * w.y,
        0.488603 * w.z,
        0.488603 * w.x,
        1.092548 * w.x * w.y,
        1.092548 * w.y * w.z,
        0.315392 * (3.0 * w.z * w.z - 1.0),
        1.092548 * w.x * w.z,
        0.546274 * (w.x * w.x - w.y * w.y),
    ]
}

/// Cube face `face` (Vulkan order +X, −X, +Y, −Y, +Z, −Z) direction at face
/// coordinates `s, t` in −1..1.
pub fn cube_direction(face: u32, s: f32, t: f32) -> Vec3 {
    match face {
        0 => Vec3::new(1.0, -t, -s),
        1 => Vec3::new(-1.0, -t, s),
        2 => Vec3::new(s, 1.0, t),
        3 => Vec3::new(s, -1.0, -t),
        4 => Vec3::new(s, -t, 1.0),
        _ => Vec3::new(-s, -t, -1.0),
    }
    .normalize()
}

/// The cube face and face coordinates (`s`, `t` in −1..1) that direction
/// `w` falls on: the inverse of [`cube_direction`].
pub fn face_coordinates(w: Vec3) -> (u32, f32, f32) {
    let a = w.abs();
    if a.x >= a.y && a.x >= a.z {
        if w.x > 0.0 {
            (0, -w.z / a.x, -w.y / a.x)
        } else {
            (1, w.z / a.x, -w.y / a.x)
        }
    } else if a.y >= a.z {
        if w.y > 0.0 {
            (2, w.x / a.y, w.z / a.y)
        } else {
            (3, w.x / a.y, -w.z / a.y)
        }
    } else if w.z > 0.0 {
        (4, w.x / a.z, -w.y / a.z)
    } else {
        (5, -w.x / a.z, -w.y / a.z)
    }
}

/// Declares the resampling of `environment` (a sampled equirectangular
/// image) into every face of `cube` (a storage cube) by `equirect_to_cube.comp`
/// (`pipeline`, with its linear `sampler`), as the compute pass `name`.
pub fn declare_to_cube<'a>(
    graph: &mut RenderGraph<'a>,
    name: &str,
    (pipeline, sampler): (&'a ComputePipeline, &'a Sampler),
    environment: ImageHandle,
    cube: ImageHandle,
) {
    let (face, _) = graph.image_extent(cube);
    let mut push = face.to_le_bytes().to_vec();
    push.extend(0f32.to_le_bytes());
    graph.add_compute_pass(name).dispatch(
        Dispatch::new(pipeline)
            .texture("environment", environment)
            .sampler("linear", sampler)
            .storage_image("cube", cube)
            .push_constants(&push)
            .groups_for_3d(face, face, 6),
    );
}

/// [`declare_to_cube`] into mip level `level` of `cube`, reading
/// `environment` (mipmapped) at level `lod`.
pub fn declare_to_cube_level<'a>(
    graph: &mut RenderGraph<'a>,
    name: &str,
    (pipeline, sampler): (&'a ComputePipeline, &'a Sampler),
    environment: ImageHandle,
    (cube, level): (ImageHandle, u32),
    lod: f32,
) {
    let (face, _) = graph.image_extent(cube);
    let face = (face >> level).max(1);
    let mut push = face.to_le_bytes().to_vec();
    push.extend(lod.to_le_bytes());
    graph.add_compute_pass(name).dispatch(
        Dispatch::new(pipeline)
            .texture("environment", environment)
            .sampler("linear", sampler)
            .storage_image_level("cube", cube, level)
            .push_constants(&push)
            .groups_for_3d(face, face, 6),
    );
}

/// The IBL compute pipelines.
#[derive(Debug)]
pub struct Ibl {
    project: ComputePipeline,
    to_cube: ComputePipeline,
    filter: ComputePipeline,
    linear: Sampler,
}

/// The cubemap resolution environments are resampled to before filtering.
pub const SOURCE_FACE: u32 = 32;

impl Ibl {
    /// Builds the three compute pipelines.
    pub fn new(ctx: &Context) -> Result<Self> {
        let m = |name: &str, words: &[u32]| ShaderModule::new(ctx, name, words);
        Ok(Ibl {
            project: ComputePipeline::new(
                ctx,
                "sh projection",
                &m("sh_project.comp", lanterna_shaders::SH_PROJECT_COMP)?,
            )?,
            to_cube: ComputePipeline::new(
                ctx,
                "equirect to cube",
                &m(
                    "equirect_to_cube.comp",
                    lanterna_shaders::EQUIRECT_TO_CUBE_COMP,
                )?,
            )?,
            filter: ComputePipeline::new(
                ctx,
                "irradiance",
                &m("irradiance.comp", lanterna_shaders::IRRADIANCE_COMP)?,
            )?,
            linear: Sampler::new(ctx, SamplerDesc::LINEAR_REPEAT)?,
        })
    }

    /// Uploads an environment as a sampled `R32G32B32A32_SFLOAT` image.
    pub fn upload(&self, ctx: &Context, env: &Environment) -> Result<Image> {
        ctx.upload_texels(
            "environment",
            vk::Format::R32G32B32A32_SFLOAT,
            env.width,
            env.height,
            &env.rgba32f_bytes(),
        )
    }

    /// Declares the SH projection of `environment` (a sampled
    /// `R32G32B32A32_SFLOAT` image of `width`×`height`) as one compute pass
    /// (one workgroup's reduction); returns the transient buffer of the nine
    /// coefficients (`vec4` each, in the order of [`sh_basis`]), for the
    /// caller to read back or use.
    pub fn declare_sh<'a>(
        &'a self,
        graph: &mut RenderGraph<'a>,
        environment: ImageHandle,
        (width, height): (u32, u32),
    ) -> BufferHandle {
        let result = graph.buffer("sh coefficients", 9 * 16);
        let (sx, sy) = projection_cells(width, height);
        let push: Vec<u8> = [width, height, sx, sy]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        graph.add_compute_pass("sh projection").dispatch(
            Dispatch::new(&self.project)
                .texture("environment", environment)
                .storage_buffer("result", result)
                .push_constants(&push),
        );
        result
    }

    /// Declares the irradiance filtering of `environment` (a sampled
    /// equirectangular image): one compute pass resamples it into `source`
    /// (a [`SOURCE_FACE`] cube), another filters that into `target` (a cube
    /// of any size); the graph places the barriers between them. Both
    /// cubes are storage images the caller imports. Returns `target`.
    pub fn declare_irradiance<'a>(
        &'a self,
        graph: &mut RenderGraph<'a>,
        environment: ImageHandle,
        source: ImageHandle,
        target: ImageHandle,
    ) -> ImageHandle {
        let (source_face, _) = graph.image_extent(source);
        let (face, _) = graph.image_extent(target);
        declare_to_cube(
            graph,
            "environment to cube",
            (&self.to_cube, &self.linear),
            environment,
            source,
        );
        let push: Vec<u8> = [source_face, face]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        graph.add_compute_pass("irradiance").dispatch(
            Dispatch::new(&self.filter)
                .storage_image_read("source", source)
                .storage_image("irradiance", target)
                .push_constants(&push)
                .groups_for_3d(face, face, 6),
        );
        target
    }

    /// Projects the environment onto SH order 2 on the GPU: uploads it and
    /// runs [`Ibl::declare_sh`] as a one-pass graph, waiting for it.
    pub fn project_sh(&self, ctx: &Context, env: &Environment) -> Result<[Vec3; 9]> {
        let image = self.upload(ctx, env)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let environment = g.import_image("environment", &image, ResourceState::SHADER_READ);
        let result = self.declare_sh(&mut g, environment, (env.width, env.height));
        g.output(result, Output::Readback);
        let frame = runner.run(g)?;
        let bytes = frame
            .buffer_bytes(result)
            .ok_or_else(|| lanterna::Error::InvalidInput {
                what: "SH projection".to_string(),
                why: "the coefficients were not read back".to_string(),
            })?;
        let f = |k: usize| f32::from_le_bytes([bytes[k], bytes[k + 1], bytes[k + 2], bytes[k + 3]]);
        Ok(std::array::from_fn(|i| {
            Vec3::new(f(i * 16), f(i * 16 + 4), f(i * 16 + 8))
        }))
    }

    /// The irradiance cubemap (`face`×`face`, `R32G32B32A32_SFLOAT`) of the
    /// environment, filtered on the GPU by [`Ibl::declare_irradiance`] run
    /// as a graph (waited for). Left in `SHADER_READ_ONLY_OPTIMAL` for
    /// fragment shaders ([`Ibl::cubemap_state`]).
    pub fn irradiance_cubemap(&self, ctx: &Context, env: &Environment, face: u32) -> Result<Image> {
        let image = self.upload(ctx, env)?;
        let usage = vk::ImageUsageFlags::STORAGE
            | vk::ImageUsageFlags::SAMPLED
            | vk::ImageUsageFlags::TRANSFER_SRC;
        let fmt = vk::Format::R32G32B32A32_SFLOAT;
        let source = Image::new(
            ctx,
            &ImageDesc::new_cube("environment cube", fmt, SOURCE_FACE, usage),
        )?;
        let irradiance = Image::new(ctx, &ImageDesc::new_cube("irradiance", fmt, face, usage))?;
        {
            let mut runner = GraphRunner::new(ctx)?;
            let mut g = RenderGraph::new();
            let environment = g.import_image("environment", &image, ResourceState::SHADER_READ);
            let source = g.import_image("environment cube", &source, ResourceState::UNDEFINED);
            let target = g.import_image("irradiance", &irradiance, ResourceState::UNDEFINED);
            let target = self.declare_irradiance(&mut g, environment, source, target);
            g.output(target, Output::Export(Some(ResourceState::SHADER_READ)));
            runner.run(g)?;
            runner.wait_idle()?;
        }
        Ok(irradiance)
    }

    /// The state [`Ibl::irradiance_cubemap`] leaves its image in.
    pub fn cubemap_state() -> ResourceState {
        ResourceState::SHADER_READ
    }
}

use crate::radiance_clamp::clamped;
pub use crate::radiance_clamp::{clamped_texels, MAX_RADIANCE};

/// The most bytes an environment image file may hold (512 MiB).
pub const ENVIRONMENT_FILE_LIMIT: u64 = 512 << 20;

/// The widest or tallest environment image (texels): a 16K panorama, as
/// large as viewers load. Its header is read before anything is decoded.
pub const MAX_ENVIRONMENT_SIDE: u32 = 16384;

/// Decodes the image file `path` (`what` names it in errors), read as a
/// regular file of at most [`ENVIRONMENT_FILE_LIMIT`] bytes.
fn open_image(path: &Path, what: &str) -> Result<image::DynamicImage> {
    let bytes = lanterna::files::read_bounded(path, ENVIRONMENT_FILE_LIMIT)?;
    decode_image(&bytes, path, what)
}

/// Decodes `bytes` of image file `path`: its size from the header first
/// (at most [`MAX_ENVIRONMENT_SIDE`] a side, not 0), then the texels.
fn decode_image(bytes: &[u8], path: &Path, what: &str) -> Result<image::DynamicImage> {
    let fail = |why: String| Error::InvalidInput {
        what: format!("{what} {}", path.display()),
        why,
    };
    let format = image::ImageFormat::from_path(path)
        .or_else(|_| image::guess_format(bytes))
        .map_err(|e| fail(e.to_string()))?;
    let reader = || {
        let mut r = image::ImageReader::with_format(std::io::Cursor::new(bytes), format);
        // The side limit bounds the decode; the crate's own default
        // (512 MiB) would refuse a 16K panorama.
        let mut limits = image::Limits::default();
        limits.max_alloc = Some(MAX_ENVIRONMENT_SIDE as u64 * MAX_ENVIRONMENT_SIDE as u64 * 16);
        r.limits(limits);
        r
    };
    let (w, h) = reader()
        .into_dimensions()
        .map_err(|e| fail(e.to_string()))?;
    if w == 0 || h == 0 || w > MAX_ENVIRONMENT_SIDE || h > MAX_ENVIRONMENT_SIDE {
        return Err(fail(format!(
            "the image is {w} x {h} texels; 1 to {MAX_ENVIRONMENT_SIDE} on a side are read"
        )));
    }
    reader().decode().map_err(|e| fail(e.to_string()))
}
