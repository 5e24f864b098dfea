//! Ray-traced light in the scene renderer (issue 31): the glTF and
//! `model = "pbr"` primitives' surfaces drawn first (world positions and
//! normals), then shadows of every light (soft for a light with a radius)
//! and ambient occlusion traced from them through one top level of all
//! their primitives, averaged over the frames since the camera last moved,
//! read by the forward pass's metallic–roughness draws at each pixel.
//!
//! What is traced: the opaque and masked glTF and PBR primitives, which
//! both cast and receive (a masked primitive's cut-out parts cast too).
//! Scene-file Phong shapes cast onto them but receive none (the forward
//! Phong pass reads no traced light); Phong materials over glTF meshes
//! neither cast nor receive, and blended and
//! transmissive primitives receive none (the pixel's traced light is of the
//! surface behind them). An animated model is traced in its first pose. A
//! device without ray queries draws today's picture after one line on
//! stderr.

use std::sync::Arc;

use lanterna::graph::{DepthLoad, ImageInfo, LoadOp, RenderGraph};
use lanterna::{vk, AccelerationStructure, Buffer, Context, Feature, Result};
use lanterna_passes::ambient_occlusion::{AmbientOcclusion, Occluded, OcclusionSettings};
use lanterna_passes::lighting::TracedLight;
use lanterna_passes::shadows::{RayTracedShadows, ShadowSettings, Shadowed};
use lanterna_passes::temporal::Accumulation;

use super::gltf_objects::GltfObjects;

/// The scene file's Phong shapes as casters of ray-traced light: a bottom
/// level a shape (opaque), placed at each of its instances. Empty unless
/// the scene traces its light (and the device has ray queries).
pub(super) fn phong_casters(
    ctx: &Context,
    scene: &crate::Scene,
) -> Result<Vec<lanterna::AccelerationInstance>> {
    if !scene.ray_tracing.is_on() || !ctx.features().contains(Feature::RayQuery) {
        return Ok(Vec::new());
    }
    let mut levels: std::collections::BTreeMap<&str, Arc<AccelerationStructure>> =
        std::collections::BTreeMap::new();
    let mut out = Vec::new();
    for (mesh, material, instance) in &scene.instances {
        let phong = material
            .as_ref()
            .is_some_and(|m| scene.materials.contains_key(m));
        let Some(crate::SceneMesh::Shape(shape)) = scene.meshes.get(mesh).filter(|_| phong) else {
            continue;
        };
        let blas = match levels.get(mesh.as_str()) {
            Some(b) => b.clone(),
            None => {
                let (v, i) = super::gltf_objects::shape_geometry(*shape);
                let positions: Vec<[f32; 3]> = v.iter().map(|v| v.position.to_array()).collect();
                let b = AccelerationStructure::bottom_level(ctx, mesh, &positions, &i, true)?;
                levels.insert(mesh.as_str(), b.clone());
                b
            }
        };
        out.push(lanterna::AccelerationInstance::new(
            &blas,
            instance.matrix(),
        ));
    }
    Ok(out)
}

/// The ray-traced light a scene is drawn with: none by default; a scene
/// file's `shadows` and `ambient_occlusion`, `gltf-viewer`'s `--shadows`
/// and `--ao`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RayTracedLighting {
    /// Shadows of every light (directional, point, spot): hard, or soft
    /// for the lights [`ShadowSettings::radii`] gives a radius.
    pub shadows: Option<ShadowSettings>,
    /// Ambient occlusion of the ambient and image-based terms, with its
    /// rays and radius.
    pub ambient_occlusion: Option<OcclusionSettings>,
}

impl RayTracedLighting {
    /// Whether anything is traced.
    pub fn is_on(&self) -> bool {
        self.shadows.is_some() || self.ambient_occlusion.is_some()
    }
}

/// The traced passes, the scene's top level and its surfaces' formats.
pub(super) struct Traced {
    shadows: Option<(RayTracedShadows, ShadowSettings)>,
    occlusion: Option<(AmbientOcclusion, OcclusionSettings)>,
    accumulation: Accumulation,
    tlas: Arc<AccelerationStructure>,
}

/// The surfaces' world positions and normals.
const POSITION_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
const NORMAL_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;

impl Traced {
    /// The passes `settings` asks for and the top level of `gltf`'s
    /// primitives; `None` (after one line on stderr) when the device has no
    /// ray queries, or nothing casts.
    pub(super) fn new(
        ctx: &Context,
        settings: &RayTracedLighting,
        (gltf, phong_casters): (Option<&GltfObjects>, &[lanterna::AccelerationInstance]),
    ) -> Result<Option<Self>> {
        if !settings.is_on() {
            return Ok(None);
        }
        if !ctx.features().contains(Feature::RayQuery) {
            eprintln!(
                "lanterna: warning: this device ({}) has no ray queries: the scene is drawn \
                 without ray-traced shadows and ambient occlusion",
                ctx.device_info().name
            );
            return Ok(None);
        }
        let mut instances = gltf
            .map(GltfObjects::acceleration_instances)
            .unwrap_or_default();
        let receivers = !instances.is_empty();
        instances.extend_from_slice(phong_casters);
        let Some(instances) = Some(instances).filter(|i| receivers && !i.is_empty()) else {
            eprintln!(
                "lanterna: warning: nothing in the scene receives ray-traced light (only glTF \
                 and model = \"pbr\" surfaces do): drawn without it"
            );
            return Ok(None);
        };
        if gltf.is_some_and(GltfObjects::is_animated) {
            eprintln!("lanterna: note: animated models cast ray-traced light in their first pose");
        }
        let tlas = AccelerationStructure::top_level(ctx, "scene", &instances)?;
        Ok(Some(Traced {
            shadows: settings
                .shadows
                .map(|s| RayTracedShadows::new(ctx).map(|p| (p, s)))
                .transpose()?,
            occlusion: settings
                .ambient_occlusion
                .map(|s| AmbientOcclusion::new(ctx).map(|p| (p, s)))
                .transpose()?,
            accumulation: Accumulation::new(ctx)?,
            tlas,
        }))
    }

    /// Declares frame slot `slot`'s surfaces of `gltf` (seen through
    /// `scene`, the frame's scene uniform), and the shadow and occlusion
    /// passes over them, at `size`, averaged with the frames before since
    /// frame 0 of `still` (the frames since the camera or the scene last
    /// moved); returns what the forward draws read.
    pub(super) fn declare<'a>(
        &'a self,
        g: &mut RenderGraph<'a>,
        gltf: &'a GltfObjects,
        (slot, scene, eye): (usize, &'a Buffer, lanterna::glam::Vec3),
        (w, h): (u32, u32),
        still: u32,
    ) -> Result<TracedLight> {
        let position = g.image("traced position", ImageInfo::new_2d(POSITION_FORMAT, w, h));
        let normal = g.image("traced normal", ImageInfo::new_2d(NORMAL_FORMAT, w, h));
        let depth = g.image(
            "traced depth",
            ImageInfo::new_2d(vk::Format::D32_SFLOAT, w, h),
        );
        let clear = LoadOp::Clear([0.0; 4]);
        let mut pass = g
            .add_pass("traced surfaces")
            .write_color(position, clear)
            .write_color(normal, clear)
            .depth(depth, DepthLoad::Clear(1.0));
        for draw in gltf.surface_draws(slot, scene, eye) {
            pass = pass.draw(draw);
        }
        let tlas = (
            &*self.tlas,
            g.import_acceleration_structure("scene", &self.tlas),
        );
        let surfaces = (position, normal);
        let accumulate = Some((&self.accumulation, still));
        let visibility = match &self.shadows {
            Some((pass, settings)) => Some(RayTracedShadows::declare_for(
                g,
                surfaces,
                Shadowed {
                    pass,
                    tlas,
                    settings: *settings,
                    // Hard shadows are exact each frame: nothing to average.
                    accumulate: accumulate.filter(|_| settings.is_soft()),
                },
                scene,
            )?),
            None => None,
        };
        let occlusion = match &self.occlusion {
            Some((pass, settings)) => Some(AmbientOcclusion::declare_for(
                g,
                surfaces,
                Occluded {
                    pass,
                    tlas,
                    settings: *settings,
                    accumulate,
                },
            )?),
            None => None,
        };
        Ok(TracedLight {
            occlusion,
            visibility,
        })
    }
}
