//! Specialized lighting variants: the lighting shaders compiled for one
//! scene, with its lights (count, kinds and values), its ambient model and,
//! for the forward pass, the material as constants, so that the compiled
//! fragment shader has no loop, no switch and no uniform read but the
//! camera's.
//!
//! naga's GLSL front end reads `layout(constant_id = N)` but cannot write it
//! as a SPIR-V specialization constant, so Lanterna's own variants are made
//! with preprocessor macros instead (the same source files, see
//! `shaders/glsl/lighting.glsl`), compiled by naga on first use and cached
//! by the pass. Vulkan specialization constants
//! ([`lanterna::pipeline::Specialization`]) remain the way for SPIR-V from
//! other compilers.
//!
//! ```
//! use lanterna::glam::Vec3;
//! use lanterna_passes::lighting::{variant, Ambient, Light, Material};
//!
//! let lights = [Light::Directional { toward: Vec3::Y, color: Vec3::ONE }];
//! let material = Material::diffuse(Vec3::new(0.8, 0.3, 0.2));
//! let ambient = Ambient::Constant(Vec3::splat(0.1));
//! let desc = variant::VariantDesc::forward(&lights, &ambient, &material).translated(true);
//! let (vs, fs) = variant::forward_spirv(&desc)?;
//! assert_eq!((vs[0], fs[0]), (0x0723_0203, 0x0723_0203));
//! # Ok::<(), lanterna::Error>(())
//! ```

use lanterna::glam::Vec3;
use lanterna::{Error, Result};
use lanterna_shaders::{compile_glsl_with, ShaderStage};

use super::equations::{Ambient, Light, Material, Specular, MAX_LIGHTS};

/// Which material textures a textured variant samples (the others are
/// not read).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct TextureSet {
    /// Diffuse (multiplies `m_D` and `m_A`).
    pub diffuse: bool,
    /// Emission (multiplies `m_E`).
    pub emission: bool,
    /// Tangent-space normal map.
    pub normal: bool,
}

/// What a variant is compiled for.
#[derive(Debug, Clone, Copy)]
pub struct VariantDesc<'a> {
    /// The scene's lights (at most [`MAX_LIGHTS`]).
    pub lights: &'a [Light],
    /// The scene's ambient model.
    pub ambient: &'a Ambient,
    /// The material (forward variants); `None` for the deferred shading
    /// pass, which reads it from the G-buffer.
    pub material: Option<&'a Material>,
    /// For the textured forward shaders: which textures are sampled.
    pub textures: Option<TextureSet>,
    /// Every instance drawn is a translation alone (scale 1, no rotation):
    /// the untextured vertex shader then reads only the offset.
    pub translated: bool,
}

impl<'a> VariantDesc<'a> {
    /// A forward variant for one material, without textures.
    pub fn forward(lights: &'a [Light], ambient: &'a Ambient, material: &'a Material) -> Self {
        VariantDesc {
            lights,
            ambient,
            material: Some(material),
            textures: None,
            translated: false,
        }
    }

    /// With textures sampled as `textures` says (`None`: untextured).
    pub fn textured(self, textures: Option<TextureSet>) -> Self {
        VariantDesc { textures, ..self }
    }

    /// Marks every instance as a translation alone (see
    /// [`VariantDesc::translated`] and [`super::Instance::is_translation`]).
    pub fn translated(self, translated: bool) -> Self {
        VariantDesc { translated, ..self }
    }

    /// A variant of the deferred shading pass.
    pub fn deferred(lights: &'a [Light], ambient: &'a Ambient) -> Self {
        VariantDesc {
            lights,
            ambient,
            material: None,
            textures: None,
            translated: false,
        }
    }
}

fn bad(why: String) -> Error {
    Error::InvalidInput {
        what: "specialized lighting variant".to_string(),
        why,
    }
}

/// A GLSL float literal that reads back as exactly `x`.
fn float(x: f32) -> Result<String> {
    if !x.is_finite() {
        return Err(bad(format!(
            "{x} is not a finite number; draw such a scene with the generic variant"
        )));
    }
    let s = format!("{x:?}");
    Ok(if s.contains(['.', 'e']) {
        s
    } else {
        format!("{s}.0")
    })
}

fn vec3(v: Vec3) -> Result<String> {
    Ok(format!(
        "vec3({}, {}, {})",
        float(v.x)?,
        float(v.y)?,
        float(v.z)?
    ))
}

/// The preprocessor macros of a variant (name, value), in a fixed order:
/// also its cache key.
pub fn defines(desc: &VariantDesc<'_>) -> Result<Vec<(&'static str, String)>> {
    if desc.lights.len() > MAX_LIGHTS {
        return Err(bad(format!(
            "{} lights; the lighting passes take at most {MAX_LIGHTS}",
            desc.lights.len()
        )));
    }
    let mut out: Vec<(&'static str, String)> = vec![("LANTERNA_SPECIALIZED", String::new())];
    let mut lights = String::new();
    for light in desc.lights {
        // The same values SceneUniform::new packs.
        let p = light.packed();
        lights.push_str(&format!(
            "sum = sum + lightTerm(worldPos, n, w, {}u, {}, {}, {}, {}, {}, {}, mD, mS, gamma, \
             blinn); ",
            p.kind,
            vec3(p.position)?,
            vec3(p.color)?,
            float(p.range)?,
            vec3(p.direction)?,
            float(p.cos_inner)?,
            float(p.cos_outer)?,
        ));
    }
    out.push(("LANTERNA_LIGHTS", lights));
    let ambient = match desc.ambient {
        Ambient::Constant(c) => format!("constantAmbient({})", vec3(*c)?),
        Ambient::Hemispheric {
            up,
            down,
            direction,
        } => format!(
            "hemisphericAmbient(n, {}, {}, {})",
            vec3(*up)?,
            vec3(*down)?,
            vec3(direction.normalize())?
        ),
        Ambient::Sh1 { base, delta } => format!(
            "sh1Ambient(n, {}, {}, {}, {})",
            vec3(*base)?,
            vec3(delta[0])?,
            vec3(delta[1])?,
            vec3(delta[2])?
        ),
        Ambient::Sh2(l) => {
            let args = l.iter().map(|c| vec3(*c)).collect::<Result<Vec<_>>>()?;
            format!("sh2Ambient(n, {})", args.join(", "))
        }
        Ambient::Cubemap(_) => "cubemapAmbient(n)".to_string(),
    };
    out.push(("LANTERNA_AMBIENT", ambient));
    if let Some(m) = desc.material {
        out.push(("LANTERNA_CAMERA_RELATIVE", String::new()));
        out.push(("LANTERNA_M_DIFFUSE", vec3(m.diffuse)?));
        out.push(("LANTERNA_M_SPECULAR", vec3(m.specular)?));
        out.push(("LANTERNA_M_EXPONENT", float(m.exponent)?));
        if let Some(f) = power_by_squaring(m.exponent) {
            out.push(("LANTERNA_POW", f));
        }
        out.push(("LANTERNA_M_AMBIENT", vec3(m.ambient)?));
        out.push(("LANTERNA_M_EMISSION", vec3(m.emission)?));
        out.push((
            "LANTERNA_M_BLINN",
            (m.model == Specular::BlinnPhong).to_string(),
        ));
    }
    if let Some(t) = desc.textures {
        for (on, name) in [
            (t.diffuse, "LANTERNA_DIFFUSE_TEXTURE"),
            (t.emission, "LANTERNA_EMISSION_TEXTURE"),
            (t.normal, "LANTERNA_NORMAL_TEXTURE"),
        ] {
            if on {
                out.push((name, String::new()));
            }
        }
    }
    Ok(out)
}

/// `specularPower` for a whole exponent from 1 to 4096: `s^n` as products
/// of repeated squares (at most 24 multiplications); `None` otherwise.
fn power_by_squaring(exponent: f32) -> Option<String> {
    if exponent.fract() != 0.0 || !(1.0..=4096.0).contains(&exponent) {
        return None;
    }
    let mut n = exponent as u32;
    let mut body = String::from("float b = s; float r = 1.0; ");
    loop {
        if n & 1 == 1 {
            body.push_str("r = r * b; ");
        }
        n >>= 1;
        if n == 0 {
            break;
        }
        body.push_str("b = b * b; ");
    }
    Some(format!(
        "float specularPower(float s, float gamma) {{ {body}return r; }}"
    ))
}

fn compile(
    source: &str,
    stage: ShaderStage,
    name: &str,
    defines: &[(&str, String)],
) -> Result<Vec<u32>> {
    let d: Vec<(&str, &str)> = defines.iter().map(|(k, v)| (*k, v.as_str())).collect();
    // A compile error keeps its file, line and column (Error::Compile).
    Ok(compile_glsl_with(source, stage, name, &d)?)
}

/// The fragment shader of a variant: `forward.frag`, `forward_textured.frag`
/// (when `desc.textures` is set) or `deferred_shade.frag` (when
/// `desc.material` is `None`), as SPIR-V.
pub fn fragment_spirv(desc: &VariantDesc<'_>) -> Result<Vec<u32>> {
    use lanterna_shaders as s;
    let (source, name) = match (desc.material, desc.textures) {
        (None, _) => (
            s::DEFERRED_SHADE_FRAG_GLSL,
            "deferred_shade.frag (specialized)",
        ),
        (Some(_), None) => (s::FORWARD_FRAG_GLSL, "forward.frag (specialized)"),
        (Some(_), Some(_)) => (
            s::FORWARD_TEXTURED_FRAG_GLSL,
            "forward_textured.frag (specialized)",
        ),
    };
    compile(source, ShaderStage::Fragment, name, &defines(desc)?)
}

/// The vertex shader of specialized forward variants (positions relative
/// to the eye): `forward.vert`, or `forward_textured.vert` when `textured`;
/// `translated` (untextured only) reads the instances' offsets alone.
pub fn vertex_spirv(textured: bool, translated: bool) -> Result<Vec<u32>> {
    use lanterna_shaders as s;
    let (source, name) = if textured {
        (
            s::FORWARD_TEXTURED_VERT_GLSL,
            "forward_textured.vert (specialized)",
        )
    } else {
        (s::FORWARD_VERT_GLSL, "forward.vert (specialized)")
    };
    let mut defines = vec![("LANTERNA_CAMERA_RELATIVE", String::new())];
    if translated && !textured {
        defines.push(("LANTERNA_TRANSLATED", String::new()));
    }
    compile(source, ShaderStage::Vertex, name, &defines)
}

/// Both shaders of a forward variant (vertex, fragment), as SPIR-V: what
/// the raw-ash baseline draws with.
pub fn forward_spirv(desc: &VariantDesc<'_>) -> Result<(Vec<u32>, Vec<u32>)> {
    Ok((
        vertex_spirv(desc.textures.is_some(), desc.translated)?,
        fragment_spirv(desc)?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_read_back_exactly() {
        for x in [0.3f32, 1.0, -0.0, 1e-8, 123456.79, 0.95, f32::MIN_POSITIVE] {
            let s = float(x).unwrap();
            assert_eq!(s.parse::<f32>().unwrap().to_bits(), x.to_bits(), "{s}");
            assert!(s.contains(['.', 'e']), "{s}");
        }
        assert!(float(f32::NAN).is_err());
        assert!(float(f32::INFINITY).is_err());
    }

    #[test]
    fn whole_exponents_are_products_of_squares() {
        let f = power_by_squaring(32.0).unwrap();
        assert_eq!(f.matches("b = b * b").count(), 5, "{f}");
        assert_eq!(f.matches("r = r * b").count(), 1, "{f}");
        let f = power_by_squaring(13.0).unwrap();
        // 13 = 1 + 4 + 8
        assert_eq!(f.matches("r = r * b").count(), 3, "{f}");
        assert!(power_by_squaring(2.5).is_none());
        assert!(power_by_squaring(0.0).is_none());
        assert!(power_by_squaring(10_000.0).is_none());
    }

    #[test]
    fn every_kind_of_scene_compiles() {
        let lights = [
            Light::Directional {
                toward: Vec3::new(0.3, 0.8, 0.5),
                color: Vec3::ONE,
            },
            Light::Point {
                position: Vec3::new(1.0, 2.0, 3.0),
                color: Vec3::splat(4.0),
                range: 10.0,
            },
            Light::Spot {
                position: Vec3::Z,
                direction: -Vec3::Z,
                color: Vec3::ONE,
                range: 5.0,
                cos_inner: 0.9,
                cos_outer: 0.8,
            },
        ];
        let ambients = [
            Ambient::Constant(Vec3::splat(0.1)),
            Ambient::Hemispheric {
                up: Vec3::ONE,
                down: Vec3::ZERO,
                direction: Vec3::Y,
            },
            Ambient::Sh1 {
                base: Vec3::ONE,
                delta: [Vec3::X, Vec3::Y, Vec3::Z],
            },
            Ambient::Sh2([Vec3::splat(0.1); 9]),
            Ambient::Cubemap(|_| Vec3::ZERO),
        ];
        let mut m = Material::diffuse(Vec3::ONE);
        for (i, a) in ambients.iter().enumerate() {
            m.model = if i % 2 == 0 {
                Specular::Phong
            } else {
                Specular::BlinnPhong
            };
            let n = i.min(lights.len());
            forward_spirv(&VariantDesc::forward(&lights[..n], a, &m)).unwrap();
            fragment_spirv(&VariantDesc::deferred(&lights[..n], a)).unwrap();
            let textured = VariantDesc::forward(&lights, a, &m).textured(Some(TextureSet {
                diffuse: i % 2 == 0,
                emission: i % 3 == 0,
                normal: i % 2 == 1,
            }));
            forward_spirv(&textured).unwrap();
            forward_spirv(&VariantDesc::forward(&lights, a, &m).translated(true)).unwrap();
        }
        let nine = [lights[0]; 9];
        let e = fragment_spirv(&VariantDesc::deferred(&nine, &ambients[0])).unwrap_err();
        assert!(e.to_string().contains("at most 8"), "{e}");
    }
}
