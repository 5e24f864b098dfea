//! The glTF side of the scene renderer: primitives uploaded for the
//! metallic–roughness pass (images once per colour space and mip choice,
//! samplers once per description), animated models' per-slot meshes, and
//! the frame's draws in the order blending needs.

use std::collections::HashMap;

use lanterna::glam::Vec3;
use lanterna::graph::Draw;
use lanterna::{vk, Buffer, Context, Image, Indices, Mesh, Result, Sampler, SamplerDesc, Topology};
use lanterna_passes::lighting::{
    AlphaMode, EnvironmentLight, GltfVertex, Instance, Orientation, PbrLighting, PbrMaterial,
    PbrTextures, TextureSlot,
};
use lanterna_passes::shapes::{cube, plane, torus, uv_sphere, LitVertex};

use crate::gltf_model::{Animator, Model};
use crate::{MeshShape, SceneMesh};

/// A glTF primitive ready to draw with the metallic–roughness pass.
pub(super) struct PreparedGltf {
    /// One mesh, or one a frame slot for an animated model (host-visible
    /// vertex buffers, rewritten with the pose of the slot's frame).
    meshes: Vec<Mesh>,
    material: PbrMaterial,
    buffer: Buffer,
    /// (index into `images`, index into `samplers`) by slot.
    textures: [Option<(usize, usize)>; TextureSlot::COUNT],
    mirrored: bool,
    /// World-space centre (of its first instance), for back-to-front order.
    center: Vec3,
}

/// The glTF side of a scene: the PBR pass, the primitives, and the images
/// and samplers they share.
pub(super) struct GltfObjects {
    pbr: PbrLighting,
    prepared: Vec<PreparedGltf>,
    images: Vec<Image>,
    samplers: Vec<Sampler>,
    /// Frame slots (meshes of animated models are made once a slot).
    slots: usize,
    /// MASK materials drawn with alpha-to-coverage (the renderer uses MSAA).
    alpha_to_coverage: bool,
    /// Animated models: their animator and their primitives' range in
    /// `prepared`.
    pub(super) animated: Vec<(std::sync::Arc<Animator>, std::ops::Range<usize>)>,
}

/// A mesh whose vertex buffer is host-visible, so that a frame slot's pose
/// can be written into it.
fn host_mesh(
    ctx: &Context,
    name: &str,
    vertices: &[GltfVertex],
    indices: Option<&Indices>,
    topology: Topology,
    instances: &[Instance],
) -> Result<Mesh> {
    let bytes = lanterna::vertex::vertex_bytes(vertices);
    let mut buffer = Buffer::new(
        ctx,
        &lanterna::BufferDesc {
            name,
            size: bytes.len().max(4) as u64,
            usage: vk::BufferUsageFlags::VERTEX_BUFFER,
            location: lanterna::MemoryLocation::CpuToGpu,
        },
    )?;
    buffer.write(0, &bytes)?;
    let indices = indices.map(|i| ctx.upload_indices(name, i)).transpose()?;
    Mesh::from_buffers(
        name,
        buffer,
        lanterna::VertexBinding::per_vertex::<GltfVertex>(0),
        vertices.len() as u32,
        indices,
        topology,
    )
    .with_instances(ctx, name, instances)
}

impl GltfObjects {
    pub(super) fn new(ctx: &Context, slots: usize, alpha_to_coverage: bool) -> Result<Self> {
        Ok(GltfObjects {
            pbr: PbrLighting::new(ctx)?,
            prepared: Vec::new(),
            images: Vec::new(),
            samplers: Vec::new(),
            alpha_to_coverage,
            slots: slots.max(1),
            animated: Vec::new(),
        })
    }

    /// Writes the pose of every animated model at `time` into the meshes
    /// of frame slot `slot` (whose last frame must have finished).
    pub(super) fn set_time(&self, slot: usize, time: f32) -> Result<()> {
        for (animator, range) in &self.animated {
            let posed = animator
                .pose(time)
                .map_err(|why| lanterna::Error::InvalidInput {
                    what: "the model's animation".to_string(),
                    why,
                })?;
            for (p, vertices) in self.prepared[range.clone()].iter().zip(posed) {
                let mesh = &p.meshes[slot % p.meshes.len()];
                if vertices.len() as u32 != mesh.vertex_count() {
                    continue; // a pose cannot change the vertex count; skip
                }
                if let Some(b) = mesh.vertex_buffer(0) {
                    b.update(0, &lanterna::vertex::vertex_bytes(&vertices))?;
                }
            }
        }
        Ok(())
    }

    /// Uploads one untextured mesh with `material`, drawn at `instances`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn add_mesh(
        &mut self,
        ctx: &Context,
        name: &str,
        vertices: &[GltfVertex],
        indices: Option<&Indices>,
        topology: Topology,
        mut material: PbrMaterial,
        instances: &[Instance],
    ) -> Result<()> {
        material.textures = [None; TextureSlot::COUNT];
        let first = instances
            .first()
            .copied()
            .unwrap_or(Instance::at(Vec3::ZERO));
        let (lo, hi) = vertices.iter().fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), v| (lo.min(v.position.into()), hi.max(v.position.into())),
        );
        let mesh = Mesh::new(ctx, name, vertices, indices, topology)?
            .with_instances(ctx, name, instances)?;
        material.alpha_to_coverage = self.alpha_to_coverage;
        let buffer = self.pbr.gltf_material_buffer(ctx, &material)?;
        self.prepared.push(PreparedGltf {
            meshes: vec![mesh],
            material,
            buffer,
            textures: [None; TextureSlot::COUNT],
            mirrored: false,
            center: first.matrix().transform_point3((lo + hi) / 2.0),
        });
        Ok(())
    }

    /// Uploads `model`'s primitives, drawn at `instances`; images are
    /// uploaded once per (image, colour space, mipmaps) and samplers made
    /// once per description.
    pub(super) fn add(
        &mut self,
        ctx: &Context,
        name: &str,
        model: &Model,
        instances: &[Instance],
    ) -> Result<()> {
        let mut images: HashMap<(usize, bool, bool), usize> = HashMap::new();
        let mut samplers: HashMap<SamplerDesc, usize> = HashMap::new();
        let first = instances
            .first()
            .copied()
            .unwrap_or(Instance::at(Vec3::ZERO));
        let first_prepared = self.prepared.len();
        for p in &model.primitives {
            let meshes = if model.animation.is_some() {
                (0..self.slots)
                    .map(|_| {
                        host_mesh(
                            ctx,
                            name,
                            &p.vertices,
                            p.indices.as_ref(),
                            p.topology,
                            instances,
                        )
                    })
                    .collect::<Result<Vec<_>>>()?
            } else {
                vec![
                    Mesh::new(ctx, name, &p.vertices, p.indices.as_ref(), p.topology)?
                        .with_instances(ctx, name, instances)?,
                ]
            };
            let mut textures = [None; TextureSlot::COUNT];
            let mut material = p.material;
            for slot in TextureSlot::ALL {
                let Some(t) = p.textures[slot as usize] else {
                    continue;
                };
                let Some(Some(pixels)) = model.images.get(t.image) else {
                    // An image the gltf crate could not decode into one of
                    // the formats handled: drawn without it.
                    material.textures[slot as usize] = None;
                    continue;
                };
                let key = (t.image, slot.is_srgb(), t.mipmaps());
                let image = match images.get(&key) {
                    Some(&k) => k,
                    None => {
                        let format = if slot.is_srgb() {
                            vk::Format::R8G8B8A8_SRGB
                        } else {
                            vk::Format::R8G8B8A8_UNORM
                        };
                        let image = ctx.upload_texture(
                            &format!("{name} image {}", t.image),
                            format,
                            pixels.dimensions(),
                            pixels.as_raw(),
                            t.mipmaps(),
                        )?;
                        self.images.push(image);
                        images.insert(key, self.images.len() - 1);
                        self.images.len() - 1
                    }
                };
                let sampler = match samplers.get(&t.sampler) {
                    Some(&k) => k,
                    None => {
                        self.samplers.push(Sampler::new(ctx, t.sampler)?);
                        samplers.insert(t.sampler, self.samplers.len() - 1);
                        self.samplers.len() - 1
                    }
                };
                textures[slot as usize] = Some((image, sampler));
            }
            material.alpha_to_coverage = self.alpha_to_coverage;
            let buffer = self.pbr.gltf_material_buffer(ctx, &material)?;
            self.prepared.push(PreparedGltf {
                meshes,
                material,
                buffer,
                textures,
                mirrored: p.mirrored,
                center: first.matrix().transform_point3(p.center),
            });
        }
        if let Some(animator) = &model.animation {
            self.animated
                .push((animator.clone(), first_prepared..self.prepared.len()));
        }
        Ok(())
    }
}

/// A scene mesh's geometry as glTF vertices: a shape's triangles (white,
/// no tangents), or a model's primitives.
pub(super) fn scene_mesh_geometry(
    mesh: &SceneMesh,
) -> Vec<(Vec<GltfVertex>, Option<Indices>, Topology)> {
    match mesh {
        SceneMesh::Shape(shape) => {
            let (v, i) = shape_geometry(*shape);
            let vertices = v
                .iter()
                .map(|v| GltfVertex {
                    position: v.position.to_array(),
                    normal: v.normal.to_array(),
                    uv0: v.uv.to_array(),
                    uv1: v.uv.to_array(),
                    ..GltfVertex::default()
                })
                .map(|v| GltfVertex {
                    color: [1.0; 4],
                    ..v
                })
                .collect();
            vec![(vertices, Some(Indices::U32(i)), Topology::TRIANGLE_LIST)]
        }
        SceneMesh::Gltf(model) => model
            .primitives
            .iter()
            .map(|p| (p.vertices.clone(), p.indices.clone(), p.topology))
            .collect(),
    }
}

/// The vertices and triangle-list indices of a procedural shape.
pub(super) fn shape_geometry(shape: MeshShape) -> (Vec<LitVertex>, Vec<u32>) {
    match shape {
        MeshShape::Sphere {
            radius,
            segments,
            rings,
        } => uv_sphere(radius, segments, rings),
        MeshShape::Plane { size } => plane(size, 0.0),
        MeshShape::Cube { size } => cube(size),
        MeshShape::Torus {
            major,
            minor,
            segments,
            sides,
        } => torus(major, minor, segments, sides),
    }
}

/// Which of a model's primitives a pass draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum DrawSet {
    /// Every primitive.
    All,
    /// What a transmissive surface sees through: the opaque and masked
    /// primitives that are not transmissive.
    BeforeTransmission,
    /// The rest, drawn over that: the transmissive primitives, then the
    /// blended ones.
    Transmission,
}

impl GltfObjects {
    /// Whether a primitive is KHR_materials_transmission's (its scene
    /// renderer then draws in two passes).
    pub(super) fn has_transmission(&self) -> bool {
        self.prepared.iter().any(|p| p.material.transmission > 0.0)
    }

    /// The draws of frame slot `slot` in `set`: the opaque and masked
    /// primitives in file order, then the blended ones from the farthest
    /// centre (seen from `eye`) to the nearest.
    pub(super) fn draws<'a>(
        &'a self,
        slot: usize,
        scene: &'a Buffer,
        light: EnvironmentLight<'a>,
        eye: Vec3,
        set: DrawSet,
    ) -> Vec<Draw<'a>> {
        let first = |p: &PreparedGltf| {
            p.material.alpha != AlphaMode::Blend && p.material.transmission == 0.0
        };
        let mut order: Vec<&PreparedGltf> = self
            .prepared
            .iter()
            .filter(|p| match set {
                DrawSet::All => true,
                DrawSet::BeforeTransmission => first(p),
                DrawSet::Transmission => !first(p),
            })
            .collect();
        order.sort_by(|a, b| {
            let blended = |p: &PreparedGltf| p.material.alpha == AlphaMode::Blend;
            blended(a).cmp(&blended(b)).then_with(|| {
                if blended(a) {
                    let d = |p: &PreparedGltf| p.center.distance_squared(eye);
                    d(b).total_cmp(&d(a))
                } else {
                    std::cmp::Ordering::Equal
                }
            })
        });
        order
            .into_iter()
            .map(|p| {
                let mut textures = PbrTextures::default();
                for (k, t) in p.textures.iter().enumerate() {
                    textures.slots[k] = t.map(|(i, s)| (&self.images[i], &self.samplers[s]));
                }
                self.pbr.draw_material(
                    &p.meshes[slot % p.meshes.len()],
                    scene,
                    &p.material,
                    &p.buffer,
                    &textures,
                    light,
                    Orientation {
                        mirrored: p.mirrored,
                    },
                )
            })
            .collect()
    }
}
