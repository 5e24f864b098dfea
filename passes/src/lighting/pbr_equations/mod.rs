//! The metallic–roughness material (glTF 2.0, Appendix B) on the CPU, as the
//! Khronos glTF Sample Renderer evaluates it: the BRDF, the split-sum table
//! it is lit by in an environment with multiple-scattering compensation
//! (Fdez-Agüera 2019), and the whole equation at a point, for tests to
//! compare pixels against.
//!
//! ```text
//! F(f0, x)  = f0 + (1 − f0) (1 − x)^5
//! F_d(x)    = f0_d s + (s − f0_d s) (1 − x)^5   (f0_d 0.04, specular weight s 1; KHR_materials_ior, _specular)
//! f         = (1 − m) ((1 − F_d(v·h)) b / π + F_d(v·h) D Vis) + m F(b, v·h) D Vis
//! F_ibl(f0, s) = FssEss + FmsEms, where
//!     k_S    = f0 + (max(1 − ρ, f0) − f0) (1 − n·ω)^5,  FssEss = s (k_S A + B),
//!     E_ms   = 1 − (A + B),  F_avg = s (f0 + (1 − f0) / 21),
//!     FmsEms = E_ms FssEss F_avg / (1 − F_avg E_ms)
//! ambient   = o ((1 − m) mix(E(n) b, S(r, ρ), F_ibl(f0_d, s)) + m F_ibl(b, 1) S(r, ρ))
//! L         = clamp(Σ_l L_l π f clamp(n·d_l) + ambient + m_E)
//! ```
//!
//! KHR_materials_clearcoat lays a second, white GGX lobe over it (factor
//! `c`, roughness `ρ_c`, f0 `f0_c = ((ior − 1)/(ior + 1))²`, normal `n_c`,
//! the geometric normal), mixed in by its Fresnel `F_c = F(f0_c, n_c·ω)`:
//!
//! ```text
//! direct  = mix(Σ_l L_l π f clamp(n·d_l), Σ_l L_l π D_c Vis_c clamp(n_c·d_l), c F_c)
//! ambient = mix(ambient, o S(r_c, ρ_c), c F_c),   m_E → m_E (1 − c F_c)
//! ```
//!
//! KHR_materials_transmission (factor `t`, a thin wall, as the Khronos
//! renderer draws it) replaces the dielectric's diffuse by light through
//! the surface: for each light, Lambert's `b/π clamp(n·d)` by
//! `(1 − F(f0_d, ω·h_m)) b D Vis` about the light mirrored through the
//! surface `d_m` (`h_m = normalize(d_m + ω)`, roughness
//! `α_t = α clamp(2 ior − 2, 0, 1)`), and in the image-based light `E(n) b`
//! by `(1 − (f0_d A + B)) T b`, `T` the scene behind the pixel (blurred by
//! `ρ clamp(2 ior − 2, 0, 1)`):
//!
//! ```text
//! diffuse_l = mix(b/π clamp(n·d), (1 − F) b D(α_t) Vis(α_t), t)
//! E(n) b   → mix(E(n) b, (1 − (f0_d A + B)) T b, t)
//! ```
//!
//! KHR_materials_iridescence (factor `i`) mixes in the same terms with a
//! thin film's Fresnel ([`thin_film_fresnel`] at `n·ω`, `F_fd` over the
//! dielectric's f0 and `F_fm` over `b`) in place of Schlick's and of the
//! split sum, `rgb_mix(a, b, x) = (1 − max(x)) a + x b`:
//!
//! ```text
//! f       → mix(f, mix(rgb_mix(b/π, D Vis, F_fd), D Vis F_fm, m), i)
//! ambient → mix(ambient, o mix(rgb_mix(E(n) b, S, F_fd), S F_fm, m), i)
//! ```
//!
//! KHR_materials_diffuse_transmission (factor `dt`, colour `c`) replaces,
//! under what the specular transmission leaves of the diffuse (`1 − t`),
//! Lambert's `b/π clamp(n·d)` by `c/π clamp(−n·d)` and `E(n) b` by
//! `E(−n) c`, each attenuated through the volume's thickness.
//!
//! KHR_materials_sheen (colour `c_s`, roughness `r_s`) lays the Charlie lobe
//! over the rest and takes its energy from it (`E` the lobe's albedo,
//! [`sheen_albedo`]; `C` the environment filtered with the Charlie
//! distribution, and `B` the Khronos renderer's table for it,
//! [`sheen_ibl_brdf`]):
//!
//! ```text
//! c_l     → L_l π (c_s D_C V_S) cos + min(1 − max(c_s) E(n·ω), 1 − max(c_s) E(n·d)) c_l
//! ambient → (1 − max(c_s) E(n·ω)) ambient + o C(r, r_s) c_s B(n·ω, r_s)
//! ```
//!
//! where `c_l` is light `l`'s term through every layer beneath (the BRDF,
//! the film, the light through the surface): each light goes through the
//! layers in one loop, in the Khronos renderer's order (the base, the
//! film, diffuse and specular transmission, the sheen, the clearcoat), so
//! the sheen takes its energy from all of them.
//!
//! KHR_materials_anisotropy (strength `s`, grain `t`, `b = n × t`) replaces
//! `D Vis` by [`anisotropic_dv`] and looks `S` up about
//! [`anisotropic_bent_normal`].
//!
//! In a constant environment every white material returns it, rough or
//! smooth, metal or not: the compensation conserves energy.

use std::f32::consts::PI;

use glam::Vec3;

use super::equations::{Ambient, Light};

mod layers;

pub use layers::*;

/// The metallic–roughness material's values at one surface point, as the
/// CPU equations take them: a [`PbrMaterial`](super::PbrMaterial)'s
/// factors after its textures and vertex colour are applied (for an
/// untextured material, [`PbrSurface::of`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PbrSurface {
    /// Base colour `b` (factor × texture × COLOR_0), linear RGB.
    pub base_color: Vec3,
    /// Metallic `m`, 0..1.
    pub metallic: f32,
    /// Perceptual roughness `ρ`, 0..1 (`α = ρ²`).
    pub roughness: f32,
    /// Occlusion `o` (1: none).
    pub occlusion: f32,
    /// Emission `m_E`.
    pub emission: Vec3,
    /// The dielectric's reflectance at normal incidence `f0_d` (0.04;
    /// KHR_materials_ior and _specular change it).
    pub f0_dielectric: Vec3,
    /// The dielectric's specular weight (1; KHR_materials_specular's
    /// factor).
    pub specular_weight: f32,
    /// KHR_materials_clearcoat's layer, if any.
    pub clearcoat: Option<Clearcoat>,
    /// KHR_materials_transmission's light through the surface, if it
    /// transmits.
    pub transmission: Option<Transmission>,
    /// KHR_materials_iridescence's film: its factor, index and thickness
    /// (nm), if any.
    pub iridescence: Option<(f32, f32, f32)>,
    /// KHR_materials_anisotropy's strength and the grain's direction (the
    /// tangent turned by the rotation), if any.
    pub anisotropy: Option<(f32, Vec3)>,
    /// KHR_materials_diffuse_transmission's factor `dt` and colour `c`, if
    /// any (attenuated by [`PbrSurface::transmission`]'s volume,
    /// when it has one, over its thickness).
    pub diffuse_transmission: Option<(f32, Vec3)>,
    /// KHR_materials_sheen's colour and roughness, if any.
    pub sheen: Option<(Vec3, f32)>,
}

impl PbrSurface {
    /// The values of an untextured `material` (white vertex colour): base
    /// colour, metallic, roughness, emission and the dielectric's `f0` and
    /// specular weight; the layers' extensions are not carried over.
    pub fn of(material: &super::PbrMaterial) -> Self {
        PbrSurface {
            emission: material.emissive,
            f0_dielectric: material.f0_dielectric(),
            specular_weight: material.specular,
            ..PbrSurface::new(
                material.base_color.truncate(),
                material.metallic,
                material.roughness,
            )
        }
    }

    /// A material of base colour `b`, metallic `m` and roughness `ρ`,
    /// without occlusion or emission.
    pub fn new(base_color: Vec3, metallic: f32, roughness: f32) -> Self {
        PbrSurface {
            base_color,
            metallic,
            roughness,
            occlusion: 1.0,
            emission: Vec3::ZERO,
            f0_dielectric: Vec3::splat(0.04),
            specular_weight: 1.0,
            clearcoat: None,
            transmission: None,
            iridescence: None,
            anisotropy: None,
            diffuse_transmission: None,
            sheen: None,
        }
    }
}

/// The Smith joint visibility term `Vis` of docs/lighting.md at `n·l`, `n·v`.
pub fn visibility(n_l: f32, n_v: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let gl = n_l.abs() + (a2 + (1.0 - a2) * n_l * n_l).sqrt();
    let gv = n_v.abs() + (a2 + (1.0 - a2) * n_v * n_v).sqrt();
    1.0 / (gl * gv)
}

/// The Trowbridge–Reitz (GGX) distribution `D` at `n·h`.
pub fn ggx(n_h: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let t = n_h * n_h * (a2 - 1.0) + 1.0;
    a2 / (PI * t * t).max(1e-12)
}

/// Schlick's Fresnel `F(f0, x) = f0 + (1 − f0) (1 − x)^5`.
pub fn schlick(f0: Vec3, x: f32) -> Vec3 {
    f0 + (Vec3::ONE - f0) * (1.0 - x).clamp(0.0, 1.0).powi(5)
}

/// The BRDF `f` of the module docs for unit `n`, `d` (toward the light)
/// and `w` (toward the eye): the dielectric and the metal mixed by `m`.
pub fn brdf(n: Vec3, d: Vec3, w: Vec3, m: &PbrSurface) -> Vec3 {
    let alpha = m.roughness * m.roughness;
    let h = (d + w).normalize();
    let v_h = w.dot(h).abs();
    let dv = ggx(n.dot(h), alpha) * visibility(n.dot(d), n.dot(w), alpha);
    let (f0, sw) = (m.f0_dielectric * m.specular_weight, m.specular_weight);
    let fd = f0 + (Vec3::splat(sw) - f0) * (1.0 - v_h).clamp(0.0, 1.0).powi(5);
    let dielectric = (Vec3::ONE - fd) * m.base_color / PI + fd * dv;
    let metal = schlick(m.base_color, v_h) * dv;
    dielectric.lerp(metal, m.metallic)
}

/// `F_ibl(f0)` of the module docs: the split sum `(A, B)` at `n·ω`
/// (`n_w`) and roughness `ρ` with multiple-scattering compensation, for
/// specular weight `sw` (1 but for KHR_materials_specular's dielectric).
pub fn ibl_fresnel(f0: Vec3, sw: f32, n_w: f32, roughness: f32, (a, b): (f32, f32)) -> Vec3 {
    let k_s =
        f0 + ((Vec3::splat(1.0 - roughness)).max(f0) - f0) * (1.0 - n_w).clamp(0.0, 1.0).powi(5);
    let fss_ess = sw * (k_s * a + Vec3::splat(b));
    let e_ms = 1.0 - (a + b);
    let f_avg = sw * (f0 + (Vec3::ONE - f0) / 21.0);
    let fms_ems = e_ms * fss_ess * f_avg / (Vec3::ONE - f_avg * e_ms);
    fss_ess + fms_ems
}

/// The ambient term of the module docs: `e` the ambient model at the
/// normal (`E(n)`), `s` the prefiltered environment at the reflection
/// (`S(r, ρ)`), `ab` the split-sum table at `n·ω` (`n_w`).
pub fn ambient_pbr(m: &PbrSurface, e: Vec3, s: Vec3, n_w: f32, ab: (f32, f32)) -> Vec3 {
    let fd = ibl_fresnel(m.f0_dielectric, m.specular_weight, n_w, m.roughness, ab);
    let fm = ibl_fresnel(m.base_color, 1.0, n_w, m.roughness, ab);
    let dielectric = (e * m.base_color) * (Vec3::ONE - fd) + s * fd;
    let metal = fm * s;
    m.occlusion * dielectric.lerp(metal, m.metallic)
}

/// The base-2 radical inverse of `i` (Hammersley's second coordinate).
pub fn radical_inverse(i: u32) -> f32 {
    let mut r = 0.0f32;
    let mut f = 0.5f32;
    let mut n = i;
    while n != 0 {
        if n & 1 == 1 {
            r += f;
        }
        f *= 0.5;
        n >>= 1;
    }
    r
}

/// The split-sum table `(A, B)` at `n·v` and roughness `ρ`: the
/// environment's specular is `S (f0 A + B)`. Integrated over `samples`
/// GGX-importance-sampled half vectors (Hammersley points), with
/// `Vis` as in the BRDF.
pub fn split_sum(n_v: f32, roughness: f32, samples: u32) -> (f32, f32) {
    let alpha = roughness * roughness;
    let n_v = n_v.max(1e-4);
    let v = Vec3::new((1.0 - n_v * n_v).max(0.0).sqrt(), 0.0, n_v);
    let (mut a, mut b) = (0.0f32, 0.0f32);
    for i in 0..samples {
        let (u1, u2) = ((i as f32 + 0.5) / samples as f32, radical_inverse(i));
        let phi = 2.0 * PI * u2;
        let cos_t = ((1.0 - u1) / (1.0 + (alpha * alpha - 1.0) * u1))
            .max(0.0)
            .sqrt();
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        let h = Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t);
        let l = 2.0 * v.dot(h) * h - v;
        let (n_l, n_h, v_h) = (l.z, h.z, v.dot(h).max(0.0));
        if n_l > 0.0 {
            // F D Vis n·l over the pdf D n·h / (4 v·h).
            let g = visibility(n_l, n_v, alpha) * 4.0 * v_h * n_l / n_h.max(1e-6);
            let fc = (1.0 - v_h).powi(5);
            a += (1.0 - fc) * g;
            b += fc * g;
        }
    }
    (a / samples as f32, b / samples as f32)
}

/// The samples per texel of the split-sum table, on the GPU and here.
pub const SPLIT_SUM_SAMPLES: u32 = 256;

/// The prefiltered environment `S(r, ρ)` at direction `n` (= v = r), as
/// `prefilter.comp` computes it: `env` over `samples` GGX-importance-
/// sampled half vectors (Hammersley points) of roughness `ρ`, each light
/// direction `l = reflect(−n, h)` weighted by `n·l`; `ρ = 0`: `env(n)`.
pub fn prefiltered(env: impl Fn(Vec3) -> Vec3, n: Vec3, roughness: f32, samples: u32) -> Vec3 {
    let n = n.normalize();
    if roughness <= 0.0 {
        return env(n);
    }
    let alpha = roughness * roughness;
    let up = if n.y.abs() < 0.999 { Vec3::Y } else { Vec3::X };
    let tx = up.cross(n).normalize();
    let ty = n.cross(tx);
    let (mut sum, mut weight) = (Vec3::ZERO, 0.0);
    for i in 0..samples {
        let u1 = (i as f32 + 0.5) / samples as f32;
        let phi = 2.0 * PI * radical_inverse(i);
        let cos_t = ((1.0 - u1) / (1.0 + (alpha * alpha - 1.0) * u1))
            .max(0.0)
            .sqrt();
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        let h = tx * (sin_t * phi.cos()) + ty * (sin_t * phi.sin()) + n * cos_t;
        let l = 2.0 * n.dot(h) * h - n;
        let nl = n.dot(l);
        if nl > 0.0 {
            sum += env(l) * nl;
            weight += nl;
        }
    }
    sum / weight.max(1e-6)
}

/// The whole equation at `x` with unit normal `n`, seen from `eye`, with
/// `S` the ambient model at `r` (no environment image) and `(A, B)` from
/// [`split_sum`]. Returns the clamped colour.
pub fn shade_pbr(
    x: Vec3,
    n: Vec3,
    eye: Vec3,
    lights: &[Light],
    m: &PbrSurface,
    ambient: &Ambient,
) -> Vec3 {
    shade_pbr_over(x, n, eye, lights, m, ambient, Vec3::ZERO)
}

/// [`shade_pbr`] for a surface in front of `behind` (the radiance of the
/// scene drawn before it where the ray through the surface leaves it,
/// [`Transmission::ray`]: the pixel itself for a thin wall, which
/// KHR_materials_transmission sees through).
pub fn shade_pbr_over(
    x: Vec3,
    n: Vec3,
    eye: Vec3,
    lights: &[Light],
    m: &PbrSurface,
    ambient: &Ambient,
    behind: Vec3,
) -> Vec3 {
    let n = n.normalize();
    let w = (eye - x).normalize();
    let mut sum = Vec3::ZERO;
    let mut coat = Vec3::ZERO;
    let n_w = n.dot(w).clamp(0.0, 1.0);
    let film = m.iridescence.map(|(factor, ior, thickness)| {
        let fd = thin_film_fresnel(1.0, ior, n_w, thickness, m.f0_dielectric);
        let fm = thin_film_fresnel(1.0, ior, n_w, thickness, m.base_color);
        (factor, fd, fm)
    });
    for light in lights {
        let (through, coated) = light_through_layers(light, (x, n, w), m, film);
        sum += through;
        coat += coated;
    }
    let bent = match m.anisotropy {
        Some((s, t)) => anisotropic_bent_normal(n, w, m.roughness, s, n.cross(t)),
        None => n,
    };
    let r = 2.0 * n * n.dot(w) - w;
    let r_bent = 2.0 * bent * bent.dot(w) - w;
    let ab = split_sum(n_w, m.roughness, SPLIT_SUM_SAMPLES);
    let mut env = ambient_pbr(m, ambient.at(n), ambient.at(r_bent), n_w, ab);
    if let Some((factor, fd, fm)) = film {
        let s = ambient.at(r);
        let filmed =
            m.occlusion * rgb_mix(ambient.at(n) * m.base_color, s, fd).lerp(s * fm, m.metallic);
        env = env.lerp(filmed, factor);
    }
    if let Some((dt, c)) = m.diffuse_transmission {
        let t = m.transmission.map_or(0.0, |tr| tr.factor);
        let fd = ibl_fresnel(m.f0_dielectric, m.specular_weight, n_w, m.roughness, ab);
        let behind = ambient.at(-n) * c;
        let behind = m
            .transmission
            .map_or(behind, |tr| tr.attenuate(behind, tr.thickness));
        env += (1.0 - t)
            * m.occlusion
            * (1.0 - m.metallic)
            * (Vec3::ONE - fd)
            * dt
            * (behind - ambient.at(n) * m.base_color);
    }
    if let Some(tr) = &m.transmission {
        let (b, t) = (m.base_color, tr.factor);
        let behind = tr.attenuate(behind, tr.ray(n, w).length());
        let through = (Vec3::ONE - (m.f0_dielectric * ab.0 + Vec3::splat(ab.1))) * behind * b;
        let fd = ibl_fresnel(m.f0_dielectric, m.specular_weight, n_w, m.roughness, ab);
        env +=
            m.occlusion * (1.0 - m.metallic) * (Vec3::ONE - fd) * t * (through - ambient.at(n) * b);
    }
    if let Some((color, r_s)) = m.sheen {
        let c_max = color.max_element();
        // The light it reflects: the Charlie-filtered environment (here
        // the ambient model at the reflection) times the Khronos
        // renderer's table for it.
        let e = sheen_albedo_lookup(n_w, r_s);
        let brdf = sheen_ibl_lookup(n_w, r_s);
        env = env * (1.0 - c_max * e) + m.occlusion * ambient.at(r) * color * brdf;
    }
    let mut emission = m.emission;
    if let Some(c) = &m.clearcoat {
        // The layer's normal is the geometric one (no clearcoat normal
        // texture here); without an environment image S is the ambient
        // model at the reflection.
        let k = c.weight(n_w);
        sum = sum.lerp(coat, k);
        env = env.lerp(m.occlusion * ambient.at(r), k);
        emission *= 1.0 - k;
    }
    (sum + env + emission).clamp(Vec3::ZERO, Vec3::ONE)
}

/// One light's term through every layer of `m` (at `x`, normal `n`, toward
/// `w`), as the Khronos renderer sums it: the BRDF (or the anisotropic
/// one), the film mixed in, the light through the surface, the sheen over
/// all of them; and the clearcoat's own lobe, mixed over the sum later.
fn light_through_layers(
    light: &Light,
    (x, n, w): (Vec3, Vec3, Vec3),
    m: &PbrSurface,
    film: Option<(f32, Vec3, Vec3)>,
) -> (Vec3, Vec3) {
    let n_w = n.dot(w).clamp(0.0, 1.0);
    let (d, l) = light.at(x);
    let mut f = brdf(n, d, w, m);
    if let Some((s, t)) = m.anisotropy {
        let alpha = m.roughness * m.roughness;
        let h = (d + w).normalize();
        let v_h = w.dot(h).abs();
        let dv = anisotropic_dv(n, d, w, (t, n.cross(t)), alpha, s);
        let (f0, sw) = (m.f0_dielectric * m.specular_weight, m.specular_weight);
        let fd = f0 + (Vec3::splat(sw) - f0) * (1.0 - v_h).clamp(0.0, 1.0).powi(5);
        let dielectric = (Vec3::ONE - fd) * m.base_color / PI + fd * dv;
        f = dielectric.lerp(schlick(m.base_color, v_h) * dv, m.metallic);
    }
    if let Some((factor, fd, fm)) = film {
        let alpha = m.roughness * m.roughness;
        let h = (d + w).normalize();
        let dv = Vec3::splat(ggx(n.dot(h), alpha) * visibility(n.dot(d), n.dot(w), alpha));
        let filmed = rgb_mix(m.base_color / PI, dv, fd).lerp(dv * fm, m.metallic);
        f = f.lerp(filmed, factor);
    }
    // This light through every layer, as the Khronos renderer sums it.
    let mut light_sum = l * PI * f * n.dot(d).clamp(0.0, 1.0);
    let coat = m
        .clearcoat
        .as_ref()
        .map_or(Vec3::ZERO, |c| l * c.direct(n, d, w));
    if let Some((dt, c)) = m.diffuse_transmission {
        let t = m.transmission.map_or(0.0, |tr| tr.factor);
        let h = (d + w).normalize();
        let (f0, sw) = (m.f0_dielectric * m.specular_weight, m.specular_weight);
        let fd = f0 + (Vec3::splat(sw) - f0) * (1.0 - w.dot(h).abs()).clamp(0.0, 1.0).powi(5);
        let behind = c / PI * (-n).dot(d).clamp(0.0, 1.0);
        let behind = m
            .transmission
            .map_or(behind, |tr| tr.attenuate(behind, tr.thickness));
        let lambert = m.base_color / PI * n.dot(d).clamp(0.0, 1.0);
        light_sum +=
            l * (1.0 - t) * PI * (1.0 - m.metallic) * (Vec3::ONE - fd) * dt * (behind - lambert);
    }
    if let Some(tr) = &m.transmission {
        let to_light = match light {
            Light::Directional { .. } => d,
            Light::Point { position, .. } | Light::Spot { position, .. } => *position - x,
        };
        light_sum += l * through_direct(n, to_light, w, m, tr);
    }
    if let Some((color, r_s)) = m.sheen {
        // KHR_materials_sheen over the layers beneath, its energy taken
        // from them.
        let c_max = color.max_element();
        let (n_l, h) = (n.dot(d).clamp(0.0, 1.0), (d + w).normalize());
        let lobe = color * charlie(r_s, n.dot(h).clamp(0.0, 1.0)) * sheen_visibility(n_l, n_w, r_s);
        let scaling = (1.0 - c_max * sheen_albedo_lookup(n_w, r_s))
            .min(1.0 - c_max * sheen_albedo_lookup(n_l, r_s));
        light_sum = l * PI * lobe * n_l + light_sum * scaling;
    }
    (light_sum, coat)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_of_a_smooth_surface_seen_head_on_is_one_and_zero() {
        let (a, b) = split_sum(1.0, 0.0, 1024);
        assert!((a - 1.0).abs() < 1e-3 && b.abs() < 1e-3, "{a} {b}");
    }

    #[test]
    fn spec_checks_in_a_constant_environment() {
        let c = Vec3::new(0.5, 0.6, 0.7);
        let env = Ambient::Constant(c);
        let eye = Vec3::new(0.0, 0.0, 10.0);
        // A smooth metal seen along its normal returns b c.
        let metal = PbrSurface::new(Vec3::new(0.9, 0.6, 0.3), 1.0, 0.0);
        let got = shade_pbr(Vec3::ZERO, Vec3::Z, eye, &[], &metal, &env);
        assert!(
            (got - metal.base_color * c).abs().max_element() < 2e-3,
            "{got}"
        );
        // White furnace: every white material returns c, whatever its
        // roughness, metallic or viewing angle.
        for (metallic, roughness) in [(0.0, 1.0), (1.0, 1.0), (0.0, 0.5), (1.0, 0.5), (0.5, 0.3)] {
            let white = PbrSurface::new(Vec3::ONE, metallic, roughness);
            for x in [Vec3::ZERO, Vec3::new(8.0, 0.0, 1.0)] {
                let got = shade_pbr(x, Vec3::Z, eye, &[], &white, &env);
                assert!(
                    (got - c).abs().max_element() < 2e-3,
                    "m {metallic} rho {roughness} at {x}: {got}"
                );
            }
        }
    }

    #[test]
    fn a_white_rough_non_metal_facing_a_white_light_gives_about_one() {
        let white = PbrSurface::new(Vec3::ONE, 0.0, 1.0);
        let light = Light::Directional {
            toward: Vec3::Z,
            color: Vec3::ONE,
        };
        let eye = Vec3::new(0.0, 0.0, 10.0);
        let got = shade_pbr(
            Vec3::ZERO,
            Vec3::Z,
            eye,
            &[light],
            &white,
            &Ambient::Constant(Vec3::ZERO),
        );
        assert!((got.x - 1.0).abs() < 0.1, "{got}");
    }
}
