//! Checking what a scene holds: its materials (Phong or PBR, each taking
//! only its model's fields), meshes (shapes and glTF files) and the
//! instances that place them.

use std::collections::BTreeMap;
use std::path::Path;

/// How far from the origin a scene file may place an instance, in each
/// coordinate: far enough for any scene, near enough that its transformed
/// vertices stay finite through projection.
pub const POSITION_LIMIT: f32 = 1e6;

use lanterna_passes::lighting::{Instance, Material, PbrMaterial, Specular};
use toml::Spanned;

use crate::check_text::some_names;
use crate::checker::Checker;
use crate::format::{InstanceDesc, MaterialDesc, MeshDesc, SpecularModel};
use crate::{gltf_model, MeshShape, SceneError, SceneMesh};

/// Phong materials and PBR materials, by name.
pub(crate) type Materials = (BTreeMap<String, Material>, BTreeMap<String, PbrMaterial>);

/// An instance: its mesh's name, its material's (none for a glTF mesh's
/// own), and its placement.
pub(crate) type PlacedInstance = (String, Option<String>, Instance);

impl Checker<'_> {
    /// The materials, each of its model with only its model's fields.
    pub(crate) fn materials(
        &self,
        descs: &BTreeMap<String, Spanned<MaterialDesc>>,
    ) -> Result<Materials, SceneError> {
        let c = self;
        let mut materials = BTreeMap::new();
        let mut pbr_materials = BTreeMap::new();
        for (name, spanned) in descs {
            let m = spanned.get_ref();
            let model = m.model.as_ref().map_or("phong", |s| s.get_ref().as_str());
            // Reflectances are fractions of the light; emission is a
            // radiance.
            let reflectance = |v: [f32; 3], field: &str| {
                c.vec_range(
                    v,
                    spanned.span(),
                    (0.0, 1.0),
                    &format!("materials.{name}.{field}"),
                )
            };
            let emissive = |v: [f32; 3]| {
                c.vec_range(
                    v,
                    spanned.span(),
                    crate::check_view::RADIANCE,
                    &format!("materials.{name}.emission"),
                )
            };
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
                    let base = reflectance(base, "base_color")?;
                    let emission = emissive(m.emission)?;
                    let unit = |v: &Option<Spanned<f32>>, d: f32, what: &str| match v {
                        Some(v) => c.range(v, 0.0, 1.0, &format!("materials.{name}.{what}")),
                        None => Ok(d),
                    };
                    pbr_materials.insert(
                        name.clone(),
                        PbrMaterial {
                            base_color: base.extend(1.0),
                            metallic: unit(&m.metallic, 0.0, "metallic")?,
                            roughness: unit(&m.roughness, 0.5, "roughness")?,
                            emissive: emission,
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
            let diffuse = reflectance(
                m.diffuse.ok_or_else(|| {
                    c.error_at(
                        spanned.span(),
                        format!("materials.{name}: a Phong material needs 'diffuse'"),
                    )
                })?,
                "diffuse",
            )?;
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
                    specular: reflectance(m.specular, "specular")?,
                    exponent,
                    ambient: match m.ambient {
                        Some(a) => reflectance(a, "ambient")?,
                        None => diffuse,
                    },
                    emission: emissive(m.emission)?,
                    model: match m.specular_model {
                        SpecularModel::Phong => Specular::Phong,
                        SpecularModel::BlinnPhong => Specular::BlinnPhong,
                    },
                },
            );
        }
        Ok((materials, pbr_materials))
    }

    /// The meshes: shapes with their sizes, and glTF files (loaded).
    pub(crate) fn meshes(
        &self,
        descs: &BTreeMap<String, MeshDesc>,
    ) -> Result<BTreeMap<String, SceneMesh>, SceneError> {
        let c = self;
        let mut meshes = BTreeMap::new();
        for (name, m) in descs {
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
        Ok(meshes)
    }

    /// The instances, each naming a mesh and (but for a glTF mesh) a
    /// material the scene has.
    pub(crate) fn instances(
        &self,
        descs: &[InstanceDesc],
        meshes: &BTreeMap<String, SceneMesh>,
        (materials, pbr_materials): (&BTreeMap<String, Material>, &BTreeMap<String, PbrMaterial>),
    ) -> Result<Vec<PlacedInstance>, SceneError> {
        let c = self;
        let mut instances = Vec::new();
        for i in descs {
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
                    if !materials.contains_key(m.get_ref())
                        && !pbr_materials.contains_key(m.get_ref())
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
            let [rx, ry, rz] = c
                .vec_range(i.rotation, i.mesh.span(), (-1e4, 1e4), "instances.rotation")?
                .to_array()
                .map(f32::to_radians);
            // X first, then Y, then Z: Z·Y·X applied to the vertex.
            let rotation =
                lanterna::glam::Quat::from_euler(lanterna::glam::EulerRot::ZYX, rz, ry, rx);
            instances.push((
                i.mesh.get_ref().clone(),
                material,
                Instance::new(
                    c.vec_range(
                        i.translation,
                        i.mesh.span(),
                        (-POSITION_LIMIT, POSITION_LIMIT),
                        "instances.translation",
                    )?,
                    rotation,
                    scale,
                ),
            ));
        }
        Ok(instances)
    }
}
