//! The forward lighting pass: every light, the scene's ambient model and
//! the material's emission, per fragment, as docs/lighting.md writes them.

use bytemuck::{Pod, Zeroable};
use lanterna::glam::{Mat4, Quat, Vec3};
use lanterna::graph::Draw;
use lanterna::Mesh;
use lanterna::{
    vk, Buffer, BufferDesc, Context, Image, MemoryLocation, Result, Sampler, SamplerDesc,
    ShaderModule, Vertex,
};

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

pub use super::equations::MAX_LIGHTS;
use super::equations::{Ambient, Light, Material, Specular};
use super::variant::{self, TextureSet, VariantDesc};

/// One light as the shader reads it (std140).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuLight {
    /// xyz: position, or the unit vector toward a directional light; w: type
    /// (0 directional, 1 point, 2 spot).
    pub position: [f32; 4],
    /// rgb: color; a: range.
    pub color: [f32; 4],
    /// xyz: spot direction; w: cos of the inner cone.
    pub direction: [f32; 4],
    /// x: cos of the outer cone.
    pub params: [f32; 4],
}

/// The scene uniform block `Scene` (std140, 752 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct SceneUniform {
    /// World to clip space (Vulkan: y down, depth 0..1).
    pub view_proj: [[f32; 4]; 4],
    /// Eye position (xyz).
    pub eye: [f32; 4],
    /// Ambient parameters, by model (see [`SceneUniform::new`]).
    pub ambient: [[f32; 4]; 9],
    /// x: light count; y: ambient model (0 constant, 1 hemispheric, 2 SH1,
    /// 3 SH2, 4 cubemap); z: levels of the prefiltered environment (0: none).
    pub counts: [u32; 4],
    /// The lights.
    pub lights: [GpuLight; MAX_LIGHTS],
}

fn v4(v: Vec3, w: f32) -> [f32; 4] {
    [v.x, v.y, v.z, w]
}

impl SceneUniform {
    /// Says the metallic–roughness draws sample a prefiltered environment
    /// of `levels` levels (0: none; `S` is then the ambient model at `r`).
    pub fn with_prefiltered(mut self, levels: u32) -> Self {
        self.counts[2] = levels;
        self
    }

    /// Packs a camera, up to [`MAX_LIGHTS`] lights and an ambient model.
    pub fn new(view_proj: Mat4, eye: Vec3, lights: &[Light], ambient: &Ambient) -> Result<Self> {
        if lights.len() > MAX_LIGHTS {
            return Err(lanterna::Error::InvalidInput {
                what: format!("{} lights", lights.len()),
                why: format!("the forward pass takes at most {MAX_LIGHTS}"),
            });
        }
        let mut u = SceneUniform::zeroed();
        u.view_proj = view_proj.to_cols_array_2d();
        u.eye = v4(eye, 1.0);
        u.counts = [lights.len() as u32, 0, 0, 0];
        let (model, params): (u32, Vec<Vec3>) = match *ambient {
            Ambient::Constant(c) => (0, vec![c]),
            Ambient::Hemispheric {
                up,
                down,
                direction,
            } => (1, vec![up, down, direction.normalize()]),
            Ambient::Sh1 { base, delta } => (2, vec![base, delta[0], delta[1], delta[2]]),
            Ambient::Sh2(l) => (3, l.to_vec()),
            Ambient::Cubemap(_) => (4, Vec::new()),
        };
        u.counts[1] = model;
        for (slot, p) in u.ambient.iter_mut().zip(params) {
            *slot = v4(p, 0.0);
        }
        for (slot, light) in u.lights.iter_mut().zip(lights) {
            let p = light.packed();
            *slot = GpuLight {
                position: v4(p.position, p.kind as f32),
                color: v4(p.color, p.range),
                direction: v4(p.direction, p.cos_inner),
                params: [p.cos_outer, 0.0, 0.0, 0.0],
            };
        }
        Ok(u)
    }
}

/// The material uniform block `Material` (std140, 80 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct MaterialUniform {
    /// `m_D`.
    pub diffuse: [f32; 4],
    /// `m_S`; a: `γ`.
    pub specular: [f32; 4],
    /// `m_A`.
    pub ambient: [f32; 4],
    /// `m_E`.
    pub emission: [f32; 4],
    /// x: 1 for Blinn–Phong.
    pub flags: [u32; 4],
}

impl From<&Material> for MaterialUniform {
    fn from(m: &Material) -> Self {
        MaterialUniform {
            diffuse: v4(m.diffuse, 1.0),
            specular: v4(m.specular, m.exponent),
            ambient: v4(m.ambient, 1.0),
            emission: v4(m.emission, 1.0),
            flags: [(m.model == Specular::BlinnPhong) as u32, 0, 0, 0],
        }
    }
}

/// A per-instance transform: uniform scale, then rotation, then
/// translation (feeds `inOffset`, `inScale` and `inRotation`). The scale is
/// uniform so that rotating the normals is all their transform needs.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Vertex)]
pub struct Instance {
    /// World-space offset of the instance.
    pub offset: Vec3,
    /// Uniform scale.
    pub scale: f32,
    /// Rotation (a unit quaternion).
    pub rotation: Quat,
}

impl Instance {
    /// Whether it only moves (scale 1, no rotation): what
    /// [`VariantDesc::translated`] asks of every instance.
    pub fn is_translation(&self) -> bool {
        self.scale == 1.0 && self.rotation == Quat::IDENTITY
    }

    /// An instance moved to `offset`, unrotated and unscaled.
    pub fn at(offset: Vec3) -> Self {
        Instance {
            offset,
            scale: 1.0,
            rotation: Quat::IDENTITY,
        }
    }

    /// An instance scaled by `scale`, rotated by `rotation`, then moved to
    /// `offset`.
    pub fn new(offset: Vec3, rotation: Quat, scale: f32) -> Self {
        Instance {
            offset,
            scale,
            rotation,
        }
    }

    /// The instance's transform as a matrix (what the vertex shader does).
    pub fn matrix(&self) -> glam::Mat4 {
        Mat4::from_scale_rotation_translation(Vec3::splat(self.scale), self.rotation, self.offset)
    }
}

/// A variant's preprocessor macros: its cache key.
type VariantKey = Vec<(&'static str, String)>;

/// The forward lighting pass: its shaders, and uniform buffers for scenes
/// and materials. Scenes with the cubemap ambient model draw with
/// [`ForwardLighting::draw_with_irradiance`]; the others bind a 1×1 black
/// cubemap in its place.
///
/// Two kinds of shaders draw the same equation: the generic ones read the
/// lights, the ambient model and the material from the uniform buffers
/// (any scene, changed every frame if need be), and the variants of
/// [`ForwardLighting::specialize`] have them as constants (one compiled
/// shader per scene and material; only the camera is read from `scene`),
/// several times cheaper per pixel.
#[derive(Debug)]
pub struct ForwardLighting {
    vertex: ShaderModule,
    fragment: ShaderModule,
    textured_vertex: ShaderModule,
    textured_fragment: ShaderModule,
    relative_vertex: Mutex<[Option<Arc<ShaderModule>>; 3]>,
    variants: Mutex<HashMap<VariantKey, Arc<ShaderModule>>>,
    black_cube: Image,
    white: Image,
    flat_normal: Image,
    linear: Sampler,
}

/// A forward variant: shaders compiled for one scene (lights, ambient
/// model) and one material; see [`ForwardLighting::specialize`].
#[derive(Debug, Clone)]
pub struct ForwardVariant {
    vertex: Arc<ShaderModule>,
    fragment: Arc<ShaderModule>,
    textured: bool,
}

impl ForwardVariant {
    /// Whether it draws meshes of [`TangentVertex`] with textures.
    pub fn is_textured(&self) -> bool {
        self.textured
    }

    /// Its fragment shader.
    pub fn fragment(&self) -> &ShaderModule {
        &self.fragment
    }
}

/// The SPEC's vertex with a tangent, for normal mapping: 64 bytes with
/// `tangent` at offset 32 (glam's `Vec4` is 16-byte aligned).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Vertex)]
pub struct TangentVertex {
    /// Position; feeds `inPosition`.
    pub position: Vec3,
    /// Unit normal; feeds `inNormal`.
    pub normal: Vec3,
    /// Unit tangent along +u, w = ±1 handedness; feeds `inTangent`.
    pub tangent: lanterna::glam::Vec4,
    /// Texture coordinates; feeds `inUV`.
    pub uv: lanterna::glam::Vec2,
}

/// The textures of a material (each optional) and the sampler that reads
/// them. The images are in `SHADER_READ_ONLY_OPTIMAL` (as
/// `Context::upload_rgba8` leaves them).
#[derive(Debug, Clone, Copy)]
pub struct MaterialTextures<'a> {
    /// Multiplies `m_D` and `m_A`.
    pub diffuse: Option<&'a Image>,
    /// Multiplies `m_E`.
    pub emission: Option<&'a Image>,
    /// Tangent-space normals (`rgb = n * 0.5 + 0.5`).
    pub normal: Option<&'a Image>,
    /// How they are sampled.
    pub sampler: &'a Sampler,
}

pub(super) fn uniform(ctx: &Context, name: &str, bytes: &[u8]) -> Result<Buffer> {
    let mut b = Buffer::new(
        ctx,
        &BufferDesc {
            name,
            size: bytes.len() as u64,
            usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
            location: MemoryLocation::CpuToGpu,
        },
    )?;
    b.write(0, bytes)?;
    Ok(b)
}

impl ForwardLighting {
    /// Loads the shaders.
    pub fn new(ctx: &Context) -> Result<Self> {
        let black_cube = super::black_cube(ctx)?;
        let pixel = |c: [u8; 4]| image::RgbaImage::from_pixel(1, 1, image::Rgba(c));
        Ok(ForwardLighting {
            vertex: ShaderModule::new(ctx, "forward.vert", lanterna_shaders::FORWARD_VERT)?,
            fragment: ShaderModule::new(ctx, "forward.frag", lanterna_shaders::FORWARD_FRAG)?,
            textured_vertex: ShaderModule::new(
                ctx,
                "forward_textured.vert",
                lanterna_shaders::FORWARD_TEXTURED_VERT,
            )?,
            textured_fragment: ShaderModule::new(
                ctx,
                "forward_textured.frag",
                lanterna_shaders::FORWARD_TEXTURED_FRAG,
            )?,
            relative_vertex: Mutex::new([None, None, None]),
            variants: Mutex::new(HashMap::new()),
            white: ctx.upload_rgba8("white", &pixel([255, 255, 255, 255]))?,
            flat_normal: ctx.upload_rgba8("flat normal", &pixel([128, 128, 255, 255]))?,
            black_cube,
            linear: Sampler::new(ctx, SamplerDesc::LINEAR_CLAMP)?,
        })
    }

    /// Compiles (once per distinct scene and material; cached) the variant
    /// for `lights`, `ambient` and `material`, sampling the textures in
    /// `textures` (`None`: the untextured shaders). Only the camera of the
    /// scene buffer a variant draws with is read: a change of lights or
    /// material needs a new variant (or the generic shaders). Fails on more
    /// than [`MAX_LIGHTS`] lights or values that are not finite.
    pub fn specialize(
        &self,
        ctx: &Context,
        lights: &[Light],
        ambient: &Ambient,
        material: &Material,
        textures: Option<TextureSet>,
    ) -> Result<ForwardVariant> {
        self.specialize_desc(
            ctx,
            &VariantDesc::forward(lights, ambient, material).textured(textures),
        )
    }

    /// [`ForwardLighting::specialize`] from a whole [`VariantDesc`] (which
    /// may also say that every instance is a translation alone). `desc`
    /// must have a material.
    pub fn specialize_desc(&self, ctx: &Context, desc: &VariantDesc<'_>) -> Result<ForwardVariant> {
        if desc.material.is_none() {
            return Err(lanterna::Error::InvalidInput {
                what: "forward variant".to_string(),
                why: "it needs the material (DeferredLighting::specialize makes variants \
                      without one)"
                    .to_string(),
            });
        }
        let key = variant::defines(desc)?;
        let textured = desc.textures.is_some();
        let slot = if textured {
            2
        } else {
            desc.translated as usize
        };
        let vertex = {
            let mut vs = self
                .relative_vertex
                .lock()
                .unwrap_or_else(|p| p.into_inner());
            match &vs[slot] {
                Some(v) => v.clone(),
                None => {
                    let name = if textured {
                        "forward_textured.vert (specialized)"
                    } else {
                        "forward.vert (specialized)"
                    };
                    let v = Arc::new(ShaderModule::new(
                        ctx,
                        name,
                        &variant::vertex_spirv(textured, desc.translated)?,
                    )?);
                    vs[slot] = Some(v.clone());
                    v
                }
            }
        };
        let mut variants = self.variants.lock().unwrap_or_else(|p| p.into_inner());
        let fragment = match variants.get(&key) {
            Some(f) => f.clone(),
            None => {
                let name = if textured {
                    "forward_textured.frag (specialized)"
                } else {
                    "forward.frag (specialized)"
                };
                let f = Arc::new(ShaderModule::new(
                    ctx,
                    name,
                    &variant::fragment_spirv(desc)?,
                )?);
                variants.insert(key, f.clone());
                f
            }
        };
        Ok(ForwardVariant {
            vertex,
            fragment,
            textured,
        })
    }

    /// Specialized fragment shaders compiled so far.
    pub fn variant_count(&self) -> usize {
        self.variants.lock().map(|v| v.len()).unwrap_or(0)
    }

    /// The declared draw of `mesh` with a [`ForwardVariant`]: what the
    /// generic draws bind, less what the variant does not read (`scene`
    /// supplies the camera; the material's and the lights' values are the
    /// variant's own). `irradiance` serves the cubemap ambient model,
    /// `textures` a textured variant. Vertex inputs, culling and winding
    /// as [`ForwardLighting::draw`] (or [`ForwardLighting::draw_textured`]
    /// for a textured variant).
    pub fn draw_variant<'a>(
        &'a self,
        variant: &'a ForwardVariant,
        mesh: &'a Mesh,
        scene: &'a Buffer,
        material: &'a Buffer,
        irradiance: Option<&'a Image>,
        textures: Option<MaterialTextures<'a>>,
    ) -> Draw<'a> {
        let declared = |name: &str| {
            variant.vertex.reflection().descriptor(name).is_some()
                || variant.fragment.reflection().descriptor(name).is_some()
        };
        let t = textures;
        let images = [
            ("irradiance", irradiance.unwrap_or(&self.black_cube)),
            (
                "diffuseTexture",
                t.and_then(|t| t.diffuse).unwrap_or(&self.white),
            ),
            (
                "emissionTexture",
                t.and_then(|t| t.emission).unwrap_or(&self.white),
            ),
            (
                "normalTexture",
                t.and_then(|t| t.normal).unwrap_or(&self.flat_normal),
            ),
        ];
        let mut draw =
            Draw::new(&variant.vertex, &variant.fragment, mesh).cull(vk::CullModeFlags::BACK);
        for (name, buffer) in [("scene", scene), ("material", material)] {
            if declared(name) {
                draw = draw.buffer(name, buffer);
            }
        }
        for (name, image) in images {
            if declared(name) {
                draw = draw.external_image(name, image);
            }
        }
        let samplers = [
            ("linear", &self.linear),
            (
                "materialSampler",
                t.map(|t| t.sampler).unwrap_or(&self.linear),
            ),
        ];
        for (name, sampler) in samplers {
            if declared(name) {
                draw = draw.sampler(name, sampler);
            }
        }
        draw
    }

    /// A uniform buffer holding `scene`.
    pub fn scene_buffer(&self, ctx: &Context, scene: &SceneUniform) -> Result<Buffer> {
        uniform(ctx, "scene", bytemuck::bytes_of(scene))
    }

    /// A uniform buffer holding `material`.
    pub fn material_buffer(&self, ctx: &Context, material: &Material) -> Result<Buffer> {
        uniform(
            ctx,
            "material",
            bytemuck::bytes_of(&MaterialUniform::from(material)),
        )
    }

    /// The declared draw of `mesh` lit by `scene` with `material`. Add it
    /// to a graphics pass with `PassBuilder::draw`.
    ///
    /// - **Vertex inputs** (`shaders/glsl/forward.vert`): binding 0 per
    ///   vertex `vec3 inPosition` (location 0), `vec3 inNormal` (1),
    ///   `vec2 inUV` (2), as [`LitVertex`](crate::shapes::LitVertex) lays
    ///   them out; binding 1 per instance, [`Instance`]: `vec3 inOffset` (3),
    ///   `float inScale` (4), `vec4 inRotation` (5, a quaternion). A mesh
    ///   without an instance buffer is refused when the graph builds the
    ///   pipeline, naming the missing inputs.
    /// - **Culling and winding**: back faces are culled; front faces are
    ///   counter-clockwise as the framebuffer sees them (Vulkan's y points
    ///   down, so counter-clockwise seen from the camera with a projection
    ///   that flips y, as glam's `vulkan::perspective` does). A floor wound
    ///   the other way vanishes: give it the other winding, call
    ///   `.front_face(vk::FrontFace::CLOCKWISE)` on the returned draw, or
    ///   `.cull(vk::CullModeFlags::NONE)` to draw both faces (a back face
    ///   is then lit with its front's normal, not flipped).
    pub fn draw<'a>(&'a self, mesh: &'a Mesh, scene: &'a Buffer, material: &'a Buffer) -> Draw<'a> {
        self.draw_with_irradiance(mesh, scene, material, &self.black_cube)
    }

    /// The declared draw of a mesh of [`TangentVertex`] vertices (with an
    /// [`Instance`] binding) whose material has textures. Inputs
    /// (`shaders/glsl/forward_textured.vert`): `vec3 inPosition` (0),
    /// `vec3 inNormal` (1), `vec4 inTangent` (2), `vec2 inUV` (3), then the
    /// instance's `vec3 inOffset` (4), `float inScale` (5), `vec4
    /// inRotation` (6). Culling and winding as [`ForwardLighting::draw`].
    pub fn draw_textured<'a>(
        &'a self,
        mesh: &'a Mesh,
        scene: &'a Buffer,
        material: &'a Buffer,
        textures: MaterialTextures<'a>,
    ) -> Draw<'a> {
        Draw::new(&self.textured_vertex, &self.textured_fragment, mesh)
            .buffer("scene", scene)
            .buffer("material", material)
            .external_image("irradiance", &self.black_cube)
            .sampler("linear", &self.linear)
            .external_image("diffuseTexture", textures.diffuse.unwrap_or(&self.white))
            .external_image("emissionTexture", textures.emission.unwrap_or(&self.white))
            .external_image(
                "normalTexture",
                textures.normal.unwrap_or(&self.flat_normal),
            )
            .sampler("materialSampler", textures.sampler)
            .cull(vk::CullModeFlags::BACK)
    }

    /// Like [`ForwardLighting::draw`], with an irradiance cubemap (in
    /// `SHADER_READ_ONLY_OPTIMAL`) for the cubemap ambient model.
    pub fn draw_with_irradiance<'a>(
        &'a self,
        mesh: &'a Mesh,
        scene: &'a Buffer,
        material: &'a Buffer,
        irradiance: &'a Image,
    ) -> Draw<'a> {
        Draw::new(&self.vertex, &self.fragment, mesh)
            .buffer("scene", scene)
            .buffer("material", material)
            .external_image("irradiance", irradiance)
            .sampler("linear", &self.linear)
            .cull(vk::CullModeFlags::BACK)
    }
}
