//! What a window shows: the [`WindowScene`] trait and its three kinds — a
//! scene orbited live, a picture, and any offscreen frame blitted onto the
//! swapchain image.

use lanterna::graph::{ImageHandle, RenderGraph};
use lanterna::{vk, Context, Image};

use lanterna_scene::{Camera, SceneRenderer};

/// What a window shows: a frame declared into a render graph around the
/// swapchain image.
pub trait WindowScene {
    /// Called before each frame with the orbit camera, for frame slot
    /// `slot` (whose last frame has finished).
    fn set_camera(&self, _slot: usize, _camera: &Camera, _aspect: f32) -> lanterna::Result<()> {
        Ok(())
    }

    /// The camera the orbit starts from, if the scene has one.
    fn camera(&self) -> Option<Camera> {
        None
    }

    /// Called between frames, before [`WindowScene::set_camera`]: a scene
    /// that watches files (`--watch`) reloads what changed here. An error
    /// ends the window; a broken edit that the scene reports and survives
    /// is not one.
    fn poll(&mut self, _ctx: &Context) -> lanterna::Result<()> {
        Ok(())
    }

    /// Declares the frame: passes that write `target`, the swapchain image
    /// (B8G8R8A8 or R8G8B8A8 UNORM, the window's size).
    fn declare<'a>(&'a self, g: &mut RenderGraph<'a>, slot: usize, target: ImageHandle);
}

/// A scene renderer with its starting camera; its animated glTF models
/// play from when the window opened (looping over their length).
pub struct OrbitScene<'s> {
    /// The renderer.
    pub renderer: &'s SceneRenderer,
    /// Where the orbit starts.
    pub camera: Camera,
    /// When the animations started; their length, to loop.
    pub clock: (std::time::Instant, f32),
}

/// The longest animation of the scene's glTF models, in seconds (0: none).
pub(super) fn animation_length(scene: &lanterna_scene::Scene) -> f32 {
    scene
        .meshes
        .values()
        .filter_map(|m| match m {
            lanterna_scene::SceneMesh::Gltf(model) => model.animation.as_ref().map(|a| a.duration),
            lanterna_scene::SceneMesh::Shape(_) => None,
        })
        .fold(0.0f32, f32::max)
}

/// Poses `renderer`'s animated models at the clock's time (looping over
/// `length`) in `slot`, then writes the camera: what a window does before
/// each frame.
pub(super) fn pose_and_aim(
    renderer: &SceneRenderer,
    (start, length): (std::time::Instant, f32),
    slot: usize,
    camera: &Camera,
    aspect: f32,
) -> lanterna::Result<()> {
    if renderer.is_animated() {
        let t = start.elapsed().as_secs_f32();
        let t = if length > 0.0 { t % length } else { t };
        renderer.set_time(slot, t)?;
    }
    renderer.set_camera(slot, camera.view_proj(aspect), camera.eye)
}

impl WindowScene for OrbitScene<'_> {
    fn set_camera(&self, slot: usize, camera: &Camera, aspect: f32) -> lanterna::Result<()> {
        pose_and_aim(self.renderer, self.clock, slot, camera, aspect)
    }

    fn camera(&self) -> Option<Camera> {
        Some(self.camera)
    }

    fn declare<'a>(&'a self, g: &mut RenderGraph<'a>, slot: usize, target: ImageHandle) {
        self.renderer.declare(g, slot, target);
    }
}

/// A picture a sample rendered headless, shown scaled to the window (the
/// 2D lessons, whose point is the image itself).
pub struct ShowImage {
    image: Image,
}

impl ShowImage {
    /// Uploads `picture`.
    pub fn new(ctx: &Context, picture: &image::RgbaImage) -> lanterna::Result<Self> {
        Ok(ShowImage {
            image: ctx.upload_rgba8_with_usage(
                "picture",
                picture,
                vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_SRC,
            )?,
        })
    }
}

impl WindowScene for ShowImage {
    fn declare<'a>(&'a self, g: &mut RenderGraph<'a>, _slot: usize, target: ImageHandle) {
        let picture = g.import_image(
            "picture",
            &self.image,
            lanterna::graph::ResourceState {
                layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                stage: vk::PipelineStageFlags2::ALL_COMMANDS,
                access: vk::AccessFlags2::SHADER_SAMPLED_READ,
            },
        );
        blit_to_window(g, picture, target);
    }
}

/// Declares a blit of `src` scaled onto `target` (a swapchain image): how
/// a sample that renders offscreen shows its result every frame.
pub fn blit_to_window<'a>(g: &mut RenderGraph<'a>, src: ImageHandle, target: ImageHandle) {
    g.add_transfer_pass("to window")
        .copy_src(src)
        .copy_dst(target)
        .record(move |cx| {
            let (from, to) = (cx.image(src)?, cx.image(target)?);
            cx.commands()?.blit_image(from, to)
        });
}
