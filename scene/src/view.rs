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
    /// An environment: when given, the ambient light (its irradiance
    /// cubemap), the metallic–roughness specular (its prefiltered maps)
    /// and the background, instead of `ambient`.
    pub environment: Option<lanterna_passes::ibl::Environment>,
    /// Tone mapping and exposure (none by default: the radiance clamped).
    pub tone_mapping: lanterna_passes::tonemap::ToneMapping,
    /// Samples a pixel (1: no MSAA, the default).
    pub msaa: u32,
    /// Ray-traced shadows and ambient occlusion (none by default).
    pub ray_tracing: crate::RayTracedLighting,
}

impl View {
    /// `model` under this view as a scene (one instance at the origin,
    /// the file's own materials): what a window shows with an orbit camera.
    pub fn scene(&self, model: &Model, size: (u32, u32)) -> crate::Scene {
        use crate::{AmbientModel, Scene, SceneMesh};
        let ambient = match &self.environment {
            Some(env) => AmbientModel::Cubemap(env.clone()),
            None => AmbientModel::Plain(self.ambient),
        };
        Scene {
            size,
            camera: self.camera,
            eye: self.eye,
            view_proj: self.view_proj,
            lights: self.lights.clone(),
            ambient,
            materials: Default::default(),
            pbr_materials: Default::default(),
            meshes: [("model".to_string(), SceneMesh::Gltf(model.clone()))].into(),
            instances: vec![(
                "model".to_string(),
                None,
                lanterna_passes::lighting::Instance::at(Vec3::ZERO),
            )],
            srgb: true,
            background: self.environment.is_some(),
            tone_mapping: self.tone_mapping,
            msaa: self.msaa,
            ray_tracing: self.ray_tracing,
        }
    }

    /// Frames the model's bounds in a three-quarter view (from above and
    /// to the side, [`Orbit::default`]), the box filling 90 % of the image
    /// along its tighter axis, lit by the file's KHR_lights_punctual
    /// lights ([`Model::lights`]) or, in a file without any, by a key
    /// light from the upper right ([`key_light`]), with hemispheric
    /// ambient.
    pub fn framing(model: &Model, width: u32, height: u32) -> Self {
        Self::framing_from(model, width, height, Orbit::default())
    }

    /// [`View::framing`] from the direction `orbit` gives (and its distance,
    /// if given, instead of the fitted one).
    pub fn framing_from(model: &Model, width: u32, height: u32, orbit: Orbit) -> Self {
        let (lo, hi) = model.bounds();
        let center = (lo + hi) / 2.0;
        let radius = ((hi - lo).length() / 2.0).max(1e-3);
        let aspect = width as f32 / height.max(1) as f32;
        let fov_y = 45f32.to_radians();
        let dir = orbit.direction();
        let distance = orbit
            .distance
            .unwrap_or_else(|| fit_distance(model.positions(), center, dir, fov_y, aspect, 0.9));
        let eye = center + dir * distance;
        let camera = crate::Camera {
            eye,
            target: center,
            up: Vec3::Y,
            fov_degrees: fov_y.to_degrees(),
            near: (distance - radius * 1.5).max(distance * 0.01).max(1e-4),
            far: distance + radius * 4.0,
        };
        View::lit(model, camera, camera.view_proj(aspect), eye)
    }

    /// The view of the file's camera `index` (in node order, as
    /// [`Model::cameras`] lists them), with [`View::framing`]'s lights.
    /// An index past the last camera is an error that says how many the
    /// file has.
    pub fn from_camera(
        model: &Model,
        index: usize,
        width: u32,
        height: u32,
    ) -> Result<Self, String> {
        let cam = model.cameras.get(index).ok_or_else(|| {
            format!(
                "there is no camera {index}: the scene has {} camera(s){}",
                model.cameras.len(),
                if model.cameras.is_empty() {
                    String::new()
                } else {
                    format!(" (0 to {})", model.cameras.len() - 1)
                }
            )
        })?;
        let det = cam.world.determinant();
        if !(det.is_finite() && det.abs() > 1e-12) {
            return Err(format!(
                "camera {index}{} sits on a node whose transform scales it to nothing \
                 (determinant {det}): it looks nowhere; choose another camera or none",
                cam.name
                    .as_deref()
                    .map(|n| format!(" ('{n}')"))
                    .unwrap_or_default()
            ));
        }
        let aspect = width as f32 / height.max(1) as f32;
        let eye = cam.eye();
        let forward = cam.world.transform_vector3(-Vec3::Z).normalize_or_zero();
        let (fov_y, near, far) = match cam.projection {
            crate::gltf_model::Projection::Perspective {
                yfov, znear, zfar, ..
            } => (yfov, znear, zfar.unwrap_or(znear * 1e4)),
            crate::gltf_model::Projection::Orthographic { znear, zfar, .. } => {
                (45f32.to_radians(), znear.max(1e-3), zfar)
            }
        };
        let camera = crate::Camera {
            eye,
            target: eye + forward,
            up: cam.world.transform_vector3(Vec3::Y).normalize_or_zero(),
            fov_degrees: fov_y.to_degrees(),
            near,
            far,
        };
        Ok(View::lit(model, camera, cam.view_proj(aspect), eye))
    }

    /// This view lit by `environment` (ambient, specular and background)
    /// instead of the viewer's key light and the hemispheric ambient: the
    /// environment's own sun is the key light. The file's own lights stay,
    /// as the Khronos renderer draws them beside its environment.
    pub fn with_environment(mut self, environment: lanterna_passes::ibl::Environment) -> Self {
        self.environment = Some(environment);
        self.lights.retain(|l| *l != key_light());
        self
    }

    /// This view with ray-traced shadows and ambient occlusion as
    /// `ray_tracing` asks.
    pub fn with_ray_tracing(mut self, ray_tracing: crate::RayTracedLighting) -> Self {
        self.ray_tracing = ray_tracing;
        self
    }

    /// This view with `samples` samples a pixel (MSAA).
    pub fn with_msaa(mut self, samples: u32) -> Self {
        self.msaa = samples;
        self
    }

    /// This view with `tone_mapping`.
    pub fn with_tone_mapping(
        mut self,
        tone_mapping: lanterna_passes::tonemap::ToneMapping,
    ) -> Self {
        self.tone_mapping = tone_mapping;
        self
    }

    /// `camera` with the file's lights (or the viewer's key light) and
    /// hemispheric ambient.
    fn lit(model: &Model, camera: crate::Camera, view_proj: Mat4, eye: Vec3) -> Self {
        View {
            camera,
            view_proj,
            eye,
            lights: if model.lights.is_empty() {
                vec![key_light()]
            } else {
                model.lights.clone()
            },
            ambient: lanterna_passes::lighting::Ambient::Hemispheric {
                up: Vec3::new(0.35, 0.4, 0.5),
                down: Vec3::new(0.15, 0.12, 0.1),
                direction: Vec3::Y,
            },
            environment: None,
            tone_mapping: Default::default(),
            msaa: 1,
            ray_tracing: Default::default(),
        }
    }
}

/// The light a viewer shows a model without lights of its own by: white
/// (0.9), from the upper right and in front.
pub fn key_light() -> lanterna_passes::lighting::Light {
    lanterna_passes::lighting::Light::Directional {
        toward: Vec3::new(0.4, 0.8, 0.6).normalize(),
        color: Vec3::splat(0.9),
    }
}

/// The viewers' built-in environment: a blue sky fading to white at the
/// horizon over a light grey-brown ground, with a warm sun up and to the
/// right — bright enough to light a model from every side, as a studio
/// environment does.
pub fn builtin_sky() -> lanterna_passes::ibl::Environment {
    let sun = Vec3::new(0.5, 0.7, 0.5).normalize();
    lanterna_passes::ibl::Environment::from_fn(256, 128, move |w| {
        let base = if w.y >= 0.0 {
            Vec3::new(0.3, 0.5, 0.9).lerp(Vec3::splat(0.8), (1.0 - w.y).powi(4))
        } else {
            Vec3::new(0.38, 0.34, 0.3).lerp(Vec3::splat(0.6), (1.0 + w.y).powi(8))
        };
        if w.dot(sun) > 0.08f32.cos() {
            base + Vec3::new(24.0, 22.0, 19.0)
        } else {
            base
        }
    })
}

/// Where the camera looks at a model from: degrees around the vertical
/// (0 looks along −z, from +z; positive turns toward +x) and above the
/// horizontal, and the distance from the box's centre (`None`: fitted).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orbit {
    /// Degrees around the vertical axis.
    pub azimuth: f32,
    /// Degrees above the horizontal.
    pub elevation: f32,
    /// Distance from the centre; `None`: as near as the box fits.
    pub distance: Option<f32>,
}

impl Default for Orbit {
    /// A three-quarter view: 35° to the side, 25° from above.
    fn default() -> Self {
        Orbit {
            azimuth: 35.0,
            elevation: 25.0,
            distance: None,
        }
    }
}

impl Orbit {
    /// The unit vector from the target toward the eye.
    pub fn direction(&self) -> Vec3 {
        let (az, el) = (self.azimuth.to_radians(), self.elevation.to_radians());
        Vec3::new(az.sin() * el.cos(), el.sin(), az.cos() * el.cos())
    }
}

/// The distance along `dir` from `center` at which every one of `points`
/// projects within `fill` of the image's half-extent (perspective, vertical
/// field of view `fov_y`, width/height `aspect`), looking at `center`: the
/// model fills `fill` of the image along its tighter axis.
pub fn fit_distance(
    points: impl Iterator<Item = Vec3>,
    center: Vec3,
    dir: Vec3,
    fov_y: f32,
    aspect: f32,
    fill: f32,
) -> f32 {
    let forward = -dir;
    let right = forward.cross(Vec3::Y).try_normalize().unwrap_or(Vec3::X);
    let up = right.cross(forward);
    let tan_y = (fov_y / 2.0).tan() * fill;
    let tan_x = tan_y * aspect;
    let mut distance = 1e-3f32;
    for point in points {
        let p = point - center;
        // Its depth toward the eye, and how far it lies off the axis.
        let toward = p.dot(dir);
        let needed = toward + (p.dot(right).abs() / tan_x).max(p.dot(up).abs() / tan_y);
        distance = distance.max(needed);
    }
    distance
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
