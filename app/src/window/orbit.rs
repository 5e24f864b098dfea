//! The orbit camera: drag to turn around the target, wheel to zoom.

use lanterna::glam::Vec3;

use lanterna_scene::Camera;

/// An orbit around the camera's target.
pub(super) struct Orbit {
    base: Option<Camera>,
    yaw: f32,
    pitch: f32,
    distance: f32,
}

impl Orbit {
    pub(super) fn new(base: Option<Camera>) -> Self {
        let (yaw, pitch, distance) = match base {
            Some(c) => {
                let d = c.eye - c.target;
                let distance = d.length().max(1e-3);
                (
                    d.x.atan2(d.z),
                    (d.y / distance).clamp(-1.0, 1.0).asin(),
                    distance,
                )
            }
            None => (0.0, 0.0, 1.0),
        };
        Orbit {
            base,
            yaw,
            pitch,
            distance,
        }
    }

    pub(super) fn camera(&self) -> Option<Camera> {
        self.base.map(|c| {
            let dir = Vec3::new(
                self.pitch.cos() * self.yaw.sin(),
                self.pitch.sin(),
                self.pitch.cos() * self.yaw.cos(),
            );
            Camera {
                eye: c.target + dir * self.distance,
                ..c
            }
        })
    }

    pub(super) fn drag(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * 0.01;
        self.pitch = (self.pitch + dy * 0.01).clamp(-1.5, 1.5);
    }

    pub(super) fn zoom(&mut self, lines: f32) {
        self.distance = (self.distance * 0.9f32.powf(lines)).max(1e-3);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera {
            eye: Vec3::new(1.0, 2.0, 5.0),
            target: Vec3::new(0.0, 0.5, 0.0),
            up: Vec3::Y,
            fov_degrees: 45.0,
            near: 0.1,
            far: 100.0,
        }
    }

    #[test]
    fn orbit_starts_at_the_scene_camera() {
        let c = Orbit::new(Some(camera())).camera().unwrap();
        assert!((c.eye - camera().eye).length() < 1e-4, "{:?}", c.eye);
        assert_eq!(c.target, camera().target);
    }

    #[test]
    fn dragging_turns_around_the_target_and_the_wheel_zooms() {
        let mut orbit = Orbit::new(Some(camera()));
        let start = camera();
        let radius = (start.eye - start.target).length();
        orbit.drag(100.0, 0.0);
        let turned = orbit.camera().unwrap();
        assert!((turned.eye - start.eye).length() > 0.5);
        assert!(((turned.eye - start.target).length() - radius).abs() < 1e-4);
        // Height is kept by a horizontal drag.
        assert!((turned.eye.y - start.eye.y).abs() < 1e-4);
        orbit.drag(0.0, 10_000.0);
        let top = orbit.camera().unwrap();
        assert!(
            top.eye.y < start.target.y + radius,
            "pitch is clamped short of the pole"
        );
        orbit.zoom(3.0);
        let zoomed = orbit.camera().unwrap();
        let d = (zoomed.eye - start.target).length();
        assert!((d - radius * 0.9f32.powi(3)).abs() < 1e-3, "{d}");
    }
}
