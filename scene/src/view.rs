//! A view of a glTF model: the camera, lights and ambient it is shown
//! with, and the model as a one-instance scene.

use lanterna::glam::{Mat4, Vec3};

use crate::gltf_model::Model;

/// The camera, lights and ambient a model is shown with.
#[derive(Debug, Clone)]
pub struct View {
    /// The camera.
    pub camera: crate::Camera,
    /// World to clip.
    pub view_proj: Mat4,
    /// Eye position.
    pub eye: Vec3,
    /// Lights.
    pub lights: Vec<lanterna_passes::lighting::Light>,
    /// Ambient model.
    pub ambient: lanterna_passes::lighting::Ambient,
}

impl View {
    /// `model` under this view as a scene (one instance at the origin,
    /// the file's own materials): what a window shows with an orbit camera.
    pub fn scene(&self, model: &Model, size: (u32, u32)) -> crate::Scene {
        use crate::{AmbientModel, Scene, SceneMesh};
        Scene {
            size,
            camera: self.camera,
            eye: self.eye,
            view_proj: self.view_proj,
            lights: self.lights.clone(),
            ambient: AmbientModel::Plain(self.ambient),
            materials: Default::default(),
            meshes: [("model".to_string(), SceneMesh::Gltf(model.clone()))].into(),
            instances: vec![(
                "model".to_string(),
                None,
                lanterna_passes::lighting::Instance::at(Vec3::ZERO),
            )],
        }
    }

    /// Frames the model's bounds from the front, with a key light from the
    /// upper right and hemispheric ambient.
    pub fn framing(model: &Model, width: u32, height: u32) -> Self {
        let (lo, hi) = model.bounds();
        let center = (lo + hi) / 2.0;
        let radius = ((hi - lo).length() / 2.0).max(1e-3);
        let eye = center + Vec3::new(0.0, radius * 0.6, radius * 2.8);
        let camera = crate::Camera {
            eye,
            target: center,
            up: Vec3::Y,
            fov_degrees: 45.0,
            near: radius * 0.05,
            far: radius * 20.0,
        };
        View {
            camera,
            view_proj: camera.view_proj(width as f32 / height as f32),
            eye,
            lights: vec![lanterna_passes::lighting::Light::Directional {
                toward: Vec3::new(0.4, 0.8, 0.6).normalize(),
                color: Vec3::splat(0.9),
            }],
            ambient: lanterna_passes::lighting::Ambient::Hemispheric {
                up: Vec3::new(0.35, 0.4, 0.5),
                down: Vec3::new(0.15, 0.12, 0.1),
                direction: Vec3::Y,
            },
        }
    }
}

/// Renders every primitive of `model` with the forward pass, one pipeline
/// per vertex format (found again in the graph's cache for equal ones): the
/// model as a one-instance scene ([`View::scene`]) through
/// [`crate::render`].
pub fn render(
    ctx: &lanterna::Context,
    model: &Model,
    view: &View,
    size: (u32, u32),
) -> lanterna::Result<image::RgbaImage> {
    crate::render(ctx, &view.scene(model, size))
}
