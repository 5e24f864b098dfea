//! Checking what frames and lights a scene: its output (size, tone
//! mapping), camera, lights, ambient model and environment, and whether
//! the environment shows behind it.

use std::path::Path;

/// The range of a scene file's radiances and light colours (each
/// component): non-negative, and small enough that a sum of lights stays
/// finite in 32-bit floats.
pub(crate) const RADIANCE: (f32, f32) = (0.0, 1e6);

use lanterna::glam::{Mat4, Vec3};
use lanterna_passes::ibl::Environment;
use lanterna_passes::lighting::{Ambient, Light};
use lanterna_passes::tonemap::ToneMapping;

use crate::checker::Checker;
use crate::format::{
    AmbientDesc, CameraDesc, EnvironmentDesc, LightDesc, OutputDesc, RayTracingDesc,
};
use crate::{AmbientModel, Camera, SceneError};
use lanterna_passes::ambient_occlusion::{OcclusionSettings, MAX_STRATA};
use lanterna_passes::shadows::{ShadowSettings, MAX_SHADOW_STRATA};

impl Checker<'_> {
    /// The output's size (`new_size`, when given, replaces the file's) and
    /// tone mapping.
    pub(crate) fn output(
        &self,
        output: &OutputDesc,
        (new_width, new_height): (Option<u32>, Option<u32>),
    ) -> Result<((u32, u32), ToneMapping), SceneError> {
        let c = self;
        let mut width = c.range(&output.width, 1, 8192, "output.width")?;
        let mut height = c.range(&output.height, 1, 8192, "output.height")?;
        if new_width.is_some() || new_height.is_some() {
            let (w, h) = (new_width.unwrap_or(width), new_height.unwrap_or(height));
            if w == 0 || h == 0 || w > 8192 || h > 8192 {
                return Err(c.error_at(0..0, format!("size {w}x{h}, expected 1 to 8192 each")));
            }
            (width, height) = (w, h);
        }
        let mut tone_mapping = ToneMapping::default();
        if let Some(t) = &output.tonemap {
            tone_mapping.operator = t
                .get_ref()
                .parse()
                .map_err(|e: String| c.error_at(t.span(), format!("output.tonemap: {e}")))?;
        }
        if let Some(e) = &output.exposure {
            tone_mapping.exposure = c.range(e, 1e-4, 1e4, "output.exposure")?;
        }
        Ok(((width, height), tone_mapping))
    }

    /// The ray-traced light asked for, its numbers range-checked.
    pub(crate) fn ray_tracing(
        &self,
        desc: &RayTracingDesc,
        lights: &[LightDesc],
    ) -> Result<crate::RayTracedLighting, SceneError> {
        let c = self;
        let mut shadows = ShadowSettings::default();
        if let Some(n) = &desc.shadow_strata {
            shadows.strata = c.range(n, 1, MAX_SHADOW_STRATA, "ray_tracing.shadow_strata")?;
        }
        for (k, l) in lights.iter().enumerate() {
            let directional = l.kind.get_ref() == "directional";
            let radius = match (&l.radius, &l.angular_radius) {
                (Some(_), Some(a)) => {
                    return Err(c.error_at(
                        a.span(),
                        "a light takes radius (point, spot) or angular_radius (directional), \
                         not both"
                            .to_string(),
                    ))
                }
                (Some(r), None) if !directional => c.range(r, 0.0, 1e6, "light radius")?,
                (None, Some(a)) if directional => {
                    c.range(a, 0.0, 45.0, "light angular_radius")?.to_radians()
                }
                (Some(r), None) => {
                    return Err(c.error_at(
                        r.span(),
                        "a directional light's size is its angular_radius (degrees)".to_string(),
                    ))
                }
                (None, Some(a)) => {
                    return Err(c.error_at(
                        a.span(),
                        "a point or spot light's size is its radius (world units)".to_string(),
                    ))
                }
                (None, None) => 0.0,
            };
            if let Some(slot) = shadows.radii.get_mut(k) {
                *slot = radius;
            }
        }
        let mut settings = OcclusionSettings::default();
        if let Some(r) = &desc.occlusion_radius {
            settings.radius = c.range(r, 1e-6, 1e6, "ray_tracing.occlusion_radius")?;
        }
        settings.strata = 4;
        if let Some(n) = &desc.occlusion_strata {
            settings.strata = c.range(n, 1, MAX_STRATA, "ray_tracing.occlusion_strata")?;
        }
        let asked = desc.occlusion_radius.is_some() || desc.occlusion_strata.is_some();
        if asked && !desc.ambient_occlusion {
            return Err(c.error_at(
                0..0,
                "ray_tracing: occlusion_radius and occlusion_strata set without \
                 ambient_occlusion = true"
                    .to_string(),
            ));
        }
        Ok(crate::RayTracedLighting {
            shadows: desc.shadows.then_some(shadows),
            ambient_occlusion: desc.ambient_occlusion.then_some(settings),
        })
    }

    /// The camera, checked (a finite far plane beyond near, an eye that is
    /// not its target, an up not along the view), with its eye and the
    /// view-projection for an image of `width` x `height`.
    pub(crate) fn camera(
        &self,
        camera: &CameraDesc,
        (width, height): (u32, u32),
    ) -> Result<(Camera, Vec3, Mat4), SceneError> {
        let c = self;
        let fov = c.range(&camera.fov, 1.0, 179.0, "camera.fov")?;
        let near = c.range(&camera.near, 1e-4, 1e6, "camera.near")?;
        let far = *camera.far.get_ref();
        if far.partial_cmp(&near) != Some(std::cmp::Ordering::Greater) || !far.is_finite() {
            return Err(c.error_at(
                camera.far.span(),
                format!("camera.far is {far}, expected a finite number more than near ({near})"),
            ));
        }
        let eye = Vec3::from(camera.eye);
        let look = Vec3::from(camera.target) - eye;
        if look.length() < 1e-6 {
            return Err(c.error_at(
                0..0,
                format!("camera.eye and camera.target are both {eye}: the camera looks nowhere"),
            ));
        }
        let up = Vec3::from(camera.up);
        if up.cross(look).length() < 1e-6 * up.length().max(1.0) * look.length() {
            return Err(c.error_at(
                0..0,
                format!(
                    "camera.up {up} is parallel to the view direction {}, or zero: give an up \
                     that is not",
                    look.normalize()
                ),
            ));
        }
        let checked = Camera {
            eye,
            target: Vec3::from(camera.target),
            up: Vec3::from(camera.up),
            fov_degrees: fov,
            near,
            far,
        };
        let view_proj = checked.view_proj(width as f32 / height as f32);
        Ok((checked, eye, view_proj))
    }

    /// The lights, at most `MAX_LIGHTS`.
    pub(crate) fn lights(&self, lights: &[LightDesc]) -> Result<Vec<Light>, SceneError> {
        let c = self;
        if lights.len() > lanterna_passes::lighting::MAX_LIGHTS {
            return Err(c.error_at(
                0..0,
                format!(
                    "{} lights, expected at most {}",
                    lights.len(),
                    lanterna_passes::lighting::MAX_LIGHTS
                ),
            ));
        }
        let mut checked = Vec::new();
        for l in lights {
            let k = &l.kind;
            let color = c.vec_range(l.color, k.span(), RADIANCE, "a light's color")?;
            let range = |c: &Checker| -> Result<f32, SceneError> {
                let r = l.range.as_ref().ok_or_else(|| {
                    c.error_at(
                        k.span(),
                        format!("'{}' needs the field 'range'", k.get_ref()),
                    )
                })?;
                c.range(r, 1e-4, 1e9, "light range")
            };
            checked.push(match k.get_ref().as_str() {
                "directional" => Light::Directional {
                    toward: c.direction(c.need(l.toward, k, "toward")?, k.span(), "toward")?,
                    color,
                },
                "point" => Light::Point {
                    position: Vec3::from(c.need(l.position, k, "position")?),
                    color,
                    range: range(c)?,
                },
                "spot" => {
                    let inner = l.inner.as_ref().ok_or_else(|| {
                        c.error_at(k.span(), "'spot' needs the field 'inner'".to_string())
                    })?;
                    let outer = l.outer.as_ref().ok_or_else(|| {
                        c.error_at(k.span(), "'spot' needs the field 'outer'".to_string())
                    })?;
                    let i = c.range(inner, 0.0, 89.0, "spot inner angle")?;
                    let o = c.range(outer, i, 89.9, "spot outer angle")?;
                    Light::Spot {
                        position: Vec3::from(c.need(l.position, k, "position")?),
                        direction: c.direction(
                            c.need(l.direction, k, "direction")?,
                            k.span(),
                            "a spot's direction",
                        )?,
                        color,
                        range: range(c)?,
                        cos_inner: i.to_radians().cos(),
                        cos_outer: o.to_radians().cos(),
                    }
                }
                other => {
                    return Err(c.error_at(
                        k.span(),
                        format!(
                            "unknown light type '{other}', expected directional, point or spot"
                        ),
                    ))
                }
            });
        }
        Ok(checked)
    }

    /// Whether the environment shows behind the scene (only the sh2 and
    /// cubemap models have one).
    pub(crate) fn background(
        &self,
        a: &AmbientDesc,
        ambient: &AmbientModel,
    ) -> Result<bool, SceneError> {
        let c = self;
        Ok(match &a.background {
            Some(b) if *b.get_ref() && matches!(ambient, AmbientModel::Plain(_)) => {
                return Err(c.error_at(
                    b.span(),
                    "'background' shows the environment, which only the sh2 and cubemap \
                     models have"
                        .to_string(),
                ))
            }
            Some(b) => *b.get_ref(),
            None => false,
        })
    }

    /// An environment: a file's panorama, or a made-up sky.
    fn environment(&self, env: &EnvironmentDesc) -> Result<Environment, SceneError> {
        let k = &env.kind;
        Ok(match k.get_ref().as_str() {
            "file" => {
                let path = env.path.as_ref().ok_or_else(|| {
                    self.error_at(k.span(), "'file' needs the field 'path'".to_string())
                })?;
                let p = self
                    .file
                    .parent()
                    .unwrap_or(Path::new("."))
                    .join(path.get_ref());
                if !p.exists() {
                    return Err(self.error_at(
                        path.span(),
                        format!("environment file {} does not exist", p.display()),
                    ));
                }
                let loaded =
                    Environment::load(&p).map_err(|e| self.error_at(path.span(), e.to_string()))?;
                let default = lanterna_passes::ibl::DEFAULT_ENVIRONMENT_ROTATION;
                match &env.rotation {
                    Some(r) => {
                        let deg = *r.get_ref();
                        if !(-3600.0..=3600.0).contains(&deg) {
                            return Err(self.error_at(
                                r.span(),
                                format!(
                                    "environment.rotation is {deg}, expected -3600 to 3600 \
                                     degrees"
                                ),
                            ));
                        }
                        loaded.rotated(deg - default)
                    }
                    None => loaded,
                }
            }
            "sky_ground" => Environment::sky_ground(
                self.vec_range(self.need(env.sky, k, "sky")?, k.span(), RADIANCE, "sky")?,
                self.vec_range(
                    self.need(env.ground, k, "ground")?,
                    k.span(),
                    RADIANCE,
                    "ground",
                )?,
            ),
            "sunny_sky" => Environment::sunny_sky(
                self.direction(self.need(env.sun, k, "sun")?, k.span(), "sun")?,
                self.vec_range(
                    self.need(env.radiance, k, "radiance")?,
                    k.span(),
                    RADIANCE,
                    "the sun's radiance",
                )?,
                env.radius.unwrap_or(5.0).to_radians(),
            ),
            other => {
                return Err(self.error_at(
                    k.span(),
                    format!(
                    "unknown environment kind '{other}', expected file, sky_ground or sunny_sky"
                ),
                ))
            }
        })
    }

    /// The ambient model and its parameters (an environment's loaded).
    pub(crate) fn ambient(&self, a: &AmbientDesc) -> Result<AmbientModel, SceneError> {
        let m = &a.model;
        let radiance = |v: Option<[f32; 3]>, field: &str| {
            let v = self.need(v, m, field)?;
            self.vec_range(v, m.span(), RADIANCE, &format!("ambient {field}"))
        };
        let delta = |v: Option<[f32; 3]>, field: &str| {
            let v = self.need(v, m, field)?;
            let (lo, hi) = RADIANCE;
            self.vec_range(v, m.span(), (-hi, hi.max(lo)), &format!("ambient {field}"))
        };
        let env = |c: &Self| -> Result<Environment, SceneError> {
            let e = a.environment.as_ref().ok_or_else(|| {
                c.error_at(
                    m.span(),
                    format!("'{}' needs the field 'environment'", m.get_ref()),
                )
            })?;
            c.environment(e)
        };
        Ok(match m.get_ref().as_str() {
            "constant" => AmbientModel::Plain(Ambient::Constant(radiance(a.color, "color")?)),
            "hemispheric" => AmbientModel::Plain(Ambient::Hemispheric {
                up: radiance(a.up, "up")?,
                down: radiance(a.down, "down")?,
                direction: self.direction(
                    a.direction.unwrap_or([0.0, 1.0, 0.0]),
                    m.span(),
                    "the hemisphere's direction",
                )?,
            }),
            "sh1" => AmbientModel::Plain(Ambient::Sh1 {
                base: radiance(a.base, "base")?,
                delta: [
                    delta(a.dx, "dx")?,
                    delta(a.dy, "dy")?,
                    delta(a.dz, "dz")?,
                ],
            }),
            "sh2" => AmbientModel::Sh2(env(self)?),
            "cubemap" => AmbientModel::Cubemap(env(self)?),
            other => {
                return Err(self.error_at(
                    m.span(),
                    format!("unknown ambient model '{other}', expected constant, hemispheric, sh1, sh2 or cubemap"),
                ))
            }
        })
    }
}
