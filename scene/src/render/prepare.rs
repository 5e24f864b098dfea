//! Building a scene renderer's parts from a scene: its ambient light (an
//! environment projected or filtered), one mesh per (mesh, material) pair
//! with its instances (procedural shapes and glTF meshes under a scene
//! material on the forward pass, PBR materials and glTF files' own on the
//! glTF objects), the variants specialized for the scene, and the
//! environment's prefiltered maps and sky.

use std::collections::BTreeMap;
use std::sync::Arc;

use lanterna::glam::Vec3;
use lanterna::{Buffer, Context, Image, Indices, Mesh, Result, Topology};
use lanterna_passes::ibl::{Environment, Ibl};
use lanterna_passes::lighting::variant::{self, VariantDesc};
use lanterna_passes::lighting::{
    Ambient, ForwardLighting, ForwardVariant, Instance, Light, Material, TextureSet,
};
use lanterna_passes::prefilter::{EnvironmentMaps, Prefilter};
use lanterna_passes::shapes::LitVertex;
use lanterna_passes::skybox::Skybox;

use super::gltf_objects::{scene_mesh_geometry, shape_geometry, GltfObjects};
use crate::{AmbientModel, Scene, SceneMesh};

/// The most specialized variants a scene compiles; a scene that would need
/// more (many materials) draws with the generic shaders, which start faster
/// than that many pipelines.
pub const MAX_VARIANTS: usize = 16;

/// One mesh with its instances and material, drawn by the forward pass.
pub(super) struct Prepared {
    pub(super) mesh: Mesh,
    pub(super) material: Buffer,
    /// Its values, which a specialized variant holds as constants.
    pub(super) values: Material,
    pub(super) textures: Option<(Option<Image>, Option<Image>)>,
    /// Every instance of the mesh only moves (no scale, no rotation).
    pub(super) translated: bool,
    pub(super) variant: Option<ForwardVariant>,
}

impl Prepared {
    /// `mesh` with its instances under the scene material `values`, on the
    /// forward pass (untextured, generic until specialized).
    fn forward(
        ctx: &Context,
        forward: &ForwardLighting,
        mesh: Mesh,
        values: Material,
        instances: &[Instance],
    ) -> Result<Self> {
        Ok(Prepared {
            material: forward.material_buffer(ctx, &values)?,
            mesh,
            values,
            textures: None,
            translated: instances.iter().all(Instance::is_translation),
            variant: None,
        })
    }
}

/// Says a slow step on stderr.
fn progress(what: &str) {
    eprintln!("lanterna: {what}");
}

/// The scene's ambient light, with the irradiance cubemap of the cubemap
/// models (an environment projected onto SH or filtered here: slow steps
/// say so on stderr).
pub(super) fn ambient_of(
    ctx: &Context,
    model: &AmbientModel,
) -> Result<(Ambient, Option<Arc<Image>>)> {
    let ibl = Ibl::new(ctx)?;
    Ok(match model {
        AmbientModel::Plain(a) => (*a, None),
        AmbientModel::Sh2(env) => {
            progress("projecting the environment onto spherical harmonics");
            (Ambient::Sh2(ibl.project_sh(ctx, env)?), None)
        }
        AmbientModel::Cubemap(env) => {
            progress("filtering the environment into an irradiance cubemap");
            (
                Ambient::Cubemap(|_| Vec3::ZERO),
                Some(Arc::new(ibl.irradiance_cubemap(ctx, env, 16)?)),
            )
        }
        AmbientModel::Filtered(f) => (Ambient::Cubemap(|_| Vec3::ZERO), Some(f.irradiance.clone())),
    })
}

/// The scene's meshes, one per (mesh, material) pair with its instances:
/// the forward pass's, and the glTF objects (PBR materials and glTF files'
/// own) when there are any.
pub(super) fn objects(
    ctx: &Context,
    forward: &ForwardLighting,
    scene: &Scene,
    (slots, msaa): (usize, u32),
) -> Result<(Vec<Prepared>, Option<GltfObjects>)> {
    // One mesh (with its instances) per (mesh, material) pair.
    let mut groups: BTreeMap<(String, Option<String>), Vec<Instance>> = BTreeMap::new();
    for (mesh, material, t) in &scene.instances {
        groups
            .entry((mesh.clone(), material.clone()))
            .or_default()
            .push(*t);
    }
    let mut prepared = Vec::new();
    let mut gltf: Option<GltfObjects> = None;
    for ((mesh_name, material_name), instances) in &groups {
        let override_material = material_name.as_ref().and_then(|m| scene.materials.get(m));
        let pbr_material = material_name
            .as_ref()
            .and_then(|m| scene.pbr_materials.get(m));
        if let Some(pbr) = pbr_material {
            // A metallic–roughness material from the scene file: the
            // mesh's triangles drawn by the PBR pass.
            let g = match gltf.as_mut() {
                Some(g) => g,
                None => gltf.insert(GltfObjects::new(
                    ctx,
                    slots,
                    msaa > 1,
                    scene.ray_tracing.is_on(),
                )?),
            };
            for (vertices, indices, topology) in scene_mesh_geometry(&scene.meshes[mesh_name]) {
                g.add_mesh(
                    ctx,
                    mesh_name,
                    &vertices,
                    indices.as_ref(),
                    topology,
                    *pbr,
                    instances,
                )?;
            }
            continue;
        }
        match &scene.meshes[mesh_name] {
            SceneMesh::Shape(shape) => {
                let (v, i) = shape_geometry(*shape);
                let mesh = Mesh::new(
                    ctx,
                    mesh_name,
                    &v,
                    Some(&Indices::U32(i)),
                    Topology::TRIANGLE_LIST,
                )?
                .with_instances(ctx, mesh_name, instances)?;
                let values = *override_material
                    .expect("procedural instances have a material (checked at load)");
                prepared.push(Prepared::forward(ctx, forward, mesh, values, instances)?);
            }
            SceneMesh::Gltf(model) => {
                let Some(values) = override_material.copied() else {
                    // The file's own materials: metallic–roughness.
                    if gltf.is_none() {
                        gltf = Some(GltfObjects::new(
                            ctx,
                            slots,
                            msaa > 1,
                            scene.ray_tracing.is_on(),
                        )?);
                    }
                    if let Some(g) = gltf.as_mut() {
                        g.add(ctx, mesh_name, model, instances)?;
                    }
                    continue;
                };
                // A scene file's material over a glTF mesh: the
                // forward (Phong) pass, the primitives' triangles with
                // position, normal and uv.
                for p in &model.primitives {
                    use lanterna::Primitive as Kind;
                    if !matches!(
                        p.topology.primitive,
                        Kind::TriangleList | Kind::TriangleStrip
                    ) {
                        continue;
                    }
                    let v: Vec<LitVertex> = p
                        .vertices
                        .iter()
                        .map(|v| LitVertex {
                            position: v.position.into(),
                            normal: v.normal.into(),
                            uv: v.uv0.into(),
                        })
                        .collect();
                    let mesh = Mesh::new(ctx, mesh_name, &v, p.indices.as_ref(), p.topology)?
                        .with_instances(ctx, mesh_name, instances)?;
                    prepared.push(Prepared::forward(ctx, forward, mesh, values, instances)?);
                }
            }
        }
    }
    Ok((prepared, gltf))
}

/// Specializes each mesh's forward variant for the scene's lights, ambient
/// and its material, unless the scene would need more than
/// [`MAX_VARIANTS`] (it then draws with the generic shaders).
pub(super) fn specialize(
    ctx: &Context,
    forward: &ForwardLighting,
    (lights, ambient): (&[Light], &Ambient),
    prepared: &mut [Prepared],
) -> Result<()> {
    let texture_set = |p: &Prepared| {
        p.textures.as_ref().map(|(d, e)| TextureSet {
            diffuse: d.is_some(),
            emission: e.is_some(),
            normal: false,
        })
    };
    fn desc<'p>(
        lights: &'p [lanterna_passes::lighting::Light],
        ambient: &'p Ambient,
        p: &'p Prepared,
        textures: Option<TextureSet>,
    ) -> VariantDesc<'p> {
        VariantDesc::forward(lights, ambient, &p.values)
            .textured(textures)
            .translated(p.translated)
    }
    let mut keys = std::collections::HashSet::new();
    for p in prepared.iter() {
        keys.insert(variant::defines(&desc(lights, ambient, p, texture_set(p)))?);
    }
    if keys.len() <= MAX_VARIANTS {
        for p in prepared.iter_mut() {
            let v = forward.specialize_desc(ctx, &desc(lights, ambient, p, texture_set(p)))?;
            p.variant = Some(v);
        }
    } else {
        progress(&format!(
            "{} distinct materials, more than {MAX_VARIANTS} specialized variants: \
             drawing with the generic shaders",
            keys.len()
        ));
    }
    Ok(())
}

/// The environment's prefiltered maps (for PBR materials and the sky) and
/// the skybox, where the scene has an environment and something uses them;
/// the sheen's Charlie-filtered cube only where a material has a sheen.
pub(super) fn environment_maps(
    ctx: &Context,
    scene: &Scene,
    (has_gltf, sheen): (bool, bool),
) -> Result<(Option<Arc<EnvironmentMaps>>, Option<Skybox>)> {
    let environment: Option<&Environment> = match &scene.ambient {
        AmbientModel::Sh2(env) | AmbientModel::Cubemap(env) => Some(env),
        AmbientModel::Plain(_) | AmbientModel::Filtered(_) => None,
    };
    let maps = match (environment, &scene.ambient) {
        (_, AmbientModel::Filtered(f)) => Some(f.maps.clone()),
        (Some(env), _) if has_gltf || scene.background => {
            progress("prefiltering the environment for specular light and the sky");
            Some(Arc::new(Prefilter::new(ctx)?.maps_with(ctx, env, sheen)?))
        }
        _ => None,
    };
    let skybox = match &maps {
        Some(_) if scene.background => Some(Skybox::new(ctx)?),
        _ => None,
    };
    Ok((maps, skybox))
}
