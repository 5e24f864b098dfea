//! docs/lighting.md's equation on the CPU, in plain Rust: what the lighting passes
//! compute, for tests to compare every pixel against.
//!
//! `L(x, ω_r) = clamp(Σ_l L_l * f_r(x, d_l, ω_r) + l_A(x) * m_A + m_E)` with
//! Lambert + Phong (or Blinn–Phong) `f_r` and one ambient model per scene.

use glam::Vec3;

/// Lights one scene uniform holds (the forward and deferred variants'
/// limit, checked where a scene is packed).
pub const MAX_LIGHTS: usize = 8;

/// A light.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Light {
    /// From a direction: `toward` points from the surface to the light.
    Directional {
        /// Unit vector toward the light.
        toward: Vec3,
        /// Its color `l`.
        color: Vec3,
    },
    /// From a point, with range attenuation.
    Point {
        /// Position.
        position: Vec3,
        /// Color at the light.
        color: Vec3,
        /// Distance where it fades to zero.
        range: f32,
    },
    /// A point light within a cone.
    Spot {
        /// Position.
        position: Vec3,
        /// Unit vector the spot points along (from the light).
        direction: Vec3,
        /// Color at the light.
        color: Vec3,
        /// Distance where it fades to zero.
        range: f32,
        /// Cosine of the inner cone angle (full intensity inside).
        cos_inner: f32,
        /// Cosine of the outer cone angle (zero outside).
        cos_outer: f32,
    },
}

/// Range attenuation (glTF's KHR_lights_punctual):
/// `clamp(1 − (d/range)⁴)² / d²`.
pub fn range_attenuation(distance: f32, range: f32) -> f32 {
    let r = (distance / range).powi(4);
    let window = (1.0 - r).clamp(0.0, 1.0);
    window * window / (distance * distance).max(1e-8)
}

/// Spot cone factor: `clamp((cos θ − cos_outer) / (cos_inner − cos_outer))²`.
pub fn cone(cos_angle: f32, cos_inner: f32, cos_outer: f32) -> f32 {
    let t = ((cos_angle - cos_outer) / (cos_inner - cos_outer).max(1e-6)).clamp(0.0, 1.0);
    t * t
}

/// A light as the shaders take it, whichever way they get it (the scene
/// uniform or a specialized variant's constants): zero where a value does
/// not apply to its kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PackedLight {
    /// 0 directional, 1 point, 2 spot.
    pub kind: u32,
    /// Position; for a directional light, the unit vector toward it.
    pub position: Vec3,
    /// Colour.
    pub color: Vec3,
    /// Range (point and spot).
    pub range: f32,
    /// Unit direction of a spot.
    pub direction: Vec3,
    /// Cosine of a spot's inner cone.
    pub cos_inner: f32,
    /// Cosine of a spot's outer cone.
    pub cos_outer: f32,
}

impl Light {
    /// The light as the shaders take it, directions normalized.
    pub fn packed(&self) -> PackedLight {
        let none = PackedLight {
            kind: 0,
            position: Vec3::ZERO,
            color: Vec3::ZERO,
            range: 0.0,
            direction: Vec3::ZERO,
            cos_inner: 0.0,
            cos_outer: 0.0,
        };
        match *self {
            Light::Directional { toward, color } => PackedLight {
                position: toward.normalize(),
                color,
                ..none
            },
            Light::Point {
                position,
                color,
                range,
            } => PackedLight {
                kind: 1,
                position,
                color,
                range,
                ..none
            },
            Light::Spot {
                position,
                direction,
                color,
                range,
                cos_inner,
                cos_outer,
            } => PackedLight {
                kind: 2,
                position,
                color,
                range,
                direction: direction.normalize(),
                cos_inner,
                cos_outer,
            },
        }
    }

    /// `d_l` and `L_l` at `x`: the unit vector toward the light and its
    /// color there, attenuation and cone included.
    pub fn at(&self, x: Vec3) -> (Vec3, Vec3) {
        match *self {
            Light::Directional { toward, color } => (toward.normalize(), color),
            Light::Point {
                position,
                color,
                range,
            } => {
                let v = position - x;
                let d = v.length();
                (v / d, color * range_attenuation(d, range))
            }
            Light::Spot {
                position,
                direction,
                color,
                range,
                cos_inner,
                cos_outer,
            } => {
                let v = position - x;
                let d = v.length();
                let to_light = v / d;
                let c = cone((-to_light).dot(direction.normalize()), cos_inner, cos_outer);
                (to_light, color * range_attenuation(d, range) * c)
            }
        }
    }
}

/// Specular model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Specular {
    /// `clamp(ω_r · r)^γ`, `r = 2n(d·n) − d`.
    Phong,
    /// `clamp(n · h)^γ`, `h = normalize(d + ω_r)`.
    BlinnPhong,
}

/// A material: `m_D`, `m_S`, `γ`, `m_A`, `m_E`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Diffuse `m_D`.
    pub diffuse: Vec3,
    /// Specular `m_S`.
    pub specular: Vec3,
    /// Exponent `γ`.
    pub exponent: f32,
    /// Ambient reflection `m_A` (usually `m_D`).
    pub ambient: Vec3,
    /// Emission `m_E`.
    pub emission: Vec3,
    /// Phong or Blinn–Phong.
    pub model: Specular,
}

impl Material {
    /// A diffuse-only material with `m_A = m_D`.
    pub fn diffuse(color: Vec3) -> Self {
        Material {
            diffuse: color,
            specular: Vec3::ZERO,
            exponent: 1.0,
            ambient: color,
            emission: Vec3::ZERO,
            model: Specular::Phong,
        }
    }
}

/// The ambient model of a scene, with its parameters.
#[derive(Debug, Clone, Copy)]
pub enum Ambient {
    /// `l_A`.
    Constant(Vec3),
    /// `(n·d+1)/2 · l_U + (1−n·d)/2 · l_D`.
    Hemispheric {
        /// Sky `l_U`.
        up: Vec3,
        /// Ground `l_D`.
        down: Vec3,
        /// Unit direction `d`.
        direction: Vec3,
    },
    /// Order 1: `l_C + n.x Δl_x + n.y Δl_y + n.z Δl_z`.
    Sh1 {
        /// `l_C`.
        base: Vec3,
        /// `Δl_x`, `Δl_y`, `Δl_z`.
        delta: [Vec3; 3],
    },
    /// Order 2: nine radiance coefficients `L_lm` in the order L00, L1−1,
    /// L10, L11, L2−2, L2−1, L20, L21, L22; `l_A` is Ramamoorthi and
    /// Hanrahan's irradiance divided by π (a constant environment `c` gives
    /// `c`, matching `E(n) = (1/π) ∫ L max(0, n·ω) dω`).
    Sh2([Vec3; 9]),
    /// `sample(E, n)` from an irradiance cubemap (made by
    /// [`Ibl::irradiance_cubemap`](crate::ibl::Ibl::irradiance_cubemap));
    /// on the CPU, `E` is evaluated by the function given.
    Cubemap(fn(Vec3) -> Vec3),
}

/// Ramamoorthi & Hanrahan (2001), equation 13.
pub const SH_C: [f32; 5] = [0.429043, 0.511664, 0.743125, 0.886227, 0.247708];

/// Irradiance from nine SH radiance coefficients, divided by π.
pub fn sh2_irradiance(l: &[Vec3; 9], n: Vec3) -> Vec3 {
    let [c1, c2, c3, c4, c5] = SH_C;
    let (x, y, z) = (n.x, n.y, n.z);
    let e = c1 * l[8] * (x * x - y * y) + c3 * l[6] * z * z + c4 * l[0] - c5 * l[6]
        + 2.0 * c1 * (l[4] * x * y + l[7] * x * z + l[5] * y * z)
        + 2.0 * c2 * (l[3] * x + l[1] * y + l[2] * z);
    e / std::f32::consts::PI
}

impl Ambient {
    /// `l_A(x)` for the unit normal `n`.
    pub fn at(&self, n: Vec3) -> Vec3 {
        match *self {
            Ambient::Constant(c) => c,
            Ambient::Hemispheric {
                up,
                down,
                direction,
            } => {
                let t = n.dot(direction);
                (t + 1.0) / 2.0 * up + (1.0 - t) / 2.0 * down
            }
            Ambient::Sh1 { base, delta } => base + n.x * delta[0] + n.y * delta[1] + n.z * delta[2],
            Ambient::Sh2(l) => sh2_irradiance(&l, n),
            Ambient::Cubemap(e) => e(n),
        }
    }
}

/// The whole equation at one surface point: `x`, unit normal `n`, eye
/// position. Returns the clamped color.
pub fn shade(
    x: Vec3,
    n: Vec3,
    eye: Vec3,
    lights: &[Light],
    material: &Material,
    ambient: &Ambient,
) -> Vec3 {
    let n = n.normalize();
    let w = (eye - x).normalize();
    let mut sum = Vec3::ZERO;
    for light in lights {
        let (d, l) = light.at(x);
        let diffuse = material.diffuse * d.dot(n).clamp(0.0, 1.0);
        let s = match material.model {
            Specular::Phong => {
                let r = 2.0 * n * d.dot(n) - d;
                w.dot(r).clamp(0.0, 1.0)
            }
            Specular::BlinnPhong => n.dot((d + w).normalize()).clamp(0.0, 1.0),
        };
        let specular = material.specular * s.powf(material.exponent);
        sum += l * (diffuse + specular);
    }
    (sum + ambient.at(n) * material.ambient + material.emission).clamp(Vec3::ZERO, Vec3::ONE)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    /// The course notes' hemispheric checks.
    #[test]
    fn hemispheric_checks_from_the_seed() {
        let (up, down) = (Vec3::new(0.9, 0.8, 0.7), Vec3::new(0.1, 0.2, 0.3));
        let d = Vec3::Y;
        let h = Ambient::Hemispheric {
            up,
            down,
            direction: d,
        };
        assert!(close(h.at(d), up));
        assert!(close(h.at(-d), down));
        let sixty = Vec3::new(60f32.to_radians().sin(), 60f32.to_radians().cos(), 0.0);
        assert!(close(h.at(sixty), 0.75 * up + 0.25 * down));
        assert!(close(h.at(Vec3::X), 0.5 * up + 0.5 * down));
    }

    #[test]
    fn sh1_with_only_the_base_is_the_constant_model() {
        let c = Vec3::new(0.2, 0.3, 0.4);
        let sh = Ambient::Sh1 {
            base: c,
            delta: [Vec3::ZERO; 3],
        };
        for n in [
            Vec3::X,
            Vec3::Y,
            -Vec3::Z,
            Vec3::new(1.0, 1.0, 1.0).normalize(),
        ] {
            assert!(close(sh.at(n), Ambient::Constant(c).at(n)));
        }
    }

    #[test]
    fn sh2_of_a_constant_environment_is_that_constant() {
        let c = Vec3::new(0.3, 0.5, 0.7);
        // L00 = ∫ c Y00 dω = c · 0.282095 · 4π.
        let mut l = [Vec3::ZERO; 9];
        l[0] = c * 0.282_095 * 4.0 * std::f32::consts::PI;
        for n in [Vec3::X, -Vec3::Y, Vec3::new(0.3, -0.4, 0.866).normalize()] {
            assert!((sh2_irradiance(&l, n) - c).abs().max_element() < 1e-4);
        }
    }

    #[test]
    fn emission_only_is_exactly_m_e() {
        let m = Material {
            emission: Vec3::new(0.2, 0.4, 0.6),
            ..Material::diffuse(Vec3::ONE)
        };
        let c = shade(
            Vec3::ZERO,
            Vec3::Z,
            Vec3::new(0.0, 0.0, 5.0),
            &[],
            &m,
            &Ambient::Constant(Vec3::ZERO),
        );
        assert_eq!(c, Vec3::new(0.2, 0.4, 0.6));
    }

    #[test]
    fn attenuation_and_cones() {
        assert!((range_attenuation(1.0, 10.0) - (1.0 - 1e-4f32).powi(2)).abs() < 1e-6);
        assert_eq!(range_attenuation(10.0, 10.0), 0.0);
        assert_eq!(cone(1.0, 0.9, 0.8), 1.0);
        assert_eq!(cone(0.7, 0.9, 0.8), 0.0);
        assert!((cone(0.85, 0.9, 0.8) - 0.25).abs() < 1e-5);
    }
}
