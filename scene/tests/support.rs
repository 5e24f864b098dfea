//! What the glTF tests share: the orthographic view they draw with.

use lanterna::glam::{Mat4, Vec3, Vec4};
use lanterna_passes::lighting::{Ambient, Light};
use lanterna_scene::view::View;

/// Orthographic, looking down −Z; a white light along +Z; no ambient.
pub fn view() -> View {
    View {
        // Only a window's orbit starts from it; the image uses view_proj.
        camera: lanterna_scene::Camera {
            eye: Vec3::new(0.0, 0.0, 100.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_degrees: 45.0,
            near: 0.1,
            far: 200.0,
        },
        view_proj: Mat4::from_cols(
            Vec4::X,
            -Vec4::Y,
            Vec4::new(0.0, 0.0, -0.25, 0.0),
            Vec4::new(0.0, 0.0, 0.5, 1.0),
        ),
        eye: Vec3::new(0.0, 0.0, 100.0),
        lights: vec![Light::Directional {
            toward: Vec3::Z,
            color: Vec3::ONE,
        }],
        ambient: Ambient::Constant(Vec3::ZERO),
        environment: None,
        tone_mapping: Default::default(),
        msaa: 1,
        ray_tracing: Default::default(),
    }
}
