//! Rendering a checked scene with the forward lighting pass on the render
//! graph.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::{Duration, Instant};

use std::cell::Cell;
use std::collections::HashMap;

use lanterna::glam::{Mat4, Vec3};
use lanterna::graph::{
    DepthLoad, GraphRunner, ImageHandle, ImageInfo, LoadOp, Output, RenderGraph,
};
use lanterna::Mesh;
use lanterna::{vk, Buffer, Context, Image, Indices, Result, Sampler, SamplerDesc, Topology};
use lanterna_passes::ibl::{Environment, Ibl};
use lanterna_passes::lighting::variant::{self, VariantDesc};
use lanterna_passes::lighting::{
    AlphaMode, Ambient, EnvironmentLight, ForwardLighting, ForwardObject, ForwardVariant,
    GltfVertex, Instance, Material, MaterialTextures, PbrLighting, PbrMaterial, PbrTextures,
    Placement, SceneUniform, Shading, Slot, TextureSet,
};
use lanterna_passes::prefilter::{EnvironmentMaps, Prefilter, LEVELS};
use lanterna_passes::shapes::{cube, plane, torus, uv_sphere, LitVertex};
use lanterna_passes::skybox::Skybox;

use crate::gltf_model::{Animator, Model};
use crate::{AmbientModel, MeshShape, Scene, SceneMesh};

/// What a render measured besides the image.
#[derive(Debug, Clone, Default)]
pub struct RenderStats {
    /// Wall time of each frame after the first, when several were asked for.
    pub frames: Vec<Duration>,
    /// Each pass's GPU time in the last frame, when profiled.
    pub pass_times: Vec<lanterna::graph::PassTime>,
}

struct Prepared {
    mesh: Mesh,
    material: Buffer,
    /// Its values, which a specialized variant holds as constants.
    values: Material,
    textures: Option<(Option<Image>, Option<Image>)>,
    /// Every instance of the mesh only moves (no scale, no rotation).
    translated: bool,
    variant: Option<ForwardVariant>,
}

/// A glTF primitive ready to draw with the metallic–roughness pass.
struct PreparedGltf {
    /// One mesh, or one a frame slot for an animated model (host-visible
    /// vertex buffers, rewritten with the pose of the slot's frame).
    meshes: Vec<Mesh>,
    material: PbrMaterial,
    buffer: Buffer,
    /// (index into `images`, index into `samplers`) by slot.
    textures: [Option<(usize, usize)>; 5],
    mirrored: bool,
    /// World-space centre (of its first instance), for back-to-front order.
    center: Vec3,
}

/// The glTF side of a scene: the PBR pass, the primitives, and the images
/// and samplers they share.
struct GltfObjects {
    pbr: PbrLighting,
    prepared: Vec<PreparedGltf>,
    images: Vec<Image>,
    samplers: Vec<Sampler>,
    /// Frame slots (meshes of animated models are made once a slot).
    slots: usize,
    /// Animated models: their animator and their primitives' range in
    /// `prepared`.
    animated: Vec<(std::sync::Arc<Animator>, std::ops::Range<usize>)>,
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
    fn new(ctx: &Context, slots: usize) -> Result<Self> {
        Ok(GltfObjects {
            pbr: PbrLighting::new(ctx)?,
            prepared: Vec::new(),
            images: Vec::new(),
            samplers: Vec::new(),
            slots: slots.max(1),
            animated: Vec::new(),
        })
    }

    /// Writes the pose of every animated model at `time` into the meshes
    /// of frame slot `slot` (whose last frame must have finished).
    fn set_time(&self, slot: usize, time: f32) -> Result<()> {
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
    fn add_mesh(
        &mut self,
        ctx: &Context,
        name: &str,
        vertices: &[GltfVertex],
        indices: Option<&Indices>,
        topology: Topology,
        mut material: PbrMaterial,
        instances: &[Instance],
    ) -> Result<()> {
        material.textures = [None; 5];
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
        let buffer = self.pbr.gltf_material_buffer(ctx, &material)?;
        self.prepared.push(PreparedGltf {
            meshes: vec![mesh],
            material,
            buffer,
            textures: [None; 5],
            mirrored: false,
            center: first.matrix().transform_point3((lo + hi) / 2.0),
        });
        Ok(())
    }

    /// Uploads `model`'s primitives, drawn at `instances`; images are
    /// uploaded once per (image, colour space, mipmaps) and samplers made
    /// once per description.
    fn add(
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
            let mut textures = [None; 5];
            let mut material = p.material;
            for slot in Slot::ALL {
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
fn scene_mesh_geometry(mesh: &SceneMesh) -> Vec<(Vec<GltfVertex>, Option<Indices>, Topology)> {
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
fn shape_geometry(shape: MeshShape) -> (Vec<LitVertex>, Vec<u32>) {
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

/// The most specialized variants a scene compiles; a scene that would need
/// more (many materials) draws with the generic shaders, which start faster
/// than that many pipelines.
pub const MAX_VARIANTS: usize = 16;

/// Frames in flight of the scene renders (headless and windowed).
pub const FRAMES_IN_FLIGHT: usize = 2;

/// A scene's GPU resources, ready to be declared into frames: meshes,
/// materials, textures, the environment's filtered ambient, and one scene
/// uniform buffer per frame in flight (so a moving camera never writes the
/// bytes a running frame reads).
pub struct SceneRenderer {
    forward: ForwardLighting,
    gltf: Option<GltfObjects>,
    /// The eye of the last camera set (blended primitives sort by it).
    eye: Cell<Vec3>,
    /// The last camera's world to clip (the background's rays).
    view_proj: Cell<Mat4>,
    /// The environment's sky and prefiltered maps, when the scene has an
    /// environment and something uses them (PBR materials, the background).
    maps: Option<EnvironmentMaps>,
    /// Draws the sky behind the scene.
    skybox: Option<Skybox>,
    uniforms: Vec<Buffer>,
    sampler: Sampler,
    prepared: Vec<Prepared>,
    irradiance: Option<Image>,
    lights: Vec<lanterna_passes::lighting::Light>,
    ambient: Ambient,
}

impl SceneRenderer {
    /// Uploads `scene` for a runner with `slots` frames in flight, drawn
    /// with the variants specialized for it (up to [`MAX_VARIANTS`]). Slow
    /// steps (environment filtering) print progress on stderr.
    pub fn new(ctx: &Context, scene: &Scene, slots: usize) -> Result<Self> {
        Self::with_shading(ctx, scene, slots, Shading::Specialized)
    }

    /// [`SceneRenderer::new`] with the generic or the specialized shaders.
    pub fn with_shading(
        ctx: &Context,
        scene: &Scene,
        slots: usize,
        shading: Shading,
    ) -> Result<Self> {
        let forward = ForwardLighting::new(ctx)?;
        let ibl = Ibl::new(ctx)?;
        let progress = |what: &str| eprintln!("lanterna: {what}");
        let (ambient, irradiance) = match &scene.ambient {
            AmbientModel::Plain(a) => (*a, None),
            AmbientModel::Sh2(env) => {
                progress("projecting the environment onto spherical harmonics");
                (Ambient::Sh2(ibl.project_sh(ctx, env)?), None)
            }
            AmbientModel::Cubemap(env) => {
                progress("filtering the environment into an irradiance cubemap");
                (
                    Ambient::Cubemap(|_| Vec3::ZERO),
                    Some(ibl.irradiance_cubemap(ctx, env, 16)?),
                )
            }
        };
        let uniform = SceneUniform::new(scene.view_proj, scene.eye, &scene.lights, &ambient)?;
        let uniforms = (0..slots.max(1))
            .map(|_| forward.scene_buffer(ctx, &uniform))
            .collect::<Result<Vec<_>>>()?;
        let sampler = Sampler::new(ctx, SamplerDesc::LINEAR_REPEAT)?;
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
                    None => gltf.insert(GltfObjects::new(ctx, slots)?),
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
                    let material = forward.material_buffer(ctx, &values)?;
                    prepared.push(Prepared {
                        mesh,
                        material,
                        values,
                        textures: None,
                        translated: instances.iter().all(Instance::is_translation),
                        variant: None,
                    });
                }
                SceneMesh::Gltf(model) => {
                    let Some(values) = override_material.copied() else {
                        // The file's own materials: metallic–roughness.
                        if gltf.is_none() {
                            gltf = Some(GltfObjects::new(ctx, slots)?);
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
                        let material = forward.material_buffer(ctx, &values)?;
                        prepared.push(Prepared {
                            mesh,
                            material,
                            values,
                            textures: None,
                            translated: instances.iter().all(Instance::is_translation),
                            variant: None,
                        });
                    }
                }
            }
        }
        if shading == Shading::Specialized {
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
            for p in &prepared {
                keys.insert(variant::defines(&desc(
                    &scene.lights,
                    &ambient,
                    p,
                    texture_set(p),
                ))?);
            }
            if keys.len() <= MAX_VARIANTS {
                for p in prepared.iter_mut() {
                    let v = forward
                        .specialize_desc(ctx, &desc(&scene.lights, &ambient, p, texture_set(p)))?;
                    p.variant = Some(v);
                }
            } else {
                progress(&format!(
                    "{} distinct materials, more than {MAX_VARIANTS} specialized variants: \
                     drawing with the generic shaders",
                    keys.len()
                ));
            }
        }
        let environment: Option<&Environment> = match &scene.ambient {
            AmbientModel::Sh2(env) | AmbientModel::Cubemap(env) => Some(env),
            AmbientModel::Plain(_) => None,
        };
        let maps = match environment {
            Some(env) if gltf.is_some() || scene.background => {
                progress("prefiltering the environment for specular light and the sky");
                Some(Prefilter::new(ctx)?.maps(ctx, env)?)
            }
            _ => None,
        };
        let skybox = match &maps {
            Some(_) if scene.background => Some(Skybox::new(ctx)?),
            _ => None,
        };
        if maps.is_some() {
            let levels = SceneUniform::new(scene.view_proj, scene.eye, &scene.lights, &ambient)?
                .with_prefiltered(LEVELS);
            for u in &uniforms {
                u.update(0, bytemuck::bytes_of(&levels))?;
            }
        }
        Ok(SceneRenderer {
            forward,
            gltf,
            view_proj: Cell::new(scene.view_proj),
            maps,
            skybox,
            eye: Cell::new(scene.eye),
            uniforms,
            sampler,
            prepared,
            irradiance,
            lights: scene.lights.clone(),
            ambient,
        })
    }

    /// Writes a new camera into the uniform buffer of frame slot `slot`,
    /// whose last frame must have finished (see `GraphRunner::acquire`).
    pub fn set_camera(&self, slot: usize, view_proj: Mat4, eye: Vec3) -> Result<()> {
        let levels = if self.maps.is_some() { LEVELS } else { 0 };
        let uniform = SceneUniform::new(view_proj, eye, &self.lights, &self.ambient)?
            .with_prefiltered(levels);
        self.eye.set(eye);
        self.view_proj.set(view_proj);
        let buffer = &self.uniforms[slot % self.uniforms.len()];
        buffer.update(0, bytemuck::bytes_of(&uniform))
    }

    /// Whether the scene holds animated glTF models ([`SceneRenderer::set_time`]
    /// moves them).
    pub fn is_animated(&self) -> bool {
        self.gltf.as_ref().is_some_and(|g| !g.animated.is_empty())
    }

    /// Poses the animated glTF models at `time` seconds in frame slot
    /// `slot`, whose last frame must have finished (see
    /// `GraphRunner::acquire`): a window plays the animations so.
    pub fn set_time(&self, slot: usize, time: f32) -> Result<()> {
        match &self.gltf {
            Some(g) => g.set_time(slot, time),
            None => Ok(()),
        }
    }

    /// Declares the forward pass of frame slot `slot` into `g`: it clears
    /// `color` (any 8-bit colour image, a swapchain image included) and a
    /// depth buffer of the same size, and draws the scene-file meshes, the
    /// opaque and masked glTF primitives, then the blended ones back to
    /// front (farthest centre first).
    pub fn declare<'a>(&'a self, g: &mut RenderGraph<'a>, slot: usize, color: ImageHandle) {
        let scene = &self.uniforms[slot % self.uniforms.len()];
        let (w, h) = g.image_extent(color);
        let depth = g.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, w, h));
        let mut pass = g
            .add_pass("forward")
            .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
            .depth(depth, DepthLoad::Clear(1.0));
        if let (Some(sky), Some(maps)) = (&self.skybox, &self.maps) {
            pass = pass.draw(sky.draw(&maps.sky, self.view_proj.get(), self.eye.get()));
        }
        for p in &self.prepared {
            let mut o = ForwardObject::new(&p.mesh, &p.material);
            if let Some(v) = &p.variant {
                o = o.variant(v);
            }
            if let Some((d, e)) = &p.textures {
                o = o.textures(MaterialTextures {
                    diffuse: d.as_ref(),
                    emission: e.as_ref(),
                    normal: None,
                    sampler: &self.sampler,
                });
            }
            pass = pass.draw(
                self.forward
                    .object_draw(&o, scene, self.irradiance.as_ref()),
            );
        }
        let Some(gl) = &self.gltf else { return };
        let eye = self.eye.get();
        let mut order: Vec<&PreparedGltf> = gl.prepared.iter().collect();
        // Opaque and masked first (stable: file order), then blended from
        // the farthest to the nearest.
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
        for p in order {
            let mut textures = PbrTextures::default();
            for (k, t) in p.textures.iter().enumerate() {
                textures.slots[k] = t.map(|(i, s)| (&gl.images[i], &gl.samplers[s]));
            }
            pass = pass.draw(gl.pbr.draw_material(
                &p.meshes[slot % p.meshes.len()],
                scene,
                &p.material,
                &p.buffer,
                &textures,
                EnvironmentLight {
                    irradiance: self.irradiance.as_ref(),
                    prefiltered: self.maps.as_ref().map(|m| &m.prefiltered),
                },
                Placement {
                    mirrored: p.mirrored,
                },
            ));
        }
    }
}

/// Renders `scene` headless and reads it back.
pub fn render(ctx: &Context, scene: &Scene) -> Result<image::RgbaImage> {
    Ok(render_frames(ctx, scene, 1, None)?.0)
}

/// Renders `scene` headless with the generic or the specialized shaders.
pub fn render_shaded(ctx: &Context, scene: &Scene, shading: Shading) -> Result<image::RgbaImage> {
    Ok(render_frames_with(ctx, scene, 1, None, shading, false)?.0)
}

/// Renders `scene` `frames` times (the graph rebuilt each frame), timing
/// every frame after the first, writes the frame's graph to `dot` when
/// given, and reads the last frame back. Slow steps print progress on
/// stderr.
pub fn render_frames(
    ctx: &Context,
    scene: &Scene,
    frames: usize,
    dot: Option<&Path>,
) -> Result<(image::RgbaImage, RenderStats)> {
    render_frames_with(ctx, scene, frames, dot, Shading::Specialized, false)
}

/// [`render_frames`] with the generic or the specialized shaders; with
/// `profile`, each pass's GPU time of the last frame goes in the stats.
pub fn render_frames_with(
    ctx: &Context,
    scene: &Scene,
    frames: usize,
    dot: Option<&Path>,
    shading: Shading,
    profile: bool,
) -> Result<(image::RgbaImage, RenderStats)> {
    let progress = |what: &str| eprintln!("lanterna: {what}");
    // The renderer outlives the runner, whose frames borrow it.
    let renderer = SceneRenderer::with_shading(ctx, scene, FRAMES_IN_FLIGHT, shading)?;
    let mut runner = GraphRunner::with_frames(ctx, FRAMES_IN_FLIGHT)?;
    if profile && !runner.set_profiling(true) {
        progress("this device has no timestamps: no per-pass GPU times");
    }
    let (w, h) = scene.size;
    let frame = |readback: bool, slot: usize| {
        let mut g = RenderGraph::new();
        let format = if scene.srgb {
            vk::Format::R8G8B8A8_SRGB
        } else {
            vk::Format::R8G8B8A8_UNORM
        };
        let color = g.image("color", ImageInfo::new_2d(format, w, h));
        renderer.declare(&mut g, slot, color);
        g.output(
            color,
            if readback {
                Output::Readback
            } else {
                Output::Export(None)
            },
        );
        (g, color)
    };
    let mut stats = RenderStats::default();
    for k in 1..frames.max(1) {
        let t = Instant::now();
        let (g, _) = frame(false, runner.next_slot());
        runner.run(g)?;
        runner.wait_idle()?;
        if k > 1 {
            stats.frames.push(t.elapsed());
        }
        if k % 10 == 0 {
            progress(&format!("frame {k} of {frames}"));
        }
    }
    let (mut g, color) = frame(true, runner.next_slot());
    if let Some(path) = dot {
        let plan = runner.plan(&mut g)?;
        std::fs::write(path, g.to_dot(&plan)).map_err(|e| lanterna::Error::InvalidInput {
            what: path.display().to_string(),
            why: e.to_string(),
        })?;
    }
    let t = Instant::now();
    let image = runner.run(g)?.rgba8(color)?;
    if frames > 1 {
        stats.frames.push(t.elapsed());
    }
    stats.pass_times = runner.pass_times().map(<[_]>::to_vec).unwrap_or_default();
    Ok((image, stats))
}
