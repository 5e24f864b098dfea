//! The context's `VkPipelineCache`, and its file: read when the context
//! starts (only data this device and driver wrote is handed to the
//! driver), written whole or not at all when it ends (a temporary file
//! renamed over the old one, so programs starting and ending at once never
//! see a torn cache).

use std::path::{Path, PathBuf};

use ash::vk;

use super::device::DeviceInfo;
use crate::error::{Result, VkContext};

/// Where programs keep their pipeline caches by default:
/// `$XDG_CACHE_HOME/lanterna`, else `$HOME/.cache/lanterna`; `None` when
/// neither is set.
pub fn default_pipeline_cache_dir() -> Option<PathBuf> {
    let from = |var: &str| {
        std::env::var_os(var)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    from("XDG_CACHE_HOME")
        .or_else(|| from("HOME").map(|h| h.join(".cache")))
        .map(|d| d.join("lanterna"))
}

/// The cache file of one device in `dir`: vendor, device and the driver's
/// pipeline-cache UUID in the name, so each device and driver version has
/// its own.
pub(crate) fn file_for(dir: &Path, info: &DeviceInfo) -> PathBuf {
    let uuid: String = info
        .pipeline_cache_uuid
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    dir.join(format!(
        "pipelines-{:04x}-{:04x}-{uuid}.bin",
        info.vendor_id, info.device_id
    ))
}

/// Whether `data` starts with a version-one cache header of this device
/// (vendor, device and pipeline-cache UUID).
pub(crate) fn header_matches(info: &DeviceInfo, data: &[u8]) -> bool {
    if data.len() < 32 {
        return false;
    }
    let word = |i: usize| u32::from_le_bytes([data[i], data[i + 1], data[i + 2], data[i + 3]]);
    word(0) as usize >= 32
        && word(4) == 1
        && word(8) == info.vendor_id
        && word(12) == info.device_id
        && data[16..32] == info.pipeline_cache_uuid
}

/// Creates the cache, seeded from `file` when it holds this device's data
/// (anything else, a missing or unreadable file included, starts empty).
pub(crate) fn create(
    device: &ash::Device,
    info: &DeviceInfo,
    file: Option<&Path>,
) -> Result<vk::PipelineCache> {
    let data = file.map(read_cache).unwrap_or_default();
    let data: &[u8] = if header_matches(info, &data) {
        &data
    } else {
        if !data.is_empty() {
            log::info!(
                "lanterna: ignoring the pipeline cache {} (another device or driver wrote it)",
                file.map(|f| f.display().to_string()).unwrap_or_default()
            );
        }
        &[]
    };
    let create_info = vk::PipelineCacheCreateInfo::default().initial_data(data);
    // SAFETY: the initial data is empty or carries this device's header;
    // the driver validates the rest (and ignores what it cannot use).
    unsafe { device.create_pipeline_cache(&create_info, None) }.vk("vkCreatePipelineCache")
}

/// The most bytes a pipeline cache file may hold (256 MiB; lit-spheres'
/// is under 1 MiB): a larger one is ignored, not read.
pub const PIPELINE_CACHE_FILE_LIMIT: u64 = 256 << 20;

/// The cache file's bytes; empty when it is missing, and (with a warning)
/// when it is a link, not a regular file, larger than
/// [`PIPELINE_CACHE_FILE_LIMIT`] or unreadable.
pub(crate) fn read_cache(file: &Path) -> Vec<u8> {
    match crate::files::read_bounded_nofollow(file, PIPELINE_CACHE_FILE_LIMIT) {
        Ok(data) => data,
        Err(crate::files::FileError::Io { source, .. })
            if source.kind() == std::io::ErrorKind::NotFound =>
        {
            Vec::new()
        }
        Err(e) => {
            log::warn!("lanterna: ignoring the pipeline cache: {e}");
            Vec::new()
        }
    }
}

/// Writes `cache`'s data to `file`: into a temporary file beside it, then
/// renamed over it.
pub(crate) fn save(device: &ash::Device, cache: vk::PipelineCache, file: &Path) -> Result<()> {
    // SAFETY: the cache is a live object of this device.
    let data = unsafe { device.get_pipeline_cache_data(cache) }.vk("vkGetPipelineCacheData")?;
    let io = |e: std::io::Error| crate::Error::InvalidInput {
        what: format!("pipeline cache file {}", file.display()),
        why: format!("{e} (run with --no-pipeline-cache, or make the directory writable)"),
    };
    if let Some(dir) = file.parent() {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    let tmp = file.with_extension(format!("{}-{nanos}.tmp", std::process::id()));
    let written = std::fs::write(&tmp, &data).and_then(|()| std::fs::rename(&tmp, file));
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written.map_err(io)
}
