//! The deferred lighting pass: a geometry pass writes position, normal and
//! every material term to a G-buffer; a fullscreen pass evaluates the same
//! equation as the forward pass (shaders/glsl/lighting.glsl) per pixel.

use lanterna::graph::{DepthLoad, ImageHandle, ImageInfo, LoadOp, RenderGraph};
use lanterna::Mesh;
use lanterna::{vk, Buffer, Context, Image, Result, Sampler, SamplerDesc, ShaderModule, Topology};

/// The most point lights [`DeferredLighting::declare_many`] shades with.
pub const MAX_POINT_LIGHTS: usize = 256;

/// A point light of [`DeferredLighting::declare_many`]: docs/lighting.md's point
/// light (range attenuation `clamp(1 − (d/range)⁴)² / d²`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLight {
    /// World position.
    pub position: lanterna::glam::Vec3,
    /// Colour (radiant intensity).
    pub color: lanterna::glam::Vec3,
    /// Range.
    pub range: f32,
}

/// G-buffer formats: position, normal, diffuse (+ Blinn flag), specular
/// (+ γ), ambient, emission.
pub const GBUFFER_FORMATS: [vk::Format; 6] = [
    vk::Format::R16G16B16A16_SFLOAT,
    vk::Format::R16G16B16A16_SFLOAT,
    vk::Format::R8G8B8A8_UNORM,
    vk::Format::R16G16B16A16_SFLOAT,
    vk::Format::R16G16B16A16_SFLOAT,
    vk::Format::R16G16B16A16_SFLOAT,
];

const NAMES: [&str; 6] = [
    "gPosition",
    "gNormal",
    "gDiffuse",
    "gSpecular",
    "gAmbient",
    "gEmission",
];

/// What [`DeferredLighting::declare_traced`] traces: occlusion, shadows,
/// either or both.
#[derive(Debug, Clone, Copy, Default)]
pub struct Traced<'a> {
    /// Ray-traced ambient occlusion.
    pub occlusion: Option<crate::ambient_occlusion::Occluded<'a>>,
    /// Ray-traced shadows, hard or soft.
    pub shadows: Option<crate::shadows::Shadowed<'a>>,
}

/// The images of [`DeferredLighting::declare_traced`].
#[derive(Debug, Clone, Copy)]
pub struct Lit {
    /// The shaded picture (`R8G8B8A8_UNORM`).
    pub lit: ImageHandle,
    /// The occlusion it was shaded with, when traced.
    pub occlusion: Option<ImageHandle>,
    /// The lights' visibility it was shaded with, when traced.
    pub visibility: Option<crate::shadows::Visibility>,
}

/// A deferred shading shader compiled for one scene's lights and ambient
/// model; see [`DeferredLighting::specialize`].
#[derive(Debug, Clone)]
pub struct DeferredVariant {
    fragment: std::sync::Arc<ShaderModule>,
}

/// Shaders and fixed resources of the deferred lighting pass.
#[derive(Debug)]
pub struct DeferredLighting {
    geometry_vs: ShaderModule,
    geometry_fs: ShaderModule,
    fullscreen_vs: ShaderModule,
    shade_fs: ShaderModule,
    /// `deferred_shade_occluded.frag`, `_shadowed.frag`, `_traced.frag`:
    /// the ambient term times occlusion, lights where seen, both.
    shade_occluded_fs: ShaderModule,
    shade_shadowed_fs: ShaderModule,
    shade_traced_fs: ShaderModule,
    many_fs: ShaderModule,
    fullscreen: Mesh,
    black_cube: Image,
    linear: Sampler,
    /// The geometry pass's face culling.
    cull: vk::CullModeFlags,
}

impl DeferredLighting {
    /// The geometry pass's face culling: `BACK` (the default), or `NONE`
    /// for surfaces seen from both sides (a back face is then lit with its
    /// front's normal: give a two-sided surface both windings in its mesh
    /// for light on both sides).
    pub fn set_cull(&mut self, cull: vk::CullModeFlags) {
        self.cull = cull;
    }

    /// Loads the shaders.
    pub fn new(ctx: &Context) -> Result<Self> {
        use lanterna_shaders as s;
        let black_cube = super::black_cube(ctx)?;
        Ok(DeferredLighting {
            geometry_vs: ShaderModule::new(ctx, "forward.vert", s::FORWARD_VERT)?,
            geometry_fs: ShaderModule::new(ctx, "gbuffer_lit.frag", s::GBUFFER_LIT_FRAG)?,
            fullscreen_vs: ShaderModule::new(ctx, "fullscreen.vert", s::FULLSCREEN_VERT)?,
            shade_fs: ShaderModule::new(ctx, "deferred_shade.frag", s::DEFERRED_SHADE_FRAG)?,
            shade_occluded_fs: ShaderModule::new(
                ctx,
                "deferred_shade_occluded.frag",
                s::DEFERRED_SHADE_OCCLUDED_FRAG,
            )?,
            shade_shadowed_fs: ShaderModule::new(
                ctx,
                "deferred_shade_shadowed.frag",
                s::DEFERRED_SHADE_SHADOWED_FRAG,
            )?,
            shade_traced_fs: ShaderModule::new(
                ctx,
                "deferred_shade_traced.frag",
                s::DEFERRED_SHADE_TRACED_FRAG,
            )?,
            many_fs: ShaderModule::new(ctx, "deferred_many.frag", s::DEFERRED_MANY_FRAG)?,
            fullscreen: Mesh::procedural(3, Topology::TRIANGLE_LIST),
            black_cube,
            linear: Sampler::new(ctx, SamplerDesc::LINEAR_CLAMP)?,
            cull: vk::CullModeFlags::BACK,
        })
    }

    /// The shading pass's fragment shader compiled for `lights` and
    /// `ambient` (as constants; the material still comes from the
    /// G-buffer). Declare with [`DeferredLighting::declare_with`].
    pub fn specialize(
        &self,
        ctx: &Context,
        lights: &[super::Light],
        ambient: &super::Ambient,
    ) -> Result<DeferredVariant> {
        let words = super::variant::fragment_spirv(&super::variant::VariantDesc::deferred(
            lights, ambient,
        ))?;
        Ok(DeferredVariant {
            fragment: std::sync::Arc::new(ShaderModule::new(
                ctx,
                "deferred_shade.frag (specialized)",
                &words,
            )?),
        })
    }

    /// Declares the geometry pass (every `(mesh, material)` of `objects`,
    /// meshes with an [`Instance`](super::Instance) binding) and the shading
    /// pass into `graph`; returns the lit `R8G8B8A8_UNORM` image. `scene` is
    /// a [`SceneUniform`](super::SceneUniform) buffer; `irradiance` serves the
    /// cubemap ambient model.
    ///
    /// The geometry pass draws with `shaders/glsl/forward.vert`: the vertex
    /// inputs of [`ForwardLighting::draw`](super::ForwardLighting::draw)
    /// (`vec3 inPosition` 0, `vec3 inNormal` 1, `vec2 inUV` 2, then the
    /// instance's 3–5), back faces culled (see [`DeferredLighting::set_cull`]),
    /// front faces counter-clockwise.
    pub fn declare<'a>(
        &'a self,
        graph: &mut RenderGraph<'a>,
        size: (u32, u32),
        scene: &'a Buffer,
        objects: &[(&'a Mesh, &'a Buffer)],
        irradiance: Option<&'a Image>,
    ) -> ImageHandle {
        self.declare_with(None, graph, size, scene, objects, irradiance)
    }

    /// A storage buffer of point lights for [`DeferredLighting::declare_many`]:
    /// up to [`MAX_POINT_LIGHTS`] (the Scene block holds eight).
    pub fn point_lights(&self, ctx: &Context, lights: &[PointLight]) -> Result<Buffer> {
        if lights.len() > MAX_POINT_LIGHTS {
            return Err(lanterna::Error::InvalidInput {
                what: format!("{} point lights", lights.len()),
                why: format!("the deferred shading pass takes at most {MAX_POINT_LIGHTS}"),
            });
        }
        let mut bytes: Vec<u8> = Vec::with_capacity(16 + 32 * MAX_POINT_LIGHTS);
        for v in [lights.len() as u32, 0, 0, 0] {
            bytes.extend(v.to_le_bytes());
        }
        for l in lights {
            let p = l.position;
            let c = l.color;
            for f in [p.x, p.y, p.z, l.range, c.x, c.y, c.z, 0.0] {
                bytes.extend(f.to_le_bytes());
            }
        }
        // The block's array is fixed-size (naga's GLSL front end cannot
        // read a runtime-sized array beside other members).
        bytes.resize(16 + 32 * MAX_POINT_LIGHTS, 0);
        let mut b = lanterna::Buffer::new(
            ctx,
            &lanterna::BufferDesc {
                name: "point lights",
                size: bytes.len() as u64,
                usage: vk::BufferUsageFlags::STORAGE_BUFFER,
                location: lanterna::MemoryLocation::CpuToGpu,
            },
        )?;
        b.write(0, &bytes)?;
        Ok(b)
    }

    /// [`DeferredLighting::declare`] with the lights of `lights` (from
    /// [`DeferredLighting::point_lights`]) instead of the Scene block's:
    /// the shading pass loops over all of them per pixel; `scene` gives
    /// the camera and the ambient model.
    pub fn declare_many<'a>(
        &'a self,
        graph: &mut RenderGraph<'a>,
        size: (u32, u32),
        scene: &'a Buffer,
        objects: &[(&'a Mesh, &'a Buffer)],
        lights: &'a Buffer,
    ) -> ImageHandle {
        let (targets, lit) = self.geometry(graph, size, scene, objects);
        let mut draw =
            lanterna::graph::Draw::new(&self.fullscreen_vs, &self.many_fs, &self.fullscreen)
                .buffer("scene", scene)
                .buffer("many", lights)
                .external_image("irradiance", &self.black_cube)
                .sampler("linear", &self.linear);
        for (name, &t) in NAMES.iter().zip(&targets) {
            draw = draw.texture(name, t);
        }
        graph
            .add_pass("deferred shading")
            .write_color(lit, LoadOp::DontCare)
            .draw(draw);
        lit
    }

    /// The G-buffer targets, the geometry pass drawing `objects` into them,
    /// and the lit image the shading pass will write.
    fn geometry<'a>(
        &'a self,
        graph: &mut RenderGraph<'a>,
        (width, height): (u32, u32),
        scene: &'a Buffer,
        objects: &[(&'a Mesh, &'a Buffer)],
    ) -> (Vec<ImageHandle>, ImageHandle) {
        let targets: Vec<ImageHandle> = NAMES
            .iter()
            .zip(GBUFFER_FORMATS)
            .map(|(name, format)| graph.image(name, ImageInfo::new_2d(format, width, height)))
            .collect();
        let depth = graph.image(
            "gDepth",
            ImageInfo::new_2d(vk::Format::D32_SFLOAT, width, height),
        );
        let lit = graph.image(
            "lit",
            ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, width, height),
        );
        let mut pass = graph.add_pass("deferred geometry");
        for &t in &targets {
            pass = pass.write_color(t, LoadOp::Clear([0.0; 4]));
        }
        pass = pass.depth(depth, DepthLoad::Clear(1.0));
        for &(mesh, material) in objects {
            pass = pass.draw(
                lanterna::graph::Draw::new(&self.geometry_vs, &self.geometry_fs, mesh)
                    .buffer("scene", scene)
                    .buffer("material", material)
                    .cull(self.cull),
            );
        }
        (targets, lit)
    }

    /// [`DeferredLighting::declare`], shading with `variant` (from
    /// [`DeferredLighting::specialize`]) or, with `None`, the generic shader.
    pub fn declare_with<'a>(
        &'a self,
        variant: Option<&'a DeferredVariant>,
        graph: &mut RenderGraph<'a>,
        (width, height): (u32, u32),
        scene: &'a Buffer,
        objects: &[(&'a Mesh, &'a Buffer)],
        irradiance: Option<&'a Image>,
    ) -> ImageHandle {
        let (targets, lit) = self.geometry(graph, (width, height), scene, objects);
        let shade_fs = variant.map_or(&self.shade_fs, |v| &*v.fragment);
        self.shade(
            graph,
            (&targets, lit),
            shade_fs,
            (scene, irradiance),
            (None, None),
        );
        lit
    }

    /// [`DeferredLighting::declare`] with ray tracing: ambient occlusion
    /// (the ambient term of every ambient model times what reaches each
    /// pixel; this frame's rays, or the average since the last reset) and
    /// shadows (each light counted as much as reaches the pixel), either or
    /// both. Returns the lit image and the occlusion and visibility images
    /// traced.
    pub fn declare_traced<'a>(
        &'a self,
        graph: &mut RenderGraph<'a>,
        size: (u32, u32),
        (scene, irradiance): (&'a Buffer, Option<&'a Image>),
        objects: &[(&'a Mesh, &'a Buffer)],
        traced: Traced<'a>,
    ) -> Result<Lit> {
        let (targets, lit) = self.geometry(graph, size, scene, objects);
        let gbuffer = (targets[0], targets[1]);
        let occlusion = traced
            .occlusion
            .map(|o| crate::ambient_occlusion::AmbientOcclusion::declare_for(graph, gbuffer, o))
            .transpose()?;
        let visibility = traced
            .shadows
            .map(|s| crate::shadows::RayTracedShadows::declare_for(graph, gbuffer, s, scene))
            .transpose()?;
        let shade_fs = match (occlusion.is_some(), visibility.is_some()) {
            (true, true) => &self.shade_traced_fs,
            (true, false) => &self.shade_occluded_fs,
            (false, true) => &self.shade_shadowed_fs,
            (false, false) => &self.shade_fs,
        };
        self.shade(
            graph,
            (&targets, lit),
            shade_fs,
            (scene, irradiance),
            (occlusion, visibility),
        );
        Ok(Lit {
            lit,
            occlusion,
            visibility,
        })
    }

    /// The shading pass: `shade_fs` over the G-buffer `targets` into
    /// `lit`, the ambient term times `occlusion` when given.
    fn shade<'a>(
        &'a self,
        graph: &mut RenderGraph<'a>,
        (targets, lit): (&[ImageHandle], ImageHandle),
        shade_fs: &'a ShaderModule,
        (scene, irradiance): (&'a Buffer, Option<&'a Image>),
        (occlusion, visibility): (Option<ImageHandle>, Option<crate::shadows::Visibility>),
    ) {
        let declared = |name: &str| shade_fs.reflection().descriptor(name).is_some();
        let mut draw = lanterna::graph::Draw::new(&self.fullscreen_vs, shade_fs, &self.fullscreen)
            .buffer("scene", scene);
        if declared("irradiance") {
            draw = draw
                .external_image("irradiance", irradiance.unwrap_or(&self.black_cube))
                .sampler("linear", &self.linear);
        }
        for (name, &t) in NAMES.iter().zip(targets) {
            draw = draw.texture(name, t);
        }
        if let Some(ao) = occlusion {
            draw = draw.texture("occlusion", ao);
        }
        if let Some(seen) = visibility {
            draw = draw
                .texture("visibility", seen.low)
                .texture("visibility2", seen.high);
        }
        graph
            .add_pass("deferred shading")
            .write_color(lit, LoadOp::DontCare)
            .draw(draw);
    }
}
