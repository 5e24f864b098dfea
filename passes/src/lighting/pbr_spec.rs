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
//! [`sheen_albedo`]):
//!
//! ```text
//! L_l π f cos → L_l π (c_s D_C V_S) cos + min(1 − max(c_s) E(n·ω), 1 − max(c_s) E(n·d)) L_l π f cos
//! ambient     → (1 − max(c_s) E(n·ω)) ambient + o S(r, r_s) c_s E(n·ω)
//! ```
//!
//! KHR_materials_anisotropy (strength `s`, grain `t`, `b = n × t`) replaces
//! `D Vis` by [`anisotropic_dv`] and looks `S` up about
//! [`anisotropic_bent_normal`].
//!
//! In a constant environment every white material returns it, rough or
//! smooth, metal or not: the compensation conserves energy.

use std::f32::consts::PI;

use glam::Vec3;

use super::spec::{Ambient, Light};

/// A metallic–roughness material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetallicRoughness {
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
    /// any (attenuated by [`MetallicRoughness::transmission`]'s volume,
    /// when it has one, over its thickness).
    pub diffuse_transmission: Option<(f32, Vec3)>,
    /// KHR_materials_sheen's colour and roughness, if any.
    pub sheen: Option<(Vec3, f32)>,
}

/// The Charlie distribution of KHR_materials_sheen (Estevez and Kulla) at
/// `n·h`, sheen roughness `r` (`α = r²`).
pub fn charlie(r: f32, n_h: f32) -> f32 {
    let alpha = r.max(1e-6) * r.max(1e-6);
    let inv = 1.0 / alpha;
    let sin2 = (1.0 - n_h * n_h).max(0.0);
    (2.0 + inv) * sin2.powf(inv * 0.5) / (2.0 * PI)
}

fn lambda_sheen_fit(x: f32, alpha: f32) -> f32 {
    let t = (1.0 - alpha) * (1.0 - alpha);
    let mix = |a: f32, b: f32| a + (b - a) * t;
    let (a, b, c) = (
        mix(21.5473, 25.3245),
        mix(3.82987, 3.32435),
        mix(0.19823, 0.16801),
    );
    let (d, e) = (mix(-1.97760, -1.27393), mix(-4.32054, -4.85967));
    a / (1.0 + b * x.powf(c)) + d * x + e
}

fn lambda_sheen(cos: f32, alpha: f32) -> f32 {
    if cos.abs() < 0.5 {
        lambda_sheen_fit(cos, alpha).exp()
    } else {
        (2.0 * lambda_sheen_fit(0.5, alpha) - lambda_sheen_fit(1.0 - cos, alpha)).exp()
    }
}

/// KHR_materials_sheen's visibility (the Khronos renderer's, Estevez and
/// Kulla's fitted Λ) at `n·l`, `n·v`, sheen roughness `r`.
pub fn sheen_visibility(n_l: f32, n_v: f32, r: f32) -> f32 {
    let alpha = r.max(1e-6) * r.max(1e-6);
    let denominator =
        (1.0 + lambda_sheen(n_v, alpha) + lambda_sheen(n_l, alpha)) * (4.0 * n_v * n_l);
    if denominator > 0.0 {
        (1.0 / denominator).clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// The sheen lobe's directional albedo `E(n·v, r) = ∫ D V (n·l) dω` (a
/// white sheen): what KHR_materials_sheen's energy scaling
/// `1 − max(c) E` takes from the layers under it, integrated by the
/// midpoint rule.
pub fn sheen_albedo(n_v: f32, r: f32) -> f32 {
    let (steps_t, steps_p) = (32, 32);
    let n_v = n_v.clamp(1e-4, 1.0);
    let v = Vec3::new((1.0 - n_v * n_v).sqrt(), 0.0, n_v);
    let mut sum = 0.0;
    for i in 0..steps_t {
        let theta = (i as f32 + 0.5) / steps_t as f32 * PI / 2.0;
        let (st, ct) = theta.sin_cos();
        for j in 0..steps_p {
            // Half the circle, doubled: the lobe is symmetric about the
            // plane of v and n.
            let phi = (j as f32 + 0.5) / steps_p as f32 * PI;
            let l = Vec3::new(st * phi.cos(), st * phi.sin(), ct);
            let h = (l + v).normalize();
            let f = charlie(r, h.z) * sheen_visibility(ct, n_v, r) * ct;
            sum += f * st;
        }
    }
    sum * 2.0 * (PI / 2.0 / steps_t as f32) * (PI / steps_p as f32)
}

/// Texels of the sheen albedo table along `n·v` and along sheen roughness.
pub const SHEEN_TABLE_SIZE: usize = 32;

/// [`sheen_albedo`] at texel centres `(i, j)` ↦ `(n·v, r) = (i, j) / (N − 1)`,
/// row by row (`r` down), computed once a process.
pub fn sheen_albedo_table() -> &'static [f32] {
    static TABLE: std::sync::OnceLock<Vec<f32>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let n = SHEEN_TABLE_SIZE;
        let at = |k: usize| k as f32 / (n - 1) as f32;
        (0..n * n)
            .map(|k| sheen_albedo(at(k % n), at(k / n)))
            .collect()
    })
}

/// The sheen albedo table read as a GPU reads it, bilinearly between
/// texel centres: what the shaders see.
pub fn sheen_albedo_lookup(n_v: f32, r: f32) -> f32 {
    let n = SHEEN_TABLE_SIZE;
    let t = sheen_albedo_table();
    let coord = |x: f32| {
        let f = x.clamp(0.0, 1.0) * (n - 1) as f32;
        let i = (f.floor() as usize).min(n - 2);
        (i, f - i as f32)
    };
    let ((i, fx), (j, fy)) = (coord(n_v), coord(r));
    let at = |i: usize, j: usize| t[j * n + i];
    let top = at(i, j) + (at(i + 1, j) - at(i, j)) * fx;
    let bottom = at(i, j + 1) + (at(i + 1, j + 1) - at(i, j + 1)) * fx;
    top + (bottom - top) * fy
}

/// KHR_materials_anisotropy's `D Vis` (the Khronos renderer's): GGX
/// stretched along the grain `t` (roughness `mix(α, 1, s²)`), `α` across
/// it (`b`).
pub fn anisotropic_dv(n: Vec3, d: Vec3, w: Vec3, (t, b): (Vec3, Vec3), alpha: f32, s: f32) -> f32 {
    let h = (d + w).normalize();
    let at = alpha + (1.0 - alpha) * s * s;
    let ab = alpha.clamp(0.001, 1.0);
    let nl = n.dot(d).clamp(0.0, 1.0);
    let nh = n.dot(h).clamp(0.001, 1.0);
    let nv = n.dot(w);
    let a2 = at * ab;
    let f = Vec3::new(ab * t.dot(h), at * b.dot(h), a2 * nh);
    let w2 = a2 / f.dot(f);
    let dist = a2 * w2 * w2 / PI;
    let gv = nl * Vec3::new(at * t.dot(w), ab * b.dot(w), nv).length();
    let gl = nv * Vec3::new(at * t.dot(d), ab * b.dot(d), nl).length();
    (0.5 / (gv + gl)).clamp(0.0, 1.0) * dist
}

/// KHR_materials_anisotropy's bent normal, about which the image-based
/// specular light is looked up: `n` leaned toward the normal of the grain
/// plane (across it, `b`) as the lobe stretches.
pub fn anisotropic_bent_normal(n: Vec3, w: Vec3, roughness: f32, s: f32, b: Vec3) -> Vec3 {
    let grain_normal = b.cross(w).cross(b);
    let bend = (1.0 - s * (1.0 - roughness)).powi(4);
    grain_normal.lerp(n, bend).normalize()
}

/// KHR_materials_iridescence's Fresnel of a thin film (index `film_ior`,
/// `thickness` nm) over a base of reflectance `base_f0`, seen at cosine
/// `cos1` from outside index `outside_ior`: Belcour and Barla's Airy sum
/// to second order against the CIE sensitivities, in linear Rec. 709, as
/// the Khronos glTF Sample Renderer evaluates it.
pub fn thin_film_fresnel(
    outside_ior: f32,
    film_ior: f32,
    cos1: f32,
    thickness: f32,
    base_f0: Vec3,
) -> Vec3 {
    let sq = |x: f32| x * x;
    let t = (thickness / 0.03).clamp(0.0, 1.0);
    let eta = outside_ior + (film_ior - outside_ior) * t * t * (3.0 - 2.0 * t);
    let cos2_sq = 1.0 - sq(outside_ior / eta) * (1.0 - sq(cos1));
    if cos2_sq < 0.0 {
        return Vec3::ONE;
    }
    let cos2 = cos2_sq.sqrt();
    let r12 = schlick(
        Vec3::splat(sq((eta - outside_ior) / (eta + outside_ior))),
        cos1,
    )
    .x;
    let t121 = 1.0 - r12;
    let phi12 = if eta < outside_ior { PI } else { 0.0 };
    let phi21 = PI - phi12;
    let f0 = base_f0.clamp(Vec3::ZERO, Vec3::splat(0.9999));
    let s = Vec3::new(f0.x.sqrt(), f0.y.sqrt(), f0.z.sqrt());
    let base_ior = (Vec3::ONE + s) / (Vec3::ONE - s);
    let r1 = (base_ior - Vec3::splat(eta)) / (base_ior + Vec3::splat(eta));
    let r23 = schlick(r1 * r1, cos2);
    let shift = |x: f32| if x < eta { PI } else { 0.0 };
    let phi23 = Vec3::new(shift(base_ior.x), shift(base_ior.y), shift(base_ior.z));
    let opd = 2.0 * eta * thickness * cos2;
    let phi = Vec3::splat(phi21) + phi23;
    let r123 = (r12 * r23).clamp(Vec3::splat(1e-5), Vec3::splat(0.9999));
    let r = Vec3::new(r123.x.sqrt(), r123.y.sqrt(), r123.z.sqrt());
    let rs = sq(t121) * r23 / (Vec3::ONE - r123);
    let mut sum = Vec3::splat(r12) + rs;
    let mut cm = rs - Vec3::splat(t121);
    for m in 1..=2 {
        cm *= r;
        sum += cm * 2.0 * film_sensitivity(m as f32 * opd, m as f32 * phi);
    }
    sum.max(Vec3::ZERO)
}

/// The CIE sensitivities' Fourier transform at optical path difference
/// `opd` (nm) and phase `shift`, in linear Rec. 709.
fn film_sensitivity(opd: f32, shift: Vec3) -> Vec3 {
    let phase = 2.0 * PI * opd * 1.0e-9;
    let val = Vec3::new(5.4856e-13, 4.4201e-13, 5.2481e-13);
    let pos = Vec3::new(1.6810e+06, 1.7953e+06, 2.2084e+06);
    let var = Vec3::new(4.3278e+09, 9.3046e+09, 6.6121e+09);
    let each = |k: usize| {
        val[k]
            * (2.0 * PI * var[k]).sqrt()
            * (pos[k] * phase + shift[k]).cos()
            * (-phase * phase * var[k]).exp()
    };
    let mut xyz = Vec3::new(each(0), each(1), each(2));
    xyz.x += 9.7470e-14
        * (2.0 * PI * 4.5282e+09f32).sqrt()
        * (2.2399e+06 * phase + shift.x).cos()
        * (-4.5282e+09 * phase * phase).exp();
    xyz /= 1.0685e-7;
    glam::Mat3::from_cols_array(&[
        3.2404542, -0.969_266, 0.0556434, -1.5371385, 1.8760108, -0.2040259, -0.4985314, 0.041_556,
        1.0572252,
    ]) * xyz
}

/// `(1 − max(x)) base + x layer`: a mix by a colour.
fn rgb_mix(base: Vec3, layer: Vec3, x: Vec3) -> Vec3 {
    (1.0 - x.max_element()) * base + x * layer
}

/// KHR_materials_transmission (with KHR_materials_volume's volume, if
/// thick) as the Khronos renderer draws it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transmission {
    /// `transmissionFactor` `t`.
    pub factor: f32,
    /// The index of refraction (KHR_materials_ior).
    pub ior: f32,
    /// KHR_materials_volume's thickness in world units (0: a thin wall).
    pub thickness: f32,
    /// KHR_materials_volume's attenuation distance (infinite: none).
    pub attenuation_distance: f32,
    /// KHR_materials_volume's attenuation colour.
    pub attenuation_color: Vec3,
}

impl Transmission {
    /// A thin wall transmitting `factor` at index `ior`.
    pub fn thin(factor: f32, ior: f32) -> Self {
        Transmission {
            factor,
            ior,
            thickness: 0.0,
            attenuation_distance: f32::INFINITY,
            attenuation_color: Vec3::ONE,
        }
    }

    /// The ray through the volume from the surface point seen along `w`
    /// with normal `n`: `normalize(refract(−ω, n, 1/ior)) · thickness`.
    pub fn ray(&self, n: Vec3, w: Vec3) -> Vec3 {
        if self.thickness <= 0.0 {
            return Vec3::ZERO;
        }
        (-w).refract(n, 1.0 / self.ior).normalize_or_zero() * self.thickness
    }

    /// `radiance` after `distance` through the volume (Beer's law:
    /// `c^(d / attenuation distance)`).
    pub fn attenuate(&self, radiance: Vec3, distance: f32) -> Vec3 {
        if !self.attenuation_distance.is_finite() {
            return radiance;
        }
        radiance
            * self
                .attenuation_color
                .max(Vec3::splat(1e-6))
                .powf(distance / self.attenuation_distance)
    }
}

/// KHR_materials_clearcoat's layer: a white GGX lobe over the material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearcoat {
    /// `clearcoatFactor` `c` (× `clearcoatTexture`'s R).
    pub factor: f32,
    /// `clearcoatRoughnessFactor` `ρ_c` (× `clearcoatRoughnessTexture`'s G).
    pub roughness: f32,
    /// Its reflectance at normal incidence, `((ior − 1)/(ior + 1))²`.
    pub f0: f32,
}

impl Clearcoat {
    /// `c F_c`: how much of the layer shows at `n_c·ω` = `n_w`.
    pub fn weight(&self, n_w: f32) -> f32 {
        self.factor * schlick(Vec3::splat(self.f0), n_w).x
    }

    /// The layer's direct light for one light: `π D_c Vis_c clamp(n_c·d)`
    /// per unit of `L_l`.
    pub fn direct(&self, n: Vec3, d: Vec3, w: Vec3) -> f32 {
        let alpha = self.roughness * self.roughness;
        let h = (d + w).normalize();
        PI * ggx(n.dot(h), alpha) * visibility(n.dot(d), n.dot(w), alpha) * n.dot(d).clamp(0.0, 1.0)
    }
}

impl MetallicRoughness {
    /// A material of base colour `b`, metallic `m` and roughness `ρ`,
    /// without occlusion or emission.
    pub fn new(base_color: Vec3, metallic: f32, roughness: f32) -> Self {
        MetallicRoughness {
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

/// The Smith joint visibility term `Vis` of SPEC.md at `n·l`, `n·v`.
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
pub fn brdf(n: Vec3, d: Vec3, w: Vec3, m: &MetallicRoughness) -> Vec3 {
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

/// KHR_materials_transmission's roughness through a surface of `ior`.
pub fn through_roughness(roughness: f32, ior: f32) -> f32 {
    roughness * (ior * 2.0 - 2.0).clamp(0.0, 1.0)
}

/// How one light's `L_l π f clamp(n·d)` changes, per unit of `L_l`, when
/// `t` of the dielectric's diffuse is light through the surface (the
/// module docs): `to_light` is the vector from the point to a point
/// light, or the unit vector toward a directional one; the light is seen
/// from where the ray through the volume leaves it, attenuated along it.
pub fn through_direct(
    n: Vec3,
    to_light: Vec3,
    w: Vec3,
    m: &MetallicRoughness,
    tr: &Transmission,
) -> Vec3 {
    let d = to_light.normalize();
    let h = (d + w).normalize();
    let (f0, sw) = (m.f0_dielectric * m.specular_weight, m.specular_weight);
    let fd = f0 + (Vec3::splat(sw) - f0) * (1.0 - w.dot(h).abs()).clamp(0.0, 1.0).powi(5);
    let ray = tr.ray(n, w);
    let dt = (to_light - ray).normalize();
    let mirrored = (dt - 2.0 * n * dt.dot(n)).normalize();
    let hm = (mirrored + w).normalize();
    let at = through_roughness(m.roughness * m.roughness, tr.ior);
    let dv = ggx(n.dot(hm).clamp(0.0, 1.0), at)
        * visibility(
            n.dot(mirrored).clamp(0.0, 1.0),
            n.dot(w).clamp(0.0, 1.0),
            at,
        );
    let b = m.base_color;
    let through = tr.attenuate(
        (Vec3::ONE - schlick(m.f0_dielectric, w.dot(hm).clamp(0.0, 1.0))) * b * dv,
        ray.length(),
    );
    let lambert = b / PI * n.dot(d).clamp(0.0, 1.0);
    PI * (1.0 - m.metallic) * (Vec3::ONE - fd) * tr.factor * (through - lambert)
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
pub fn ambient_pbr(m: &MetallicRoughness, e: Vec3, s: Vec3, n_w: f32, ab: (f32, f32)) -> Vec3 {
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
    m: &MetallicRoughness,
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
    m: &MetallicRoughness,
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
        sum += l * PI * f * n.dot(d).clamp(0.0, 1.0);
        if let Some(c) = &m.clearcoat {
            coat += l * c.direct(n, d, w);
        }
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
            sum += l
                * (1.0 - t)
                * PI
                * (1.0 - m.metallic)
                * (Vec3::ONE - fd)
                * dt
                * (behind - lambert);
        }
        if let Some(tr) = &m.transmission {
            let to_light = match light {
                Light::Directional { .. } => d,
                Light::Point { position, .. } | Light::Spot { position, .. } => *position - x,
            };
            sum += l * through_direct(n, to_light, w, m, tr);
        }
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
        // KHR_materials_sheen over the rest, its energy taken from it.
        let c_max = color.max_element();
        for light in lights {
            let (d, l) = light.at(x);
            let (n_l, h) = (n.dot(d).clamp(0.0, 1.0), (d + w).normalize());
            let lobe =
                color * charlie(r_s, n.dot(h).clamp(0.0, 1.0)) * sheen_visibility(n_l, n_w, r_s);
            let scaling = (1.0 - c_max * sheen_albedo_lookup(n_w, r_s))
                .min(1.0 - c_max * sheen_albedo_lookup(n_l, r_s));
            let base = l * PI * brdf(n, d, w, m) * n_l;
            sum += l * PI * lobe * n_l + (scaling - 1.0) * base;
        }
        let e = sheen_albedo_lookup(n_w, r_s);
        env = env * (1.0 - c_max * e) + m.occlusion * ambient.at(r) * color * e;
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
        let metal = MetallicRoughness::new(Vec3::new(0.9, 0.6, 0.3), 1.0, 0.0);
        let got = shade_pbr(Vec3::ZERO, Vec3::Z, eye, &[], &metal, &env);
        assert!(
            (got - metal.base_color * c).abs().max_element() < 2e-3,
            "{got}"
        );
        // White furnace: every white material returns c, whatever its
        // roughness, metallic or viewing angle.
        for (metallic, roughness) in [(0.0, 1.0), (1.0, 1.0), (0.0, 0.5), (1.0, 0.5), (0.5, 0.3)] {
            let white = MetallicRoughness::new(Vec3::ONE, metallic, roughness);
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
        let white = MetallicRoughness::new(Vec3::ONE, 0.0, 1.0);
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
