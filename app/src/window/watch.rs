//! `--watch`: a scene file shown in a window and loaded again when it (or
//! a file beside it: the glTF models, buffers and environment images a
//! scene names usually sit there) changes. A broken edit is printed once
//! (the scene error's `file:line:column`) and the last good scene stays on
//! screen; the next good save replaces it. Animated glTF models play, as
//! in [`show_scene`](super::show_scene).

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use lanterna::graph::{ImageHandle, RenderGraph};
use lanterna::reload::{FileStamps, SETTLE};
use lanterna::Context;
use lanterna_scene::{Camera, Scene, SceneRenderer, FRAMES_IN_FLIGHT};

use super::WindowScene;

/// The most files beside the scene that are watched (the first ones by
/// name); the scene file itself always is.
pub const WATCHED_FILES: usize = 256;

/// How often the files are looked at: a scan of the folder is not a cost
/// every frame should pay.
pub const POLL_INTERVAL: Duration = Duration::from_millis(100);

/// The scene file and the files beside it (at most [`WATCHED_FILES`]).
fn watched_files(scene: &Path) -> FileStamps {
    let dir = scene.parent().filter(|d| !d.as_os_str().is_empty());
    let dir = dir.unwrap_or(Path::new("."));
    let mut beside: Vec<PathBuf> = match std::fs::read_dir(dir) {
        Ok(entries) => entries
            .filter_map(|e| e.ok())
            .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
            .map(|e| e.path())
            .filter(|p| p.file_name() != scene.file_name())
            .collect(),
        Err(_) => Vec::new(),
    };
    beside.sort();
    beside.truncate(WATCHED_FILES);
    FileStamps::of(std::iter::once(scene.to_path_buf()).chain(beside))
}

/// A scene file in a window, reloaded when its files change.
pub struct WatchedScene {
    path: PathBuf,
    size: (Option<u32>, Option<u32>),
    renderer: SceneRenderer,
    camera: Camera,
    /// When the animations started, and their length (they loop).
    clock: (Instant, f32),
    stamps: FileStamps,
    /// When the files were last looked at.
    looked: Instant,
    /// A hash of the error last printed (printed once).
    failed: Option<u64>,
    /// An error not printed yet, and when it was seen: printed once the
    /// files stand still for [`SETTLE`](lanterna::reload::SETTLE) (a save
    /// caught half-written fails, and the rest of it replaces it).
    pending: Option<(String, std::time::Instant)>,
    reloads: u64,
}

impl WatchedScene {
    /// Shows `scene` (loaded from `path`, with these size overrides) and
    /// watches its files.
    pub fn new(
        ctx: &Context,
        path: &Path,
        size: (Option<u32>, Option<u32>),
        scene: &Scene,
    ) -> lanterna::Result<Self> {
        Ok(WatchedScene {
            path: path.to_path_buf(),
            size,
            renderer: SceneRenderer::new(ctx, scene, FRAMES_IN_FLIGHT)?,
            camera: scene.camera,
            clock: (Instant::now(), super::scenes::animation_length(scene)),
            stamps: watched_files(path),
            looked: Instant::now(),
            failed: None,
            pending: None,
            reloads: 0,
        })
    }

    /// How many times a new scene replaced the shown one.
    pub fn reloads(&self) -> u64 {
        self.reloads
    }
}

impl WindowScene for WatchedScene {
    fn set_camera(&self, slot: usize, camera: &Camera, aspect: f32) -> lanterna::Result<()> {
        super::scenes::pose_and_aim(&self.renderer, self.clock, slot, camera, aspect)
    }

    fn camera(&self) -> Option<Camera> {
        Some(self.camera)
    }

    fn poll(&mut self, ctx: &Context) -> lanterna::Result<()> {
        if self.looked.elapsed() < POLL_INTERVAL {
            return Ok(());
        }
        self.looked = Instant::now();
        let now = watched_files(&self.path);
        if now == self.stamps {
            if let Some((message, since)) = self.pending.take() {
                if since.elapsed() < SETTLE {
                    self.pending = Some((message, since));
                } else {
                    let mut h = DefaultHasher::new();
                    message.hash(&mut h);
                    if self.failed.replace(h.finish()) != Some(h.finish()) {
                        eprintln!(
                            "lanterna: {message} (the last good scene stays until it is fixed)"
                        );
                    }
                }
            }
            return Ok(());
        }
        // A file still being written (a save truncates, then writes): look
        // again later.
        if now.settling(SETTLE) {
            return Ok(());
        }
        let loaded = lanterna_scene::load_sized(&self.path, self.size.0, self.size.1);
        // Written to while it was read: look again later.
        if now.changed() {
            return Ok(());
        }
        self.stamps = now;
        let scene = loaded.map_err(|e| e.to_string()).and_then(|s| {
            SceneRenderer::new(ctx, &s, FRAMES_IN_FLIGHT)
                .map(|r| (s, r))
                .map_err(|e| e.to_string())
        });
        match scene {
            Ok((s, renderer)) => {
                for w in s.warnings() {
                    eprintln!("{w}");
                }
                // The old renderer's resources wait for the frames in
                // flight that use them as they go.
                self.renderer = renderer;
                self.clock.1 = super::scenes::animation_length(&s);
                self.failed = None;
                self.pending = None;
                self.reloads += 1;
                eprintln!("lanterna: reloaded {}", self.path.display());
            }
            Err(message) => self.pending = Some((message, Instant::now())),
        }
        Ok(())
    }

    fn declare<'a>(&'a self, g: &mut RenderGraph<'a>, slot: usize, target: ImageHandle) {
        self.renderer.declare(g, slot, target);
    }
}
