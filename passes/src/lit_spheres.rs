//! docs/scenes.md's "lit-spheres": 100 instanced UV spheres lit by one
//! directional light with hemispheric ambient, every number as the scene
//! defines it.

use lanterna::glam::{Mat4, Vec3};
use lanterna::graph::{ImageHandle, ImageInfo, Output, RenderGraph};
use lanterna::Mesh;
use lanterna::{vk, Buffer, Context, Indices, Result, Topology};

use crate::lighting::variant::VariantDesc;
use crate::lighting::{
    Ambient, ForwardInputs, ForwardLighting, ForwardObject, ForwardVariant, Instance, Light,
    Material, SceneUniform, Shading, Specular,
};
use crate::shapes::uv_sphere;

/// Eye position.
pub const EYE: Vec3 = Vec3::new(0.0, 0.0, 16.0);
/// Sphere radius.
pub const RADIUS: f32 = 0.5;

/// The 100 instance offsets: `((i − 4.5)·1.2, (j − 4.5)·1.2, 0)`.
pub fn offsets() -> Vec<Vec3> {
    let mut v = Vec::with_capacity(100);
    for j in 0..10 {
        for i in 0..10 {
            v.push(Vec3::new(
                (i as f32 - 4.5) * 1.2,
                (j as f32 - 4.5) * 1.2,
                0.0,
            ));
        }
    }
    v
}

/// Right-handed perspective, vertical fov 45°, near 0.1, far 100, Vulkan
/// clip space (y down, depth 0..1), looking from [`EYE`] at the origin.
pub fn view_proj(width: u32, height: u32) -> Mat4 {
    use lanterna::glam::camera::rh::{proj::vulkan, view};
    vulkan::perspective(45f32.to_radians(), width as f32 / height as f32, 0.1, 100.0)
        * view::look_at_mat4(EYE, Vec3::ZERO, Vec3::Y)
}

/// The grid's sphere: [`RADIUS`], `segments` around and half as many
/// rings, instanced at [`offsets`].
pub fn grid_mesh(ctx: &Context, segments: u32) -> Result<Mesh> {
    let (v, i) = uv_sphere(RADIUS, segments, segments / 2);
    let instances: Vec<Instance> = offsets().into_iter().map(Instance::at).collect();
    Mesh::new(
        ctx,
        "sphere",
        &v,
        Some(&Indices::U32(i)),
        Topology::TRIANGLE_LIST,
    )?
    .with_instances(ctx, "grid", &instances)
}

/// The light.
pub fn light() -> Light {
    Light::Directional {
        toward: Vec3::new(0.3, 0.8, 0.5).normalize(),
        color: Vec3::new(1.0, 0.95, 0.9),
    }
}

/// The material.
pub fn material() -> Material {
    let d = Vec3::new(0.8, 0.3, 0.2);
    Material {
        diffuse: d,
        specular: Vec3::splat(0.5),
        exponent: 32.0,
        ambient: d,
        emission: Vec3::new(0.02, 0.02, 0.05),
        model: Specular::Phong,
    }
}

/// The ambient model.
pub fn ambient() -> Ambient {
    Ambient::Hemispheric {
        up: Vec3::new(0.3, 0.35, 0.5),
        down: Vec3::new(0.15, 0.1, 0.05),
        direction: Vec3::Y,
    }
}

/// Everything a lit-spheres frame needs on the device, made once.
#[derive(Debug)]
pub struct LitSpheres {
    forward: ForwardLighting,
    variant: Option<ForwardVariant>,
    mesh: Mesh,
    scene: Buffer,
    material: Buffer,
    width: u32,
    height: u32,
    startup: Vec<(&'static str, std::time::Duration)>,
}

impl LitSpheres {
    /// Uploads the sphere, the instances and the uniforms for a
    /// `width`×`height` target; shaded by the variant specialized for the
    /// scene.
    pub fn new(ctx: &Context, width: u32, height: u32) -> Result<Self> {
        Self::with_shading(ctx, width, height, Shading::Specialized)
    }

    /// Like [`LitSpheres::new`], with the generic or the specialized
    /// shaders.
    pub fn with_shading(ctx: &Context, width: u32, height: u32, shading: Shading) -> Result<Self> {
        let mut clock = std::time::Instant::now();
        let mut startup = Vec::new();
        let mut lap = |what: &'static str| {
            let now = std::time::Instant::now();
            startup.push((what, now - clock));
            clock = now;
        };
        let forward = ForwardLighting::new(ctx)?;
        lap("lighting pass: shader modules, reflection, default textures");
        let variant = match shading {
            Shading::Generic => None,
            Shading::Specialized => {
                // The grid's instances are offsets alone.
                let (lights, ambient, material) = ([light()], ambient(), material());
                let desc = VariantDesc::forward(&lights, &ambient, &material).translated(true);
                Some(forward.specialize_desc(ctx, &desc)?)
            }
        };
        lap("specialized variant: GLSL to SPIR-V (naga), reflection");
        let mesh = grid_mesh(ctx, 64)?;
        let scene = forward.scene_buffer(
            ctx,
            &SceneUniform::new(view_proj(width, height), EYE, &[light()], &ambient())?,
        )?;
        let material = forward.material_buffer(ctx, &material())?;
        lap("uploads: sphere, instances, uniforms");
        Ok(LitSpheres {
            forward,
            variant,
            mesh,
            scene,
            material,
            width,
            height,
            startup,
        })
    }

    /// How long each step of [`LitSpheres::with_shading`] took, in order.
    pub fn startup_timings(&self) -> &[(&'static str, std::time::Duration)] {
        &self.startup
    }

    /// One frame: the forward pass (clear (0, 0, 0, 1), depth 1.0, the
    /// instanced draw). With
    /// `readback`, the color target is read back.
    pub fn frame(&self, readback: bool) -> (RenderGraph<'_>, ImageHandle) {
        let mut g = RenderGraph::new();
        let color = g.image(
            "color",
            ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, self.width, self.height),
        );
        let mut object = ForwardObject::new(&self.mesh, &self.material);
        if let Some(v) = &self.variant {
            object = object.variant(v);
        }
        self.forward.declare(
            &mut g,
            ForwardInputs {
                color,
                clear: [0.0, 0.0, 0.0, 1.0],
                scene: &self.scene,
                irradiance: None,
                objects: vec![object],
            },
        );
        g.output(
            color,
            if readback {
                Output::Readback
            } else {
                Output::Export(None)
            },
        );
        (g, color)
    }
}
