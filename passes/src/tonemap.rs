//! Tone mapping and exposure as a pass on the graph: a linear HDR image
//! (the lighting's radiance, unclamped) mapped into the output image by one
//! of the Khronos glTF Sample Renderer's operators, with the CPU twin of
//! each for tests.
//!
//! ```text
//! c = exposure · radiance, then
//! none:        clamp(c)
//! PBR Neutral: Khronos PBR Neutral (Khronos, 2024)
//! ACES:        Stephen Hill's fit of the ACES RRT + ODT, clamped
//! ACES boost:  the same of c / 0.6
//! ```
//!
//! The output target encodes sRGB itself (the exact curve), where the
//! Khronos renderer applies `pow(1/2.2)`.

use lanterna::glam::{Mat3, Vec3};
use lanterna::graph::{Draw, ImageHandle, LoadOp, RenderGraph};
use lanterna::{Context, Mesh, Result, Sampler, SamplerDesc, ShaderModule, Topology};

/// A tone-mapping operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ToneMap {
    /// Clamped to [0, 1]: the radiance as it is (the seed's lessons).
    #[default]
    None,
    /// Khronos PBR Neutral: colours kept below 0.76, highlights rolled off
    /// toward white (the glTF viewers' default).
    PbrNeutral,
    /// ACES filmic, Stephen Hill's fit.
    AcesHill,
    /// ACES filmic (Hill) of the radiance divided by 0.6, as the Khronos
    /// renderer's "exposure boost" variant.
    AcesHillBoost,
}

impl ToneMap {
    /// Every operator, in order.
    pub const ALL: [ToneMap; 4] = [
        ToneMap::None,
        ToneMap::PbrNeutral,
        ToneMap::AcesHill,
        ToneMap::AcesHillBoost,
    ];

    /// Its name on the command line and in scene files: `none`, `neutral`,
    /// `aces`, `aces-boost`.
    pub fn name(self) -> &'static str {
        match self {
            ToneMap::None => "none",
            ToneMap::PbrNeutral => "neutral",
            ToneMap::AcesHill => "aces",
            ToneMap::AcesHillBoost => "aces-boost",
        }
    }

    /// The operator named `name` (see [`ToneMap::name`]).
    pub fn from_name(name: &str) -> Option<ToneMap> {
        ToneMap::ALL.into_iter().find(|t| t.name() == name)
    }

    /// The shader's number for it.
    fn code(self) -> u32 {
        self as u32
    }
}

impl std::str::FromStr for ToneMap {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        ToneMap::from_name(s).ok_or_else(|| {
            format!(
                "unknown tone map '{s}' (known: {})",
                ToneMap::ALL.map(ToneMap::name).join(", ")
            )
        })
    }
}

/// An operator with its exposure (a factor on the radiance before it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToneMapping {
    /// The operator.
    pub operator: ToneMap,
    /// The exposure factor (1: none).
    pub exposure: f32,
}

impl Default for ToneMapping {
    fn default() -> Self {
        ToneMapping {
            operator: ToneMap::None,
            exposure: 1.0,
        }
    }
}

impl ToneMapping {
    /// `operator` at exposure 1.
    pub fn new(operator: ToneMap) -> Self {
        ToneMapping {
            operator,
            exposure: 1.0,
        }
    }

    /// Whether it leaves radiance in [0, 1] as it is (none at exposure 1):
    /// then no pass is needed, the lighting writes the output directly.
    pub fn is_identity(&self) -> bool {
        self.operator == ToneMap::None && self.exposure == 1.0
    }

    /// The CPU twin of the pass: the output colour (linear, before the sRGB
    /// encoding) of `radiance`.
    pub fn apply(&self, radiance: Vec3) -> Vec3 {
        let c = radiance * self.exposure;
        let mapped = match self.operator {
            ToneMap::None => c,
            ToneMap::PbrNeutral => pbr_neutral(c),
            ToneMap::AcesHill => aces_hill(c),
            ToneMap::AcesHillBoost => aces_hill(c / 0.6),
        };
        mapped.clamp(Vec3::ZERO, Vec3::ONE)
    }
}

/// Khronos PBR Neutral.
pub fn pbr_neutral(color: Vec3) -> Vec3 {
    const START: f32 = 0.8 - 0.04;
    const DESATURATION: f32 = 0.15;
    let x = color.min_element();
    let offset = if x < 0.08 { x - 6.25 * x * x } else { 0.04 };
    let color = color - Vec3::splat(offset);
    let peak = color.max_element();
    if peak < START {
        return color;
    }
    let d = 1.0 - START;
    let new_peak = 1.0 - d * d / (peak + d - START);
    let color = color * (new_peak / peak);
    let g = 1.0 - 1.0 / (DESATURATION * (peak - new_peak) + 1.0);
    color.lerp(Vec3::splat(new_peak), g)
}

/// ACES filmic, Stephen Hill's fit (sRGB → ACEScg-ish input matrix, the
/// RRT + ODT rational fit, the output matrix), clamped.
pub fn aces_hill(color: Vec3) -> Vec3 {
    let input = Mat3::from_cols_array(&[
        0.59719, 0.07600, 0.02840, 0.35458, 0.90834, 0.13383, 0.04823, 0.01566, 0.83777,
    ]);
    let output = Mat3::from_cols_array(&[
        1.60475, -0.10208, -0.00327, -0.53108, 1.10813, -0.07276, -0.07367, -0.00605, 1.07602,
    ]);
    let c = input * color;
    let a = c * (c + Vec3::splat(0.0245786)) - Vec3::splat(0.000090537);
    let b = c * (0.983729 * c + Vec3::splat(0.432_951)) + Vec3::splat(0.238081);
    (output * (a / b)).clamp(Vec3::ZERO, Vec3::ONE)
}

/// The pass's shaders, sampler and fullscreen triangle.
#[derive(Debug)]
pub struct TonemapPass {
    vertex: ShaderModule,
    fragment: ShaderModule,
    nearest: Sampler,
    triangle: Mesh,
}

impl TonemapPass {
    /// Loads the shaders.
    pub fn new(ctx: &Context) -> Result<Self> {
        Ok(TonemapPass {
            vertex: ShaderModule::new(ctx, "fullscreen.vert", lanterna_shaders::FULLSCREEN_VERT)?,
            fragment: ShaderModule::new(
                ctx,
                "tonemap_ops.frag",
                lanterna_shaders::TONEMAP_OPS_FRAG,
            )?,
            nearest: Sampler::new(ctx, SamplerDesc::NEAREST_CLAMP)?,
            triangle: Mesh::procedural(3, Topology::TRIANGLE_LIST),
        })
    }

    /// The draw mapping `hdr` with `mapping` into the pass's colour target.
    pub fn draw<'a>(&'a self, hdr: ImageHandle, mapping: ToneMapping) -> Draw<'a> {
        let mut push = mapping.operator.code().to_le_bytes().to_vec();
        push.extend(mapping.exposure.to_le_bytes());
        Draw::new(&self.vertex, &self.fragment, &self.triangle)
            .texture("hdr", hdr)
            .sampler("nearest", &self.nearest)
            .push_constants(&push)
            .depth_write(false)
    }

    /// Declares the pass `tonemap`: `hdr` (a sampled linear image) mapped
    /// by `mapping` into `out` (any colour image, sRGB-encoded when its
    /// format is an _SRGB one).
    pub fn declare<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        hdr: ImageHandle,
        out: ImageHandle,
        mapping: ToneMapping,
    ) {
        g.add_pass("tonemap")
            .write_color(out, LoadOp::DontCare)
            .draw(self.draw(hdr, mapping));
    }
}

/// The linear format the lighting renders into before tone mapping.
pub const HDR_FORMAT: lanterna::vk::Format = lanterna::vk::Format::R16G16B16A16_SFLOAT;
