//! Reading scene files: TOML parsed with positions, then every value
//! checked (ranges, names, required fields, which model takes which
//! field) before anything is built, each error with file:line:column.

use std::collections::BTreeMap;
use std::path::Path;

use lanterna::glam::Vec3;
use lanterna_passes::ibl::Environment;
use lanterna_passes::lighting::{Ambient, Instance, Light, Material, Specular};
use toml::Spanned;

use crate::check_text::{first_non_finite_token, non_finite, some_names};
use crate::format::{AmbientDesc, EnvironmentDesc, SceneFile, SpecularModel};
use crate::{gltf_model, AmbientModel, Camera, MeshShape, Scene, SceneError, SceneMesh};

/// 1-based line and column of byte `offset` in `text`.
fn position(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

struct Checker<'a> {
    file: &'a Path,
    text: &'a str,
}

impl Checker<'_> {
    fn error_at(&self, span: std::ops::Range<usize>, message: String) -> SceneError {
        let (line, column) = if span.is_empty() && span.start == 0 {
            (0, 0)
        } else {
            position(self.text, span.start)
        };
        SceneError {
            file: self.file.to_path_buf(),
            line,
            column,
            message,
        }
    }

    fn range<T: PartialOrd + Copy + std::fmt::Display>(
        &self,
        v: &Spanned<T>,
        lo: T,
        hi: T,
        what: &str,
    ) -> Result<T, SceneError> {
        let x = *v.get_ref();
        // Written so that NaN, which compares neither way, fails too.
        use std::cmp::Ordering::{Greater, Less};
        let below = matches!(x.partial_cmp(&lo), Some(Less) | None);
        let above = matches!(x.partial_cmp(&hi), Some(Greater) | None);
        if below || above {
            return Err(self.error_at(v.span(), format!("{what} is {x}, expected {lo} to {hi}")));
        }
        Ok(x)
    }

    fn need<T: Copy>(
        &self,
        v: Option<T>,
        at: &Spanned<String>,
        field: &str,
    ) -> Result<T, SceneError> {
        v.ok_or_else(|| {
            self.error_at(
                at.span(),
                format!("'{}' needs the field '{field}'", at.get_ref()),
            )
        })
    }

    fn environment(&self, env: &EnvironmentDesc) -> Result<Environment, SceneError> {
        let k = &env.kind;
        Ok(match k.get_ref().as_str() {
            "file" => {
                let path = env.path.as_ref().ok_or_else(|| {
                    self.error_at(k.span(), "'file' needs the field 'path'".to_string())
                })?;
                let p = self
                    .file
                    .parent()
                    .unwrap_or(Path::new("."))
                    .join(path.get_ref());
                if !p.exists() {
                    return Err(self.error_at(
                        path.span(),
                        format!("environment file {} does not exist", p.display()),
                    ));
                }
                let loaded =
                    Environment::load(&p).map_err(|e| self.error_at(path.span(), e.to_string()))?;
                let default = lanterna_passes::ibl::DEFAULT_ENVIRONMENT_ROTATION;
                match &env.rotation {
                    Some(r) => {
                        let deg = *r.get_ref();
                        if !(-3600.0..=3600.0).contains(&deg) {
                            return Err(self.error_at(
                                r.span(),
                                format!(
                                    "environment.rotation is {deg}, expected -3600 to 3600 \
                                     degrees"
                                ),
                            ));
                        }
                        loaded.rotated(deg - default)
                    }
                    None => loaded,
                }
            }
            "sky_ground" => Environment::sky_ground(
                Vec3::from(self.need(env.sky, k, "sky")?),
                Vec3::from(self.need(env.ground, k, "ground")?),
            ),
            "sunny_sky" => Environment::sunny_sky(
                Vec3::from(self.need(env.sun, k, "sun")?),
                Vec3::from(self.need(env.radiance, k, "radiance")?),
                env.radius.unwrap_or(5.0).to_radians(),
            ),
            other => {
                return Err(self.error_at(
                    k.span(),
                    format!(
                    "unknown environment kind '{other}', expected file, sky_ground or sunny_sky"
                ),
                ))
            }
        })
    }

    fn ambient(&self, a: &AmbientDesc) -> Result<AmbientModel, SceneError> {
        let m = &a.model;
        let env = |c: &Self| -> Result<Environment, SceneError> {
            let e = a.environment.as_ref().ok_or_else(|| {
                c.error_at(
                    m.span(),
                    format!("'{}' needs the field 'environment'", m.get_ref()),
                )
            })?;
            c.environment(e)
        };
        Ok(match m.get_ref().as_str() {
            "constant" => AmbientModel::Plain(Ambient::Constant(Vec3::from(self.need(a.color, m, "color")?))),
            "hemispheric" => AmbientModel::Plain(Ambient::Hemispheric {
                up: Vec3::from(self.need(a.up, m, "up")?),
                down: Vec3::from(self.need(a.down, m, "down")?),
                direction: Vec3::from(a.direction.unwrap_or([0.0, 1.0, 0.0])).normalize(),
            }),
            "sh1" => AmbientModel::Plain(Ambient::Sh1 {
                base: Vec3::from(self.need(a.base, m, "base")?),
                delta: [
                    Vec3::from(self.need(a.dx, m, "dx")?),
                    Vec3::from(self.need(a.dy, m, "dy")?),
                    Vec3::from(self.need(a.dz, m, "dz")?),
                ],
            }),
            "sh2" => AmbientModel::Sh2(env(self)?),
            "cubemap" => AmbientModel::Cubemap(env(self)?),
            other => {
                return Err(self.error_at(
                    m.span(),
                    format!("unknown ambient model '{other}', expected constant, hemispheric, sh1, sh2 or cubemap"),
                ))
            }
        })
    }
}

/// Reads and checks a scene file.
pub fn load(file: &Path) -> Result<Scene, SceneError> {
    load_sized(file, None, None)
}

/// The most bytes a scene file may hold (16 MiB): scene files are short
/// text; a larger one is refused before it is read.
pub const SCENE_FILE_LIMIT: u64 = 16 << 20;

/// Like [`load`], with the output width and/or height replaced (the
/// camera's aspect follows): the file is read and checked once.
pub fn load_sized(
    file: &Path,
    width: Option<u32>,
    height: Option<u32>,
) -> Result<Scene, SceneError> {
    let text =
        lanterna::files::read_text_bounded(file, SCENE_FILE_LIMIT).map_err(|e| SceneError {
            file: file.to_path_buf(),
            line: 0,
            column: 0,
            message: format!("cannot read the scene: {}", e.reason()),
        })?;
    parse_sized(file, &text, (width, height))
}

/// Checks a scene given as text; `file` names it in errors and anchors
/// relative paths.
pub fn parse(file: &Path, text: &str) -> Result<Scene, SceneError> {
    parse_sized(file, text, (None, None))
}

/// Parses and checks; `width` and `height`, when given, replace the file's.
fn parse_sized(
    file: &Path,
    text: &str,
    (new_width, new_height): (Option<u32>, Option<u32>),
) -> Result<Scene, SceneError> {
    let c = Checker { file, text };
    if let Some((at, value)) = toml::from_str::<toml::Value>(text)
        .ok()
        .and_then(|v| non_finite(&v, String::new()))
    {
        let start = first_non_finite_token(text).unwrap_or(0);
        return Err(c.error_at(
            start..start + 1,
            format!("{at} is {value}: every number in a scene file must be finite"),
        ));
    }
    let desc: SceneFile = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let (line, column) = position(text, span.start);
        SceneError {
            file: file.to_path_buf(),
            line,
            column,
            message: e.message().trim().to_string(),
        }
    })?;
    let mut width = c.range(&desc.output.width, 1, 8192, "output.width")?;
    let mut height = c.range(&desc.output.height, 1, 8192, "output.height")?;
    if new_width.is_some() || new_height.is_some() {
        let (w, h) = (new_width.unwrap_or(width), new_height.unwrap_or(height));
        if w == 0 || h == 0 || w > 8192 || h > 8192 {
            return Err(c.error_at(0..0, format!("size {w}x{h}, expected 1 to 8192 each")));
        }
        (width, height) = (w, h);
    }
    let mut tone_mapping = lanterna_passes::tonemap::ToneMapping::default();
    if let Some(t) = &desc.output.tonemap {
        tone_mapping.operator = t
            .get_ref()
            .parse()
            .map_err(|e: String| c.error_at(t.span(), format!("output.tonemap: {e}")))?;
    }
    if let Some(e) = &desc.output.exposure {
        tone_mapping.exposure = c.range(e, 1e-4, 1e4, "output.exposure")?;
    }
    let fov = c.range(&desc.camera.fov, 1.0, 179.0, "camera.fov")?;
    let near = c.range(&desc.camera.near, 1e-4, 1e6, "camera.near")?;
    let far = *desc.camera.far.get_ref();
    if far.partial_cmp(&near) != Some(std::cmp::Ordering::Greater) || !far.is_finite() {
        return Err(c.error_at(
            desc.camera.far.span(),
            format!("camera.far is {far}, expected a finite number more than near ({near})"),
        ));
    }
    let eye = Vec3::from(desc.camera.eye);
    let look = Vec3::from(desc.camera.target) - eye;
    if look.length() < 1e-6 {
        return Err(c.error_at(
            0..0,
            format!("camera.eye and camera.target are both {eye}: the camera looks nowhere"),
        ));
    }
    let up = Vec3::from(desc.camera.up);
    if up.cross(look).length() < 1e-6 * up.length().max(1.0) * look.length() {
        return Err(c.error_at(
            0..0,
            format!(
                "camera.up {up} is parallel to the view direction {}, or zero: give an up \
                 that is not",
                look.normalize()
            ),
        ));
    }
    let camera = Camera {
        eye,
        target: Vec3::from(desc.camera.target),
        up: Vec3::from(desc.camera.up),
        fov_degrees: fov,
        near,
        far,
    };
    let view_proj = camera.view_proj(width as f32 / height as f32);
    if desc.lights.len() > lanterna_passes::lighting::MAX_LIGHTS {
        return Err(c.error_at(
            0..0,
            format!(
                "{} lights, expected at most {}",
                desc.lights.len(),
                lanterna_passes::lighting::MAX_LIGHTS
            ),
        ));
    }
    let mut lights = Vec::new();
    for l in &desc.lights {
        let k = &l.kind;
        let color = Vec3::from(l.color);
        let range = |c: &Checker| -> Result<f32, SceneError> {
            let r = l.range.as_ref().ok_or_else(|| {
                c.error_at(
                    k.span(),
                    format!("'{}' needs the field 'range'", k.get_ref()),
                )
            })?;
            c.range(r, 1e-4, 1e9, "light range")
        };
        lights.push(match k.get_ref().as_str() {
            "directional" => Light::Directional {
                toward: Vec3::from(c.need(l.toward, k, "toward")?).normalize(),
                color,
            },
            "point" => Light::Point {
                position: Vec3::from(c.need(l.position, k, "position")?),
                color,
                range: range(&c)?,
            },
            "spot" => {
                let inner = l.inner.as_ref().ok_or_else(|| {
                    c.error_at(k.span(), "'spot' needs the field 'inner'".to_string())
                })?;
                let outer = l.outer.as_ref().ok_or_else(|| {
                    c.error_at(k.span(), "'spot' needs the field 'outer'".to_string())
                })?;
                let i = c.range(inner, 0.0, 89.0, "spot inner angle")?;
                let o = c.range(outer, i, 89.9, "spot outer angle")?;
                Light::Spot {
                    position: Vec3::from(c.need(l.position, k, "position")?),
                    direction: Vec3::from(c.need(l.direction, k, "direction")?).normalize(),
                    color,
                    range: range(&c)?,
                    cos_inner: i.to_radians().cos(),
                    cos_outer: o.to_radians().cos(),
                }
            }
            other => {
                return Err(c.error_at(
                    k.span(),
                    format!("unknown light type '{other}', expected directional, point or spot"),
                ))
            }
        });
    }
    let ambient = c.ambient(&desc.ambient)?;
    let background = match &desc.ambient.background {
        Some(b) if *b.get_ref() && matches!(ambient, AmbientModel::Plain(_)) => {
            return Err(c.error_at(
                b.span(),
                "'background' shows the environment, which only the sh2 and cubemap \
                 models have"
                    .to_string(),
            ))
        }
        Some(b) => *b.get_ref(),
        None => false,
    };
    let mut materials = BTreeMap::new();
    let mut pbr_materials = BTreeMap::new();
    for (name, spanned) in &desc.materials {
        let m = spanned.get_ref();
        let model = m.model.as_ref().map_or("phong", |s| s.get_ref().as_str());
        let phong_only = [
            ("diffuse", m.diffuse.is_some()),
            ("specular", m.specular != [0.0; 3]),
            ("ambient", m.ambient.is_some()),
        ];
        match model {
            "pbr" => {
                if let Some((field, _)) = phong_only.iter().find(|(_, given)| *given) {
                    return Err(c.error_at(
                        spanned.span(),
                        format!(
                            "materials.{name}: '{field}' is a Phong field; a pbr material \
                             takes base_color, metallic, roughness and emission"
                        ),
                    ));
                }
                let base = m.base_color.ok_or_else(|| {
                    c.error_at(
                        spanned.span(),
                        format!("materials.{name}: a pbr material needs 'base_color'"),
                    )
                })?;
                let unit = |v: &Option<Spanned<f32>>, d: f32, what: &str| match v {
                    Some(v) => c.range(v, 0.0, 1.0, &format!("materials.{name}.{what}")),
                    None => Ok(d),
                };
                pbr_materials.insert(
                    name.clone(),
                    lanterna_passes::lighting::PbrMaterial {
                        base_color: Vec3::from(base).extend(1.0),
                        metallic: unit(&m.metallic, 0.0, "metallic")?,
                        roughness: unit(&m.roughness, 0.5, "roughness")?,
                        emissive: Vec3::from(m.emission),
                        ..Default::default()
                    },
                );
                continue;
            }
            "phong" => {}
            other => {
                let at = m.model.as_ref().map_or(spanned.span(), |s| s.span());
                return Err(c.error_at(
                    at,
                    format!("materials.{name}: unknown model '{other}', expected phong or pbr"),
                ));
            }
        }
        for (field, given) in [
            ("base_color", m.base_color.is_some()),
            ("metallic", m.metallic.is_some()),
            ("roughness", m.roughness.is_some()),
        ] {
            if given {
                return Err(c.error_at(
                    spanned.span(),
                    format!(
                        "materials.{name}: '{field}' belongs to model = \"pbr\"; a Phong \
                         material takes diffuse, specular, exponent, ambient and emission"
                    ),
                ));
            }
        }
        let diffuse = Vec3::from(m.diffuse.ok_or_else(|| {
            c.error_at(
                spanned.span(),
                format!("materials.{name}: a Phong material needs 'diffuse'"),
            )
        })?);
        let exponent = c.range(
            &m.exponent,
            1.0,
            10000.0,
            &format!("materials.{name}.exponent"),
        )?;
        materials.insert(
            name.clone(),
            Material {
                diffuse,
                specular: Vec3::from(m.specular),
                exponent,
                ambient: m.ambient.map(Vec3::from).unwrap_or(diffuse),
                emission: Vec3::from(m.emission),
                model: match m.specular_model {
                    SpecularModel::Phong => Specular::Phong,
                    SpecularModel::BlinnPhong => Specular::BlinnPhong,
                },
            },
        );
    }
    let mut meshes = BTreeMap::new();
    for (name, m) in &desc.meshes {
        let s = &m.shape;
        let shape = match s.get_ref().as_str() {
            "sphere" => MeshShape::Sphere {
                radius: match &m.radius {
                    Some(r) => c.range(r, 1e-6, 1e6, &format!("meshes.{name}.radius"))?,
                    None => 0.5,
                },
                segments: match &m.segments {
                    Some(v) => c.range(v, 3, 1024, &format!("meshes.{name}.segments"))?,
                    None => 64,
                },
                rings: match &m.rings {
                    Some(v) => c.range(v, 2, 1024, &format!("meshes.{name}.rings"))?,
                    None => 32,
                },
            },
            "plane" | "cube" => {
                let size = m.size.as_ref().ok_or_else(|| {
                    c.error_at(s.span(), format!("meshes.{name}: '{}' needs the field 'size'", s.get_ref()))
                })?;
                let size = c.range(size, 1e-6, 1e6, &format!("meshes.{name}.size"))?;
                if s.get_ref() == "plane" {
                    MeshShape::Plane { size }
                } else {
                    MeshShape::Cube { size }
                }
            }
            "torus" => {
                let major = match &m.major {
                    Some(v) => c.range(v, 1e-6, 1e6, &format!("meshes.{name}.major"))?,
                    None => 1.0,
                };
                let minor = match &m.minor {
                    Some(v) => c.range(v, 1e-6, major, &format!("meshes.{name}.minor"))?,
                    None => 0.3 * major,
                };
                MeshShape::Torus {
                    major,
                    minor,
                    segments: match &m.segments {
                        Some(v) => c.range(v, 3, 1024, &format!("meshes.{name}.segments"))?,
                        None => 48,
                    },
                    sides: match &m.sides {
                        Some(v) => c.range(v, 3, 1024, &format!("meshes.{name}.sides"))?,
                        None => 16,
                    },
                }
            }
            "gltf" => {
                let path = m.path.as_ref().ok_or_else(|| {
                    c.error_at(s.span(), format!("meshes.{name}: 'gltf' needs the field 'path'"))
                })?;
                let p = c.file.parent().unwrap_or(Path::new(".")).join(path.get_ref());
                if !p.exists() {
                    return Err(c.error_at(path.span(), format!("glTF file {} does not exist", p.display())));
                }
                let model = gltf_model::load(&p).map_err(|e| c.error_at(path.span(), e.to_string()))?;
                meshes.insert(name.clone(), SceneMesh::Gltf(model));
                continue;
            }
            other => {
                return Err(c.error_at(
                    s.span(),
                    format!("meshes.{name}: unknown shape '{other}', expected sphere, plane, cube, torus or gltf"),
                ))
            }
        };
        meshes.insert(name.clone(), SceneMesh::Shape(shape));
    }
    let mut instances = Vec::new();
    for i in &desc.instances {
        if !meshes.contains_key(i.mesh.get_ref()) {
            let known = some_names(meshes.keys());
            return Err(c.error_at(
                i.mesh.span(),
                format!(
                    "no mesh named '{}' (the scene has {known})",
                    i.mesh.get_ref()
                ),
            ));
        }
        let material = match &i.material {
            Some(m) => {
                if !materials.contains_key(m.get_ref()) && !pbr_materials.contains_key(m.get_ref())
                {
                    let known = some_names(materials.keys().chain(pbr_materials.keys()));
                    return Err(c.error_at(
                        m.span(),
                        format!(
                            "no material named '{}' (the scene has {known})",
                            m.get_ref()
                        ),
                    ));
                }
                Some(m.get_ref().clone())
            }
            None if matches!(meshes[i.mesh.get_ref()], SceneMesh::Gltf(_)) => None,
            None => {
                return Err(c.error_at(
                    i.mesh.span(),
                    format!("the instance of '{}' needs a material", i.mesh.get_ref()),
                ))
            }
        };
        let scale = c.range(&i.scale, 1e-4, 1e4, "instances.scale")?;
        let [rx, ry, rz] = i.rotation.map(f32::to_radians);
        // X first, then Y, then Z: Z·Y·X applied to the vertex.
        let rotation = lanterna::glam::Quat::from_euler(lanterna::glam::EulerRot::ZYX, rz, ry, rx);
        instances.push((
            i.mesh.get_ref().clone(),
            material,
            Instance::new(Vec3::from(i.translation), rotation, scale),
        ));
    }
    Ok(Scene {
        size: (width, height),
        camera,
        eye,
        view_proj,
        lights,
        ambient,
        materials,
        pbr_materials,
        meshes,
        instances,
        srgb: false,
        background,
        tone_mapping,
        msaa: 1,
    })
}
