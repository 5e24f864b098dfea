//! Shaders reloaded while the program runs. A [`WatchedShader`] compiles
//! a GLSL file (its `#include`s expanded) and remembers every file it read;
//! [`WatchedShader::poll`], called once a frame, notices when one of them
//! changed (size, modification time, then content), compiles and reflects
//! it again and swaps in the new module. The next frame's draws use it:
//! pipelines are cached by the module's content, so the new code gets its
//! own pipeline (and its own specialized variants) while the old ones stay
//! valid for frames still in flight.
//!
//! A broken edit keeps the old module: a compile error (with its
//! `file:line:column`) or an interface that changed (inputs, outputs,
//! descriptors, push constants or specialization constants the program's
//! draws are written against) is reported once, as [`Reload::Failed`], and
//! the shader recovers when the file is fixed. A save is read only once
//! its files have been still for [`SETTLE`], and a failure is reported only
//! once they stay still for as long, so a save caught half-written (an
//! editor truncates, then writes) is never reported.
//!
//! ```no_run
//! use lanterna::reload::{Reload, WatchedShader};
//! # fn f(ctx: &lanterna::Context) -> lanterna::Result<()> {
//! let mut fs = WatchedShader::new(ctx, "shaders/tint.frag", &Default::default())?;
//! loop {
//!     match fs.poll(ctx) {
//!         Reload::Failed(e) => eprintln!("{e}"), // once per broken edit
//!         Reload::Reloaded | Reload::Unchanged => {}
//!     }
//!     // ... declare this frame's draws with fs.module() ...
//! #   break;
//! }
//! # Ok(()) }
//! ```

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

use lanterna_glsl::{GlslModule, GlslOptions, ShaderStage};

use crate::context::Context;
use crate::error::{Error, Result};
use crate::reflect::Reflection;
use crate::shader::ShaderModule;

/// What [`WatchedShader::poll`] found.
#[derive(Debug)]
pub enum Reload {
    /// No file changed (or it changed back to what failed last time).
    Unchanged,
    /// A file changed and the new module is in use.
    Reloaded,
    /// A file changed and the new source does not compile, or its
    /// interface differs: the old module stays in use. Reported once per
    /// broken content.
    Failed(Error),
}

/// One file: what it looked like (modification time and size) when last
/// looked at.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
struct Stamp {
    path: PathBuf,
    modified: Option<SystemTime>,
    len: u64,
}

impl Stamp {
    fn of(path: &Path) -> Stamp {
        let meta = std::fs::metadata(path).ok();
        Stamp {
            path: path.to_path_buf(),
            modified: meta.as_ref().and_then(|m| m.modified().ok()),
            len: meta.map_or(u64::MAX, |m| m.len()),
        }
    }
}

/// Files and what each looked like when last looked at (one `stat` a
/// file): how a watcher notices a save. [`WatchedShader`] and the
/// window's watched scene both keep one.
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash)]
pub struct FileStamps(Vec<Stamp>);

impl FileStamps {
    /// The files at `paths` as they are now (each once, in order).
    pub fn of<P: AsRef<Path>>(paths: impl IntoIterator<Item = P>) -> Self {
        let mut out: Vec<Stamp> = Vec::new();
        for p in paths {
            let p = p.as_ref();
            if !out.iter().any(|s| s.path == p) {
                out.push(Stamp::of(p));
            }
        }
        FileStamps(out)
    }

    /// The files, in order.
    pub fn paths(&self) -> impl Iterator<Item = &Path> {
        self.0.iter().map(|s| s.path.as_path())
    }

    /// The same files as they are now.
    pub fn now(&self) -> Self {
        Self::of(self.paths())
    }

    /// Whether one of them changed (size or modification time) since.
    pub fn changed(&self) -> bool {
        self.now() != *self
    }

    /// Whether one of them was modified less than `settle` ago (or, by the
    /// clock, in the future): a save that may still be being written.
    pub fn settling(&self, settle: Duration) -> bool {
        let now = SystemTime::now();
        self.0.iter().any(|s| {
            s.modified
                .is_some_and(|m| now.duration_since(m).map_or(true, |age| age < settle))
        })
    }

    /// These files and, after them, those of `other` not among them.
    fn with(mut self, other: &FileStamps) -> Self {
        for s in &other.0 {
            if !self.0.iter().any(|t| t.path == s.path) {
                self.0.push(Stamp::of(&s.path));
            }
        }
        self
    }
}

/// A GLSL shader file, recompiled when it or one of its includes changes.
pub struct WatchedShader {
    path: PathBuf,
    stage: ShaderStage,
    options: GlslOptions,
    module: ShaderModule,
    files: FileStamps,
    /// A hash of the expanded source now in use, and of the last one that
    /// failed (reported once).
    in_use: u64,
    failed: Option<u64>,
    generation: u64,
    settle: Duration,
    /// A failure not reported yet: its key, when it was seen, the error.
    /// Reported once the files stay as they are for the settle time (a
    /// save caught half-written fails, and the rest of it replaces it).
    pending: Option<(u64, Instant, Error)>,
}

/// How long a changed file must stay untouched before it is read
/// ([`WatchedShader::set_settle`]): an editor's save (or `std::fs::write`)
/// truncates the file and then writes it, and a frame that reads it in
/// between would see half a shader.
pub const SETTLE: Duration = Duration::from_millis(50);

impl std::fmt::Debug for WatchedShader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WatchedShader")
            .field("path", &self.path)
            .field("generation", &self.generation)
            .finish()
    }
}

fn hash_of(text: &str) -> u64 {
    let mut h = DefaultHasher::new();
    text.hash(&mut h);
    h.finish()
}

/// Reads and parses `path`: the module (or the error) and the files read.
fn parse(
    path: &Path,
    stage: ShaderStage,
    options: &GlslOptions,
) -> (Result<GlslModule>, FileStamps) {
    match GlslModule::parse_file(path, stage, options) {
        Ok(m) => {
            let files = FileStamps::of(
                std::iter::once(path).chain(m.expanded().files.iter().map(PathBuf::as_path)),
            );
            (Ok(m), files)
        }
        // A broken file names only itself.
        Err(e) => (
            Err(lanterna_glsl::CompileError::join(e).into()),
            FileStamps::of([path]),
        ),
    }
}

/// What of `new` differs from `old` that the program's draws are written
/// against, if anything.
fn interface_change(old: &Reflection, new: &Reflection) -> Option<String> {
    if old.inputs != new.inputs {
        return Some("its inputs changed".into());
    }
    if old.outputs != new.outputs {
        return Some("its outputs changed".into());
    }
    if old.descriptors != new.descriptors {
        let names = |r: &Reflection| -> Vec<String> {
            r.descriptors
                .iter()
                .map(|d| d.name.clone().unwrap_or_else(|| "(unnamed)".into()))
                .collect()
        };
        return Some(format!(
            "its descriptors changed (were {:?}, now {:?})",
            names(old),
            names(new)
        ));
    }
    if old.push_constants != new.push_constants {
        return Some("its push constants changed".into());
    }
    let constants = |r: &Reflection| -> Vec<(u32, Option<String>, String)> {
        r.spec_constants
            .iter()
            .map(|c| (c.id, c.name.clone(), c.ty.glsl_name()))
            .collect()
    };
    if constants(old) != constants(new) {
        return Some("its specialization constants changed".into());
    }
    if old.workgroup_size != new.workgroup_size {
        return Some("its workgroup size changed".into());
    }
    None
}

impl WatchedShader {
    /// Compiles the GLSL file at `path` (its stage from the extension:
    /// `.vert`, `.frag`, `.comp`), `#include`s looked for beside it, then
    /// along `options.include_path`. The first compile must succeed.
    pub fn new(ctx: &Context, path: impl AsRef<Path>, options: &GlslOptions) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let stage = ShaderStage::of_file(&path)?;
        let (glsl, files) = parse(&path, stage, options);
        let glsl = glsl?;
        let in_use = hash_of(&glsl.expanded().text);
        let module = ShaderModule::from_glsl_module(ctx, glsl)?;
        Ok(WatchedShader {
            path,
            stage,
            options: options.clone(),
            module,
            files,
            in_use,
            failed: None,
            generation: 0,
            settle: SETTLE,
            pending: None,
        })
    }

    /// How long a changed file must stay untouched before it is read
    /// ([`SETTLE`] by default; zero for a program that writes the files
    /// itself between polls).
    pub fn set_settle(&mut self, settle: Duration) {
        self.settle = settle;
    }

    /// The module in use: the last source that compiled with the same
    /// interface.
    pub fn module(&self) -> &ShaderModule {
        &self.module
    }

    /// How many times a new module was swapped in.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The files it watches: the shader and the includes it read.
    pub fn files(&self) -> impl Iterator<Item = &Path> {
        self.files.paths()
    }

    /// Whether a watched file's size or modification time changed since
    /// it was last read (cheap: one `stat` a file).
    pub fn changed(&self) -> bool {
        self.files.changed()
    }

    /// Checks the files and, when one changed, compiles the shader again:
    /// see [`Reload`]. Call it between frames (the old module is dropped
    /// on success; pipelines made from it stay valid).
    pub fn poll(&mut self, ctx: &Context) -> Reload {
        if !self.changed() {
            // A failure the files have stood still on for the settle time.
            if let Some((key, since, e)) = self.pending.take() {
                if since.elapsed() >= self.settle {
                    return self.fail(key, e);
                }
                self.pending = Some((key, since, e));
            }
            return Reload::Unchanged;
        }
        // A file still being written: look again at a later poll.
        let before = self.files.now();
        if before.settling(self.settle) {
            return Reload::Unchanged;
        }
        let (glsl, files) = parse(&self.path, self.stage, &self.options);
        // Written to while it was read: what was read may be half of it.
        if before.changed() {
            return Reload::Unchanged;
        }
        let glsl = match glsl {
            Ok(g) => g,
            Err(e) => {
                // Keep watching the includes read before too (a failed
                // parse names only the shader's own file). One report a
                // broken save: the key is the error and the files' stamps.
                self.files = files.with(&before);
                let mut h = DefaultHasher::new();
                e.to_string().hash(&mut h);
                self.files.hash(&mut h);
                return self.failing(h.finish(), e);
            }
        };
        self.files = files;
        let text_hash = hash_of(&glsl.expanded().text);
        if text_hash == self.in_use {
            // Touched, or changed back: the module in use is this source.
            self.failed = None;
            self.pending = None;
            return Reload::Unchanged;
        }
        let name = glsl.name().to_string();
        let module = match ShaderModule::from_glsl_module(ctx, glsl) {
            Ok(m) => m,
            Err(e) => return self.failing(text_hash, e),
        };
        if let Some(why) = interface_change(self.module.reflection(), module.reflection()) {
            let e = Error::Reload {
                file: name,
                why: format!(
                    "{why}; the program's draws are written against the old interface, so the \
                     old shader stays in use until the file matches it again"
                ),
            };
            return self.failing(text_hash, e);
        }
        self.module = module;
        self.in_use = text_hash;
        self.failed = None;
        self.pending = None;
        self.generation += 1;
        Reload::Reloaded
    }

    /// A failure seen now: reported at once with no settle time, else
    /// held until the files stand still.
    fn failing(&mut self, key: u64, e: Error) -> Reload {
        if self.settle.is_zero() {
            return self.fail(key, e);
        }
        self.pending = Some((key, Instant::now(), e));
        Reload::Unchanged
    }

    fn fail(&mut self, key: u64, e: Error) -> Reload {
        if self.failed == Some(key) {
            return Reload::Unchanged;
        }
        self.failed = Some(key);
        Reload::Failed(e)
    }
}
