//! The KHR_materials extensions' lobes on the CPU, as the Khronos glTF
//! Sample Renderer evaluates them (the module docs of [`super`] write the
//! layering): KHR_materials_sheen's Charlie lobe and its albedo table,
//! KHR_materials_anisotropy's stretched GGX, KHR_materials_iridescence's
//! thin-film Fresnel, KHR_materials_transmission's light through the surface
//! (with KHR_materials_volume), and KHR_materials_clearcoat's layer.

use std::f32::consts::PI;

use glam::Vec3;

use super::{ggx, radical_inverse, schlick, visibility, PbrSurface};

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
    TABLE.get_or_init(|| at_texel_centres(sheen_albedo))
}

/// `f(n·v, r)` at a [`SHEEN_TABLE_SIZE`]² table's texel centres `(i, j)` ↦
/// `(i, j) / (N − 1)`, row by row (`r` down).
fn at_texel_centres(f: fn(f32, f32) -> f32) -> Vec<f32> {
    let n = SHEEN_TABLE_SIZE;
    let at = |k: usize| k as f32 / (n - 1) as f32;
    (0..n * n).map(|k| f(at(k % n), at(k / n))).collect()
}

/// The sheen albedo table read as a GPU reads it, bilinearly between
/// texel centres: what the shaders see.
pub fn sheen_albedo_lookup(n_v: f32, r: f32) -> f32 {
    bilinear(sheen_albedo_table(), n_v, r)
}

/// Samples of [`sheen_ibl_brdf`] (the Khronos renderer's count for its
/// look-up tables).
const SHEEN_IBL_SAMPLES: u32 = 512;

/// The Khronos renderer's table for sheen's image-based light, at `n·v`
/// and sheen roughness `r`: what the light of the Charlie-filtered
/// environment is multiplied by (with the sheen's colour). As that
/// renderer computes it: Hammersley points `(φ, θ)` with the half vector
/// drawn as its Charlie filter draws it (`sin θ = u^(a/(2a + 1))`,
/// `a = r²`), and `8π/N Σ V_A D (n·l)(v·h)` over the samples with `n·l > 0`,
/// where `V_A` is Ashikhmin's visibility `1 / (4 (n·l + n·v − n·l n·v))`
/// (clamped to 1) and `D` the Charlie distribution with parameter `r`
/// itself (that renderer's filtering shader does not square it).
pub fn sheen_ibl_brdf(n_v: f32, r: f32) -> f32 {
    let n_v = n_v.clamp(0.0, 1.0);
    let v = Vec3::new((1.0 - n_v * n_v).max(0.0).sqrt(), 0.0, n_v);
    let a = r * r;
    let exponent = a / (2.0 * a + 1.0);
    let d_param = r.max(1e-6);
    let mut sum = 0.0;
    for i in 0..SHEEN_IBL_SAMPLES {
        let phi = 2.0 * PI * i as f32 / SHEEN_IBL_SAMPLES as f32;
        let sin_t = radical_inverse(i).powf(exponent);
        let cos_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
        let h = Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t);
        let l = 2.0 * v.dot(h) * h - v;
        let (n_l, n_h, v_h) = (
            l.z.clamp(0.0, 1.0),
            h.z.clamp(0.0, 1.0),
            v.dot(h).clamp(0.0, 1.0),
        );
        if n_l > 0.0 {
            let vis = (1.0 / (4.0 * (n_l + n_v - n_l * n_v))).clamp(0.0, 1.0);
            let sin2 = (1.0 - n_h * n_h).max(0.0);
            let d = (2.0 + 1.0 / d_param) * sin2.powf(0.5 / d_param) / (2.0 * PI);
            sum += vis * d * n_l * v_h;
        }
    }
    8.0 * PI * sum / SHEEN_IBL_SAMPLES as f32
}

/// [`sheen_ibl_brdf`] at the albedo table's texel centres, row by row
/// (`r` down), computed once a process: the table's second channel.
pub fn sheen_ibl_table() -> &'static [f32] {
    static TABLE: std::sync::OnceLock<Vec<f32>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| at_texel_centres(sheen_ibl_brdf))
}

/// [`sheen_ibl_table`] read as a GPU reads it (bilinearly between texel
/// centres).
pub fn sheen_ibl_lookup(n_v: f32, r: f32) -> f32 {
    bilinear(sheen_ibl_table(), n_v, r)
}

/// `t` (a [`SHEEN_TABLE_SIZE`]² table, row by row) at `(x, y)` in
/// [0, 1]², bilinearly between texel centres.
fn bilinear(t: &[f32], x: f32, y: f32) -> f32 {
    let n = SHEEN_TABLE_SIZE;
    let coord = |x: f32| {
        let f = x.clamp(0.0, 1.0) * (n - 1) as f32;
        let i = (f.floor() as usize).min(n - 2);
        (i, f - i as f32)
    };
    let ((i, fx), (j, fy)) = (coord(x), coord(y));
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
pub(super) fn film_sensitivity(opd: f32, shift: Vec3) -> Vec3 {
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
pub(super) fn rgb_mix(base: Vec3, layer: Vec3, x: Vec3) -> Vec3 {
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

/// KHR_materials_transmission's roughness through a surface of `ior`.
pub fn through_roughness(roughness: f32, ior: f32) -> f32 {
    roughness * (ior * 2.0 - 2.0).clamp(0.0, 1.0)
}

/// How one light's `L_l π f clamp(n·d)` changes, per unit of `L_l`, when
/// `t` of the dielectric's diffuse is light through the surface (the
/// module docs): `to_light` is the vector from the point to a point
/// light, or the unit vector toward a directional one; the light is seen
/// from where the ray through the volume leaves it, attenuated along it.
pub fn through_direct(n: Vec3, to_light: Vec3, w: Vec3, m: &PbrSurface, tr: &Transmission) -> Vec3 {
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

#[cfg(test)]
mod sheen_ibl_tests {
    use super::*;

    #[test]
    fn the_sheen_light_table_is_zero_when_smooth_and_grows_toward_grazing() {
        // Roughness 0: every Charlie half vector lies in the surface, so no
        // light is reflected (the Khronos renderer's table is 0 there too).
        for nv in [0.05, 0.5, 1.0] {
            assert_eq!(sheen_ibl_brdf(nv, 0.0), 0.0);
        }
        for r in [0.25f32, 0.5, 0.75, 1.0] {
            let (grazing, head_on) = (sheen_ibl_brdf(0.05, r), sheen_ibl_brdf(1.0, r));
            assert!(
                grazing > head_on,
                "r {r}: {grazing} at grazing, {head_on} head on"
            );
            assert!(head_on >= 0.0 && grazing.is_finite());
        }
        // Head on, the table follows the lobe's albedo (both integrate the
        // same lobe where its visibility terms agree), within 0.02.
        for r in [0.5f32, 0.75, 1.0] {
            let (b, e) = (sheen_ibl_brdf(1.0, r), sheen_albedo(1.0, r));
            assert!((b - e).abs() < 0.02, "r {r}: table {b}, albedo {e}");
        }
    }

    #[test]
    fn the_lookup_returns_the_table_at_its_texel_centres() {
        let n = SHEEN_TABLE_SIZE;
        for (i, j) in [(0, 0), (5, 17), (n - 1, n - 1), (n - 1, 3)] {
            let (x, y) = (i as f32 / (n - 1) as f32, j as f32 / (n - 1) as f32);
            let want = sheen_ibl_brdf(x, y);
            assert!((sheen_ibl_lookup(x, y) - want).abs() < 1e-5, "({i}, {j})");
        }
    }
}
