//! Pipelines cached by their description, in memory, with a
//! `VkPipelineCache` that can be saved to a file and loaded from it.

use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use ash::vk;

use super::{GraphicsPipeline, GraphicsPipelineDesc};
use crate::context::{Context, Shared};
use crate::error::{Error, Result, VkContext};
use crate::lru::Lru;

/// Pipelines a cache holds unless told otherwise.
pub const DEFAULT_PIPELINE_LIMIT: usize = 256;

/// A cache of graphics pipelines keyed by their description (shader
/// contents, vertex types, topology, formats, culling), backed by a
/// `VkPipelineCache`.
pub struct PipelineCache {
    shared: Arc<Shared>,
    ctx: Context,
    raw: vk::PipelineCache,
    /// Whether `raw` is this cache's own (else the context's).
    owns_raw: bool,
    pipelines: Mutex<Lru<u64, Arc<GraphicsPipeline>>>,
    hits: std::sync::atomic::AtomicU64,
    misses: std::sync::atomic::AtomicU64,
    path: Option<PathBuf>,
}

impl std::fmt::Debug for PipelineCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PipelineCache")
            .field("path", &self.path)
            .field("hits", &self.hits())
            .field("misses", &self.misses())
            .finish()
    }
}

impl PipelineCache {
    /// An empty cache of pipelines, created through the context's
    /// `VkPipelineCache` (kept in a file when the context was made with
    /// [`ContextDesc::pipeline_cache_dir`](crate::ContextDesc::pipeline_cache_dir)).
    pub fn new(ctx: &Context) -> Result<Self> {
        Ok(PipelineCache {
            shared: ctx.shared.clone(),
            ctx: ctx.clone(),
            raw: ctx.shared.pipeline_cache,
            owns_raw: false,
            pipelines: Mutex::new(Lru::new(DEFAULT_PIPELINE_LIMIT)),
            hits: Default::default(),
            misses: Default::default(),
            path: None,
        })
    }

    /// A cache backed by the file at `path`: its contents seed the Vulkan
    /// cache when the file exists (data from another device or driver is
    /// ignored by the driver, as Vulkan specifies), and
    /// [`PipelineCache::save`] writes it back.
    pub fn open(ctx: &Context, path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let data = crate::context::read_cache_file(&path);
        Self::with_data(ctx, &data, Some(path))
    }

    fn with_data(ctx: &Context, data: &[u8], path: Option<PathBuf>) -> Result<Self> {
        let shared = ctx.shared.clone();
        // Only data this device wrote is handed to the driver.
        let data = if crate::context::header_matches(&shared.info, data) {
            data
        } else {
            &[]
        };
        let info = vk::PipelineCacheCreateInfo::default().initial_data(data);
        // SAFETY: the initial data is empty or was checked to carry this
        // device's header; the driver validates the rest.
        let raw = unsafe { shared.device().create_pipeline_cache(&info, None) }
            .vk("vkCreatePipelineCache")?;
        Ok(PipelineCache {
            shared,
            ctx: ctx.clone(),
            raw,
            owns_raw: true,
            pipelines: Mutex::new(Lru::new(DEFAULT_PIPELINE_LIMIT)),
            hits: Default::default(),
            misses: Default::default(),
            path,
        })
    }

    /// The pipeline for `desc`: the cached one when an equal description
    /// was built before, otherwise a new one (through the Vulkan cache).
    pub fn graphics(&self, desc: &GraphicsPipelineDesc<'_>) -> Result<Arc<GraphicsPipeline>> {
        use std::sync::atomic::Ordering::Relaxed;
        let key = key_of(desc);
        let mut map = self.pipelines.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(p) = map.get(&key) {
            self.hits.fetch_add(1, Relaxed);
            return Ok(p.clone());
        }
        self.misses.fetch_add(1, Relaxed);
        let pipeline = Arc::new(GraphicsPipeline::build(&self.ctx, desc, self.raw)?);
        // An evicted pipeline lives on in the frames that still hold it.
        drop(map.insert(key, pipeline.clone()));
        Ok(pipeline)
    }

    /// The pipelines of `descs`, in order: those built before from the
    /// cache, the others created together in one `vkCreateGraphicsPipelines`
    /// call (a frame's pipelines compiled at once, which a driver may do in
    /// parallel). Returns how many were created.
    pub fn graphics_batch(&self, descs: &[GraphicsPipelineDesc<'_>]) -> Result<usize> {
        use std::sync::atomic::Ordering::Relaxed;
        let mut map = self.pipelines.lock().unwrap_or_else(|p| p.into_inner());
        let mut keys = Vec::new();
        let mut todo = Vec::new();
        for desc in descs {
            let key = key_of(desc);
            if map.get(&key).is_some() || keys.contains(&key) {
                continue;
            }
            keys.push(key);
            todo.push(super::create::Parts::new(&self.ctx, desc)?);
        }
        super::create::create_all(&self.shared, self.raw, &mut todo)?;
        self.misses.fetch_add(todo.len() as u64, Relaxed);
        let created = todo.len();
        for (key, parts) in keys.into_iter().zip(todo) {
            drop(map.insert(key, Arc::new(parts.pipeline)));
        }
        Ok(created)
    }

    /// Holds at most `limit` pipelines (at least 1), evicting the least
    /// recently used (default [`DEFAULT_PIPELINE_LIMIT`]). A frame that
    /// still uses an evicted pipeline keeps it alive until it finishes.
    pub fn set_limit(&self, limit: usize) {
        let mut map = self.pipelines.lock().unwrap_or_else(|p| p.into_inner());
        drop(map.set_limit(limit));
    }

    /// The most pipelines held at once.
    pub fn limit(&self) -> usize {
        self.pipelines.lock().map(|m| m.limit()).unwrap_or(0)
    }

    /// Pipelines evicted so far.
    pub fn evictions(&self) -> u64 {
        self.pipelines.lock().map(|m| m.evictions()).unwrap_or(0)
    }

    /// Lookups answered from memory.
    pub fn hits(&self) -> u64 {
        self.hits.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Lookups that built a pipeline.
    pub fn misses(&self) -> u64 {
        self.misses.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Pipelines held.
    pub fn len(&self) -> usize {
        self.pipelines.lock().map(|m| m.len()).unwrap_or(0)
    }

    /// Whether no pipeline is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The Vulkan cache's data.
    pub fn data(&self) -> Result<Vec<u8>> {
        // SAFETY: the cache is a live object of this device.
        unsafe { self.shared.device().get_pipeline_cache_data(self.raw) }
            .vk("vkGetPipelineCacheData")
    }

    /// Writes the Vulkan cache's data to the file given to
    /// [`PipelineCache::open`].
    pub fn save(&self) -> Result<()> {
        let Some(path) = &self.path else {
            return Err(Error::InvalidInput {
                what: "pipeline cache save".to_string(),
                why: "this cache has no file; create it with PipelineCache::open".to_string(),
            });
        };
        let data = self.data()?;
        if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
            return Err(Error::InvalidInput {
                what: format!("pipeline cache file {}", path.display()),
                why: "it is a symbolic link, which a save would write through: give a file"
                    .to_string(),
            });
        }
        std::fs::write(path, data).map_err(|e| Error::InvalidInput {
            what: format!("pipeline cache file {}", path.display()),
            why: e.to_string(),
        })
    }
}

impl Drop for PipelineCache {
    fn drop(&mut self) {
        if let Ok(mut map) = self.pipelines.lock() {
            map.clear();
        }
        if self.owns_raw {
            // SAFETY: pipeline creation through the cache has returned.
            unsafe { self.shared.device().destroy_pipeline_cache(self.raw, None) };
        }
    }
}

fn key_of(desc: &GraphicsPipelineDesc<'_>) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    desc.vertex.content_hash().hash(&mut h);
    desc.fragment.content_hash().hash(&mut h);
    for b in &desc.vertex_bindings {
        (b.binding, b.stride, b.input_rate.as_raw()).hash(&mut h);
        for f in &b.fields {
            (
                f.name,
                f.location,
                f.offset,
                f.components,
                f.columns,
                f.scalar,
            )
                .hash(&mut h);
        }
    }
    desc.topology.hash(&mut h);
    for f in &desc.color_formats {
        f.as_raw().hash(&mut h);
    }
    desc.depth_format.map(|f| f.as_raw()).hash(&mut h);
    desc.cull_mode.as_raw().hash(&mut h);
    desc.front_face.as_raw().hash(&mut h);
    desc.blend.hash(&mut h);
    desc.depth_write.hash(&mut h);
    let mut spec: Vec<_> = desc.specialization.entries().iter().collect();
    spec.sort_by(|a, b| a.0.cmp(&b.0));
    spec.hash(&mut h);
    desc.dynamic_uniforms.hash(&mut h);
    desc.samples.as_raw().hash(&mut h);
    desc.alpha_to_coverage.hash(&mut h);
    h.finish()
}
