//! The file's cameras: perspective and orthographic, placed by their
//! nodes (the camera looks down its node's −Z with +Y up).

use lanterna::glam::{Mat4, Vec3};

/// A camera's projection, as the file gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// `perspective`.
    Perspective {
        /// Vertical field of view, radians.
        yfov: f32,
        /// Width / height; `None`: the image's.
        aspect: Option<f32>,
        /// Near plane.
        znear: f32,
        /// Far plane; `None`: infinite.
        zfar: Option<f32>,
    },
    /// `orthographic`.
    Orthographic {
        /// Half the width.
        xmag: f32,
        /// Half the height.
        ymag: f32,
        /// Near plane.
        znear: f32,
        /// Far plane.
        zfar: f32,
    },
}

/// A camera of the file, in world space.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelCamera {
    /// Its name, if it has one.
    pub name: Option<String>,
    /// Its node's world transform.
    pub world: Mat4,
    /// Its projection.
    pub projection: Projection,
}

impl ModelCamera {
    /// The eye position.
    pub fn eye(&self) -> Vec3 {
        self.world.transform_point3(Vec3::ZERO)
    }

    /// World to clip (Vulkan's) for an image of this width/height ratio
    /// (used where the file gives none). An orthographic camera keeps the
    /// file's xmag/ymag, as glTF says.
    pub fn view_proj(&self, image_aspect: f32) -> Mat4 {
        use lanterna::glam::camera::rh::proj::vulkan;
        // The view is the inverse of the node's transform without scale.
        let (_, rotation, translation) = self.world.to_scale_rotation_translation();
        let view = Mat4::from_rotation_translation(rotation, translation).inverse();
        let proj = match self.projection {
            Projection::Perspective {
                yfov,
                aspect,
                znear,
                zfar,
            } => {
                let aspect = aspect.unwrap_or(image_aspect);
                match zfar {
                    Some(far) => vulkan::perspective(yfov, aspect, znear, far),
                    None => vulkan::perspective_infinite(yfov, aspect, znear),
                }
            }
            Projection::Orthographic {
                xmag,
                ymag,
                znear,
                zfar,
            } => vulkan::orthographic(-xmag, xmag, -ymag, ymag, znear, zfar),
        };
        proj * view
    }
}

/// `camera` of the file at `world`.
pub(super) fn read(camera: &gltf::Camera, world: Mat4) -> ModelCamera {
    let projection = match camera.projection() {
        gltf::camera::Projection::Perspective(p) => Projection::Perspective {
            yfov: p.yfov(),
            aspect: p.aspect_ratio(),
            znear: p.znear(),
            zfar: p.zfar(),
        },
        gltf::camera::Projection::Orthographic(o) => Projection::Orthographic {
            xmag: o.xmag(),
            ymag: o.ymag(),
            znear: o.znear(),
            zfar: o.zfar(),
        },
    };
    ModelCamera {
        name: camera.name().map(str::to_string),
        world,
        projection,
    }
}
