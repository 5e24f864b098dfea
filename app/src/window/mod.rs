//! Running a sample in a real window (`--window`): a winit window, a
//! swapchain on it that is recreated when the window changes size, vsync on
//! or off, an orbit camera on the mouse (drag to turn, wheel to zoom) and
//! Esc to quit. The frame is the same render graph the headless run uses,
//! rendering into the swapchain image instead of an offscreen one.
//!
//! ```no_run
//! use lanterna_app::window::{self, WindowOptions, ShowImage};
//!
//! let event_loop = window::event_loop().unwrap();
//! let ctx = window::context(&event_loop).unwrap();
//! let picture = image::RgbaImage::new(64, 64);
//! let mut scene = ShowImage::new(&ctx, &picture).unwrap();
//! let report = window::run(&ctx, event_loop, &mut scene, &WindowOptions::new("demo", 640, 480)).unwrap();
//! println!("{}", report.summary());
//! ```

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use lanterna::graph::{GraphRunner, Output, RenderGraph};
use lanterna::present::{PresentMode, Surface, Swapchain, SwapchainDesc};
use lanterna::{vk, Context};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

use crate::error::AppError;

mod orbit;
mod scenes;
mod watch;

use orbit::Orbit;
pub use scenes::{blit_to_window, OrbitScene, ShowImage, WindowScene};
pub use watch::{WatchedScene, POLL_INTERVAL, WATCHED_FILES};

/// The window options every sample takes (flattened into its arguments).
#[derive(Debug, Clone, clap::Args)]
pub struct WindowArgs {
    /// Open a window instead of writing a PNG.
    #[arg(long)]
    pub window: bool,
    /// Vsync in the window: on (FIFO) or off (mailbox or immediate).
    #[arg(long, default_value = "on", value_parser = ["on", "off"])]
    pub vsync: String,
    /// Close the window after this many frames (default: when closed).
    #[arg(long)]
    pub exit_after: Option<u64>,
    /// Resize the window this many times while it runs (a self-test of
    /// swapchain recreation).
    #[arg(long, default_value_t = 0)]
    pub resize_test: u32,
    /// Save the last frame presented (read from the swapchain image) here.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
}

impl WindowArgs {
    /// The options for a window titled `title` of `width`×`height`.
    pub fn options(&self, title: &str, width: u32, height: u32) -> WindowOptions {
        WindowOptions {
            title: title.to_string(),
            width,
            height,
            vsync: self.vsync != "off",
            exit_after: self.exit_after,
            resize_test: self.resize_test,
            screenshot: self.screenshot.clone(),
            dot: None,
            srgb: false,
        }
    }
}

/// How to run a window.
#[derive(Debug, Clone)]
pub struct WindowOptions {
    /// Title.
    pub title: String,
    /// Initial width in pixels.
    pub width: u32,
    /// Initial height in pixels.
    pub height: u32,
    /// Vsync on (FIFO) or off.
    pub vsync: bool,
    /// Close after this many frames.
    pub exit_after: Option<u64>,
    /// Resize the window this many times (every other frame).
    pub resize_test: u32,
    /// Save the last presented frame here.
    pub screenshot: Option<PathBuf>,
    /// Write the first frame's render graph (Graphviz dot) here.
    pub dot: Option<PathBuf>,
    /// An sRGB swapchain (glTF models, as viewers show them).
    pub srgb: bool,
}

impl WindowOptions {
    /// A window that runs until closed, vsync on.
    pub fn new(title: &str, width: u32, height: u32) -> Self {
        WindowOptions {
            title: title.to_string(),
            width,
            height,
            vsync: true,
            exit_after: None,
            resize_test: 0,
            screenshot: None,
            dot: None,
            srgb: false,
        }
    }
}

/// What a window run measured.
#[derive(Debug, Clone)]
pub struct WindowReport {
    /// Frames presented.
    pub frames: u64,
    /// Times the swapchain was recreated after its creation.
    pub recreations: u64,
    /// Resizes the run asked for (`resize_test`).
    pub resizes_requested: u32,
    /// The swapchain's last size.
    pub extent: (u32, u32),
    /// Its present mode.
    pub present_mode: PresentMode,
    /// Wall time between consecutive presents.
    pub frame_times: Vec<Duration>,
}

impl WindowReport {
    /// One line: frames, recreations, size, mode and frame times.
    pub fn summary(&self) -> String {
        let mut ms: Vec<f64> = self
            .frame_times
            .iter()
            .map(|d| d.as_secs_f64() * 1e3)
            .collect();
        ms.sort_by(|a, b| a.total_cmp(b));
        let times = if ms.is_empty() {
            String::new()
        } else {
            format!(
                ", frame time median {:.2} ms, min {:.2} ms, max {:.2} ms",
                ms[ms.len() / 2],
                ms[0],
                ms[ms.len() - 1]
            )
        };
        format!(
            "window: {} frames, {} swapchain recreations, {} resizes requested, final {}x{}, {:?}{times}",
            self.frames,
            self.recreations,
            self.resizes_requested,
            self.extent.0,
            self.extent.1,
            self.present_mode
        )
    }
}

/// The event loop (one per process). Fails with a readable message when
/// there is no display.
pub fn event_loop() -> Result<EventLoop<()>, AppError> {
    EventLoop::new().map_err(|e| AppError::Window {
        reason: format!(
            "cannot open the display ({e}); set DISPLAY, or run under Xvfb \
             (xvfb-run), or leave out --window to render a PNG"
        ),
    })
}

/// A context (validation from the environment) that can present to the
/// event loop's display.
pub fn context(event_loop: &EventLoop<()>) -> Result<Context, AppError> {
    crate::setup::init_logging();
    Ok(Context::with_desc(
        crate::setup::program_context_desc().presenting_to(event_loop)?,
    )?)
}

/// The whole of a windowed scene: the display, a presenting context, the
/// scene's resources and an orbit camera starting at the scene's; prints
/// the run's summary.
pub fn show_scene(
    scene: &lanterna_scene::Scene,
    options: &WindowOptions,
) -> Result<WindowReport, AppError> {
    let event_loop = event_loop()?;
    let ctx = context(&event_loop)?;
    let renderer =
        lanterna_scene::SceneRenderer::new(&ctx, scene, lanterna_scene::FRAMES_IN_FLIGHT)?;
    let length = scenes::animation_length(scene);
    let mut shown = OrbitScene {
        renderer: &renderer,
        camera: scene.camera,
        clock: (std::time::Instant::now(), length),
    };
    // The window encodes as the headless image does.
    let options = WindowOptions {
        srgb: scene.srgb,
        ..options.clone()
    };
    let report = run(&ctx, event_loop, &mut shown, &options)?;
    println!("{}", report.summary());
    Ok(report)
}

/// [`show_scene`] for a scene file that is loaded again when it, or a file
/// beside it, changes (`lanterna render --window --watch`): see
/// [`WatchedScene`]. `size` overrides the file's width and height.
pub fn show_scene_watched(
    path: &std::path::Path,
    size: (Option<u32>, Option<u32>),
    scene: &lanterna_scene::Scene,
    options: &WindowOptions,
) -> Result<WindowReport, AppError> {
    let event_loop = event_loop()?;
    let ctx = context(&event_loop)?;
    let mut shown = WatchedScene::new(&ctx, path, size, scene)?;
    let options = WindowOptions {
        srgb: scene.srgb,
        ..options.clone()
    };
    eprintln!(
        "lanterna: watching {} and the files beside it",
        path.display()
    );
    let report = run(&ctx, event_loop, &mut shown, &options)?;
    println!("{} ({} reloads)", report.summary(), shown.reloads());
    Ok(report)
}

/// Opens the window and shows `scene` until it is closed (or `exit_after`
/// frames), then checks the validation log.
pub fn run<S: WindowScene + ?Sized>(
    ctx: &Context,
    event_loop: EventLoop<()>,
    scene: &mut S,
    options: &WindowOptions,
) -> Result<WindowReport, AppError> {
    let mut runner = GraphRunner::new(ctx)?;
    // The title shows each pass's GPU time, once a second.
    runner.set_profiling(true);
    let orbit = Orbit::new(scene.camera());
    let mut app = App {
        ctx,
        scene,
        options,
        runner,
        last_title: None,
        window: None,
        orbit,
        dragging: false,
        drag: None,
        frames: 0,
        resizes: 0,
        last_present: None,
        times: Vec::new(),
        error: None,
        close_requested: false,
        closing: false,
    };
    event_loop.run_app(&mut app).map_err(|e| AppError::Window {
        reason: format!("the event loop failed: {e}"),
    })?;
    let report = app.report();
    let error = app.error.take();
    // Frames in flight finish, then the swapchain, surface and window go.
    app.runner.wait_idle()?;
    drop(app);
    if let Some(e) = error {
        return Err(e);
    }
    ctx.validation_log().check_clean()?;
    Ok(report)
}

struct Open {
    // Dropped first: the swapchain (and its surface) before the window.
    swapchain: Swapchain,
    window: Arc<Window>,
}

struct App<'a, S: ?Sized> {
    ctx: &'a Context,
    scene: &'a mut S,
    options: &'a WindowOptions,
    runner: GraphRunner,
    window: Option<Open>,
    orbit: Orbit,
    /// The left button is down.
    dragging: bool,
    /// The pointer's last position while dragging.
    drag: Option<(f64, f64)>,
    frames: u64,
    resizes: u32,
    last_present: Option<Instant>,
    /// When the title last showed the pass times.
    last_title: Option<Instant>,
    times: Vec<Duration>,
    error: Option<AppError>,
    /// Esc or the close button: one more frame (for the screenshot), then
    /// the loop ends.
    close_requested: bool,
    closing: bool,
}

impl<S: WindowScene + ?Sized> App<'_, S> {
    fn report(&self) -> WindowReport {
        let (extent, mode, recreations) = match &self.window {
            Some(o) => (
                o.swapchain.extent(),
                o.swapchain.present_mode(),
                o.swapchain.recreations(),
            ),
            None => (vk::Extent2D::default(), PresentMode::Fifo, 0),
        };
        WindowReport {
            frames: self.frames,
            recreations,
            resizes_requested: self.resizes,
            extent: (extent.width, extent.height),
            present_mode: mode,
            frame_times: self.times.clone(),
        }
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<(), AppError> {
        let attributes = Window::default_attributes()
            .with_title(self.options.title.clone())
            .with_inner_size(PhysicalSize::new(self.options.width, self.options.height));
        let window =
            Arc::new(
                event_loop
                    .create_window(attributes)
                    .map_err(|e| AppError::Window {
                        reason: format!("cannot create the window: {e}"),
                    })?,
            );
        let surface = Surface::new(self.ctx, window.clone())?;
        let size = window.inner_size();
        let swapchain = Swapchain::new(
            self.ctx,
            surface,
            SwapchainDesc {
                width: size.width,
                height: size.height,
                vsync: self.options.vsync,
                srgb: self.options.srgb,
            },
        )?;
        window.request_redraw();
        self.window = Some(Open { swapchain, window });
        Ok(())
    }

    /// Whether the frame about to be drawn is the last one.
    fn last_frame(&self) -> bool {
        if self.close_requested {
            return true;
        }
        let Some(n) = self.options.exit_after else {
            return false;
        };
        self.frames + 1 >= n && self.resizes >= self.options.resize_test
    }

    fn frame(&mut self) -> Result<(), AppError> {
        let last = self.last_frame();
        let Some(open) = self.window.as_mut() else {
            return Ok(());
        };
        // The resize self-test: a new size every other frame.
        if self.resizes < self.options.resize_test
            && self.frames >= 2
            && self.frames.is_multiple_of(2)
        {
            let k = self.resizes + 1;
            let size = PhysicalSize::new(160 + (k * 37) % 400, 120 + (k * 53) % 300);
            let _ = open.window.request_inner_size(size);
            self.resizes += 1;
        }
        let size = open.window.inner_size();
        open.swapchain.resize(size.width, size.height);
        let Some(frame) = self.runner.acquire(&mut open.swapchain)? else {
            return Ok(()); // minimized: nothing to draw
        };
        let extent = frame.extent();
        let slot = self.runner.next_slot();
        // Between frames: what the scene watches (files edited meanwhile).
        self.scene.poll(self.ctx)?;
        if let Some(camera) = self.orbit.camera() {
            self.scene
                .set_camera(slot, &camera, extent.width as f32 / extent.height as f32)?;
        }
        let mut g = RenderGraph::new();
        let target = g.import_swapchain(&frame);
        self.scene.declare(&mut g, slot, target);
        let shot = match &self.options.screenshot {
            Some(_) if last && open.swapchain.can_copy_from() => {
                let bytes = extent.width as u64 * extent.height as u64 * 4;
                let buffer = g.buffer("screenshot", bytes);
                g.add_transfer_pass("screenshot")
                    .copy_src(target)
                    .copy_dst(buffer)
                    .record(move |cx| {
                        let (image, buf) = (cx.image(target)?, cx.buffer(buffer)?);
                        cx.commands()?.copy_image_into(image, buf)
                    });
                g.output(buffer, Output::Readback);
                Some(buffer)
            }
            Some(_) if last => {
                return Err(AppError::Window {
                    reason: "the surface does not allow copying from its images: no screenshot"
                        .to_string(),
                })
            }
            _ => None,
        };
        if let (0, Some(path)) = (self.frames, &self.options.dot) {
            let plan = self.runner.plan(&mut g)?;
            crate::output::write_dot(&g.to_dot(&plan), path)?;
        }
        let format = frame.format();
        let output = self.runner.present(g, &frame, &mut open.swapchain)?;
        let now = Instant::now();
        if let Some(t) = self.last_present.replace(now) {
            self.times.push(now - t);
        }
        self.frames += 1;
        if self
            .last_title
            .is_none_or(|t| now - t >= Duration::from_secs(1))
        {
            if let Some(times) = self.runner.pass_times() {
                let passes: Vec<String> = times
                    .iter()
                    .map(|t| format!("{} {:.2} ms", t.pass, t.gpu.as_secs_f64() * 1e3))
                    .collect();
                open.window.set_title(&format!(
                    "{} — GPU: {}",
                    self.options.title,
                    passes.join(", ")
                ));
                self.last_title = Some(now);
            }
        }
        if let (Some(buffer), Some(path)) = (shot, &self.options.screenshot) {
            let mut bytes = output
                .buffer_bytes(buffer)
                .ok_or_else(|| AppError::Window {
                    reason: "the screenshot was not read back".to_string(),
                })?
                .to_vec();
            if format == vk::Format::B8G8R8A8_UNORM || format == vk::Format::B8G8R8A8_SRGB {
                for px in bytes.chunks_exact_mut(4) {
                    px.swap(0, 2);
                }
            }
            let image = image::RgbaImage::from_raw(extent.width, extent.height, bytes).ok_or_else(
                || AppError::Window {
                    reason: "the screenshot has the wrong size".to_string(),
                },
            )?;
            crate::output::save_png(&image, path)?;
            println!("wrote {}", path.display());
        }
        if last {
            self.closing = true;
        }
        Ok(())
    }
}

impl<S: WindowScene + ?Sized> App<'_, S> {
    /// Ends the loop: after one more frame when a screenshot is wanted.
    fn request_close(&mut self, event_loop: &ActiveEventLoop) {
        match (&self.options.screenshot, &self.window) {
            (Some(_), Some(open)) if !self.close_requested => {
                self.close_requested = true;
                open.window.request_redraw();
            }
            _ => event_loop.exit(),
        }
    }
}

impl<S: WindowScene + ?Sized> ApplicationHandler for App<'_, S> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_none() {
            if let Err(e) = self.open(event_loop) {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => self.request_close(event_loop),
            WindowEvent::KeyboardInput { event, .. }
                if event.state == ElementState::Pressed
                    && event.logical_key == Key::Named(NamedKey::Escape) =>
            {
                self.request_close(event_loop)
            }
            WindowEvent::Resized(size) => {
                if let Some(open) = self.window.as_mut() {
                    open.swapchain.resize(size.width, size.height);
                }
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => {
                // The anchor is the first position seen after the press:
                // a pointer warped just before it may report its move late.
                self.dragging = state == ElementState::Pressed;
                self.drag = None;
            }
            WindowEvent::CursorMoved { position, .. } => {
                let at = (position.x, position.y);
                if !self.dragging {
                    return;
                }
                if let Some((x, y)) = self.drag.replace(at) {
                    self.orbit
                        .drag((position.x - x) as f32, (position.y - y) as f32);
                }
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.orbit.zoom(lines);
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.frame() {
                    self.error = Some(e);
                    event_loop.exit();
                } else if self.closing {
                    event_loop.exit();
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(open) = &self.window {
            open.window.request_redraw();
        }
    }
}
