//! A glTF model on the GPU, as a building block for an application's own
//! passes: [`GpuModel`] uploads a loaded [`Model`]'s meshes, textures (sRGB
//! where glTF says so, mipmapped where its sampler filters with mips) and
//! samplers, and its materials' uniform buffers, once; each frame it
//! declares its draws into a pass the application owns, with the
//! application's colour and depth attachments, camera and environment.
//!
//! ```no_run
//! use std::sync::Arc;
//! use lanterna::glam::{Mat4, Vec3};
//! use lanterna::graph::{DepthLoad, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
//! use lanterna::vk;
//! use lanterna_passes::lighting::{Ambient, EnvironmentLight, Instance, PbrLighting, SceneUniform};
//! use lanterna_scene::{gltf_model, GpuModel, ModelFrame};
//!
//! let ctx = lanterna::Context::new()?;
//! let loaded = gltf_model::load(std::path::Path::new("model.gltf"))?;
//! let pbr = Arc::new(PbrLighting::new(&ctx)?);
//! let model = GpuModel::new(&ctx, &pbr, &loaded, &[Instance::at(Vec3::ZERO)])?;
//! let (view_proj, eye) = (Mat4::IDENTITY, Vec3::new(0.0, 0.0, 3.0));
//! let ambient = Ambient::Constant(Vec3::splat(0.2));
//! let scene = pbr.scene_buffer(&ctx, &SceneUniform::new(view_proj, eye, &loaded.lights, &ambient)?)?;
//!
//! let mut runner = GraphRunner::new(&ctx)?;
//! let mut g = RenderGraph::new();
//! let color = g.image("color", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 256, 256));
//! let depth = g.image("depth", ImageInfo::new_2d(vk::Format::D32_SFLOAT, 256, 256));
//! let pass = g
//!     .add_pass("main")
//!     .write_color(color, LoadOp::Clear([0.0, 0.0, 0.0, 1.0]))
//!     .depth(depth, DepthLoad::Clear(1.0));
//! // ... the application's own draws on `pass` here, depth-tested with the model's ...
//! model.declare(pass, &ModelFrame::new(&scene, eye));
//! g.output(color, Output::Readback);
//! let image = runner.run(g)?.rgba8(color)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::collections::HashMap;
use std::sync::Arc;

use lanterna::glam::Vec3;
use lanterna::graph::{Draw, PassBuilder};
use lanterna::{vk, Buffer, Context, Image, Indices, Mesh, Result, Sampler, SamplerDesc, Topology};
use lanterna_passes::lighting::{
    AlphaMode, EnvironmentLight, GltfVertex, Instance, Orientation, PbrLighting, PbrMaterial,
    PbrTextures, TextureSlot,
};

use crate::gltf_model::{Animator, Model};

/// How a [`GpuModel`] is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GpuModelOptions {
    /// Frame slots (frames in flight) an animated model keeps a posed
    /// mesh for, so that [`GpuModel::set_time`] never writes what a running
    /// frame reads. 1 for a still model.
    pub frame_slots: usize,
    /// MASK materials drawn with alpha-to-coverage (for a multisampled
    /// target) instead of a cutoff test.
    pub alpha_to_coverage: bool,
}

impl Default for GpuModelOptions {
    fn default() -> Self {
        GpuModelOptions {
            frame_slots: 2,
            alpha_to_coverage: false,
        }
    }
}

/// What one frame's draws of a [`GpuModel`] are lit and seen by.
#[derive(Debug, Clone, Copy)]
pub struct ModelFrame<'a> {
    /// The frame slot (an animated model draws the mesh posed for it).
    pub slot: usize,
    /// The [`SceneUniform`](lanterna_passes::lighting::SceneUniform) buffer:
    /// camera, lights, ambient model.
    pub scene: &'a Buffer,
    /// The environment's images, when the ambient model has them.
    pub light: EnvironmentLight<'a>,
    /// The eye, for ordering blended primitives back to front.
    pub eye: Vec3,
}

impl<'a> ModelFrame<'a> {
    /// Slot 0, no environment images.
    pub fn new(scene: &'a Buffer, eye: Vec3) -> Self {
        ModelFrame {
            slot: 0,
            scene,
            light: EnvironmentLight::default(),
            eye,
        }
    }
}

/// Which of a model's primitives a list of draws holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DrawSet {
    /// Every primitive.
    All,
    /// What a transmissive surface sees through: the opaque and masked
    /// primitives that are not transmissive.
    BeforeTransmission,
    /// The rest, drawn over that: the transmissive primitives, then the
    /// blended ones.
    Transmission,
}

/// One primitive's draw and where it goes in the order blending needs.
pub struct ModelDraw<'a> {
    /// The declared draw.
    pub draw: Draw<'a>,
    /// Whether the material blends (drawn after every opaque one).
    pub blended: bool,
    /// Squared distance from the eye to the primitive's centre (blended
    /// primitives are drawn farthest first).
    pub distance: f32,
}

/// Sorts draws for blending: the opaque and masked ones first, in the
/// order given, then the blended ones from the farthest to the nearest.
/// (A scene of several models sorts all their draws together.)
pub fn sort_for_blending(draws: &mut [ModelDraw<'_>]) {
    draws.sort_by(|a, b| {
        a.blended.cmp(&b.blended).then_with(|| {
            if a.blended {
                b.distance.total_cmp(&a.distance)
            } else {
                std::cmp::Ordering::Equal
            }
        })
    });
}

/// A glTF primitive ready to draw with the metallic–roughness pass.
struct Primitive {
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

/// A glTF model's (or a mesh's) primitives on the GPU: meshes with their
/// instances, textures, samplers and material buffers, drawn with a
/// [`PbrLighting`] into passes the application declares.
pub struct GpuModel {
    pbr: Arc<PbrLighting>,
    primitives: Vec<Primitive>,
    textures: ModelTextures,
    animator: Option<Arc<Animator>>,
}

impl std::fmt::Debug for GpuModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuModel")
            .field("primitives", &self.primitives.len())
            .field("images", &self.textures.images.len())
            .field("samplers", &self.textures.samplers.len())
            .field("animated", &self.animator.is_some())
            .finish()
    }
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

impl GpuModel {
    /// Uploads `model`, drawn at `instances` (each a model-to-world
    /// transform), with the default options.
    pub fn new(
        ctx: &Context,
        pbr: &Arc<PbrLighting>,
        model: &Model,
        instances: &[Instance],
    ) -> Result<Self> {
        Self::with_options(
            ctx,
            pbr,
            "model",
            model,
            instances,
            GpuModelOptions::default(),
        )
    }

    /// [`GpuModel::new`] with options; `name` names its meshes and images
    /// in errors and debug labels. Images are uploaded once per (image,
    /// colour space, mipmaps) and samplers made once per description.
    pub fn with_options(
        ctx: &Context,
        pbr: &Arc<PbrLighting>,
        name: &str,
        model: &Model,
        instances: &[Instance],
        options: GpuModelOptions,
    ) -> Result<Self> {
        let mut out = GpuModel {
            pbr: pbr.clone(),
            primitives: Vec::new(),
            textures: ModelTextures::default(),
            animator: model.animation.clone(),
        };
        let first = instances
            .first()
            .copied()
            .unwrap_or(Instance::at(Vec3::ZERO));
        for p in &model.primitives {
            let meshes = if model.animation.is_some() {
                (0..options.frame_slots.max(1))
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
            let (material, textures) = out.textures.of(ctx, name, model, p)?;
            let mut material = material;
            material.alpha_to_coverage = options.alpha_to_coverage;
            let buffer = pbr.material_buffer(ctx, &material)?;
            out.primitives.push(Primitive {
                meshes,
                material,
                buffer,
                textures,
                mirrored: p.mirrored,
                center: first.matrix().transform_point3(p.center),
            });
        }
        Ok(out)
    }

    /// One untextured mesh (glTF vertices) with `material`, drawn at
    /// `instances`: what a scene file's `model = "pbr"` material on a shape
    /// becomes.
    #[allow(clippy::too_many_arguments)]
    pub fn from_mesh(
        ctx: &Context,
        pbr: &Arc<PbrLighting>,
        name: &str,
        vertices: &[GltfVertex],
        indices: Option<&Indices>,
        topology: Topology,
        mut material: PbrMaterial,
        instances: &[Instance],
        options: GpuModelOptions,
    ) -> Result<Self> {
        material.textures = [None; TextureSlot::COUNT];
        material.alpha_to_coverage = options.alpha_to_coverage;
        let first = instances
            .first()
            .copied()
            .unwrap_or(Instance::at(Vec3::ZERO));
        let centre = bounds_centre(vertices);
        let mesh = Mesh::new(ctx, name, vertices, indices, topology)?
            .with_instances(ctx, name, instances)?;
        let buffer = pbr.material_buffer(ctx, &material)?;
        Ok(GpuModel {
            pbr: pbr.clone(),
            primitives: vec![Primitive {
                meshes: vec![mesh],
                material,
                buffer,
                textures: [None; TextureSlot::COUNT],
                mirrored: false,
                center: first.matrix().transform_point3(centre),
            }],
            textures: ModelTextures::default(),
            animator: None,
        })
    }

    /// How many primitives it draws.
    pub fn primitive_count(&self) -> usize {
        self.primitives.len()
    }

    /// Whether the model is animated ([`GpuModel::set_time`] poses it).
    pub fn is_animated(&self) -> bool {
        self.animator.is_some()
    }

    /// Whether a primitive is KHR_materials_transmission's: such a model
    /// needs the scene behind it first ([`DrawSet`]).
    pub fn has_transmission(&self) -> bool {
        self.primitives
            .iter()
            .any(|p| p.material.transmission > 0.0)
    }

    /// Whether a primitive's material has a KHR_materials_sheen (its
    /// image-based light reads the Charlie-filtered environment).
    pub fn has_sheen(&self) -> bool {
        self.primitives
            .iter()
            .any(|p| p.material.sheen_color.max_element() > 0.0)
    }

    /// Writes the pose at `time` seconds into the meshes of frame slot
    /// `slot`, whose last frame must have finished (see
    /// `GraphRunner::acquire`). A still model ignores it.
    pub fn set_time(&self, slot: usize, time: f32) -> Result<()> {
        let Some(animator) = &self.animator else {
            return Ok(());
        };
        let posed = animator
            .pose(time)
            .map_err(|why| lanterna::Error::InvalidInput {
                what: "the model's animation".to_string(),
                why,
            })?;
        for (p, vertices) in self.primitives.iter().zip(posed) {
            let mesh = &p.meshes[slot % p.meshes.len()];
            if vertices.len() as u32 != mesh.vertex_count() {
                continue; // a pose cannot change the vertex count; skip
            }
            if let Some(b) = mesh.vertex_buffer(0) {
                b.update(0, &lanterna::vertex::vertex_bytes(&vertices))?;
            }
        }
        Ok(())
    }

    /// The draws of `set` for `frame`, in file order, each with its place
    /// in the blending order ([`sort_for_blending`]). Each draw culls back
    /// faces unless its material is double-sided, winds counter-clockwise
    /// (clockwise for a mirrored node), and reads [`GltfVertex`] inputs.
    pub fn draws<'a>(&'a self, frame: &ModelFrame<'a>, set: DrawSet) -> Vec<ModelDraw<'a>> {
        let first =
            |p: &Primitive| p.material.alpha != AlphaMode::Blend && p.material.transmission == 0.0;
        self.primitives
            .iter()
            .filter(|p| match set {
                DrawSet::All => true,
                DrawSet::BeforeTransmission => first(p),
                DrawSet::Transmission => !first(p),
            })
            .map(|p| {
                let mut textures = PbrTextures::default();
                for (k, t) in p.textures.iter().enumerate() {
                    textures.slots[k] =
                        t.map(|(i, s)| (&*self.textures.images[i], &*self.textures.samplers[s]));
                }
                ModelDraw {
                    draw: self.pbr.draw(
                        &p.meshes[frame.slot % p.meshes.len()],
                        frame.scene,
                        &p.material,
                        &p.buffer,
                        &textures,
                        frame.light,
                        Orientation {
                            mirrored: p.mirrored,
                        },
                    ),
                    blended: p.material.alpha == AlphaMode::Blend,
                    distance: p.center.distance_squared(frame.eye),
                }
            })
            .collect()
    }

    /// The surface draws of the primitives that are neither blended nor
    /// transmissive ([`PbrLighting::surface_draw`]): what ray-traced
    /// shadows and occlusion are traced from.
    pub fn surface_draws<'a>(&'a self, frame: &ModelFrame<'a>) -> Vec<Draw<'a>> {
        self.primitives
            .iter()
            .filter(|p| p.material.alpha != AlphaMode::Blend && p.material.transmission == 0.0)
            .map(|p| {
                self.pbr.surface_draw(
                    &p.meshes[frame.slot % p.meshes.len()],
                    frame.scene,
                    &p.material,
                    Orientation {
                        mirrored: p.mirrored,
                    },
                )
            })
            .collect()
    }

    /// Adds every primitive's draw to `pass` (a pass the application
    /// declared, with its colour and depth attachments), the blended ones
    /// last, farthest first. A transmissive primitive sees only what
    /// `frame.light.transmitted` holds (black without it).
    pub fn declare<'g, 'a>(
        &'a self,
        mut pass: PassBuilder<'g, 'a>,
        frame: &ModelFrame<'a>,
    ) -> PassBuilder<'g, 'a> {
        let mut draws = self.draws(frame, DrawSet::All);
        sort_for_blending(&mut draws);
        for d in draws {
            pass = pass.draw(d.draw);
        }
        pass
    }
}

/// The centre of the box around `vertices` (what blended primitives are
/// ordered by).
pub(crate) fn bounds_centre(vertices: &[GltfVertex]) -> Vec3 {
    let (lo, hi) = vertices.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), v| (lo.min(v.position.into()), hi.max(v.position.into())),
    );
    (lo + hi) / 2.0
}

/// Per texture slot: (image, sampler) numbers into a [`ModelTextures`].
pub(crate) type SlotTextures = [Option<(usize, usize)>; TextureSlot::COUNT];

/// A model's images and samplers, each uploaded once: images by (image,
/// colour space, mipmaps), samplers by description.
#[derive(Default)]
pub(crate) struct ModelTextures {
    pub(crate) images: Vec<Arc<Image>>,
    pub(crate) samplers: Vec<Arc<Sampler>>,
    image_of: HashMap<(usize, bool, bool), usize>,
    sampler_of: HashMap<SamplerDesc, usize>,
}

impl ModelTextures {
    /// Primitive `p`'s material and its slots' (image, sampler) numbers
    /// into `images` and `samplers`, uploading what is not there yet
    /// (`name` names the images). A slot whose image could not be decoded
    /// is drawn without its texture.
    pub(crate) fn of(
        &mut self,
        ctx: &Context,
        name: &str,
        model: &Model,
        p: &crate::gltf_model::GltfPrimitive,
    ) -> Result<(PbrMaterial, SlotTextures)> {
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
            let image = match self.image_of.get(&key) {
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
                    self.images.push(Arc::new(image));
                    self.image_of.insert(key, self.images.len() - 1);
                    self.images.len() - 1
                }
            };
            let sampler = match self.sampler_of.get(&t.sampler) {
                Some(&k) => k,
                None => {
                    self.samplers.push(Arc::new(Sampler::new(ctx, t.sampler)?));
                    self.sampler_of.insert(t.sampler, self.samplers.len() - 1);
                    self.samplers.len() - 1
                }
            };
            textures[slot as usize] = Some((image, sampler));
        }
        Ok((material, textures))
    }
}
