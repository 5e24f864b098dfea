//! How a context is asked for: validation, the device, the loader, the
//! surfaces it presents to, the pipeline cache file, strict mode, and the
//! features it requires or must act as if absent.

use std::ffi::CStr;

#[cfg(feature = "window")]
use raw_window_handle::HasDisplayHandle;

use super::debug::Validation;
use super::features::{Feature, Features};
#[cfg(feature = "window")]
use crate::error::{Error, Result};

/// How to create a [`Context`](super::Context). `ContextDesc::default()` reads the
/// environment: `LANTERNA_VALIDATION`, `LANTERNA_DEVICE` (a substring of the
/// device name) and `LANTERNA_VULKAN_LIBRARY` (a path to the loader).
#[derive(Debug, Clone)]
pub struct ContextDesc {
    /// Validation level.
    pub validation: Validation,
    /// Only devices whose name contains this (case-insensitive) are chosen.
    pub device_name: Option<String>,
    /// Load the Vulkan loader from this path instead of `libvulkan.so.1`.
    pub vulkan_library: Option<String>,
    /// The instance extensions a window surface on one display needs; set
    /// by [`ContextDesc::presenting_to`]. Empty: a headless context.
    pub surface_extensions: Vec<&'static CStr>,
    /// Keep the pipeline cache in a file of this directory (one file per
    /// device and driver), read at start and written when the context
    /// ends; `None` (the default): in memory only. Programs pass
    /// [`default_pipeline_cache_dir`](super::default_pipeline_cache_dir).
    pub pipeline_cache_dir: Option<std::path::PathBuf>,
    /// Strict mode: a validation error reported while a submission is
    /// recorded or submitted ([`Context::submit`](super::Context::submit), a graph frame) makes
    /// that call return [`Error::Validation`] naming the VUID, instead of
    /// only logging it. Needs validation on; `LANTERNA_VALIDATION=strict`
    /// turns both on.
    pub strict: bool,
    /// Features the program cannot run without: only devices that offer
    /// them are chosen, and when none does the context fails with
    /// [`Error::MissingFeatures`] (see [`ContextDesc::require`]). The
    /// context enables every other feature the device offers too.
    pub required: Features,
    /// Features the context treats as absent even where the device offers
    /// them: neither enabled nor reported, so a program's fallbacks can be
    /// tested on a device that has everything. Set with
    /// `ContextDesc::act_as_if_absent` (the `testing` feature) or
    /// `LANTERNA_ABSENT_FEATURES`; empty otherwise.
    pub(crate) absent: Features,
}

impl Default for ContextDesc {
    fn default() -> Self {
        ContextDesc {
            validation: Validation::from_env(),
            device_name: std::env::var("LANTERNA_DEVICE")
                .ok()
                .filter(|s| !s.is_empty()),
            vulkan_library: std::env::var("LANTERNA_VULKAN_LIBRARY")
                .ok()
                .filter(|s| !s.is_empty()),
            surface_extensions: Vec::new(),
            pipeline_cache_dir: None,
            strict: std::env::var("LANTERNA_VALIDATION").as_deref() == Ok("strict"),
            required: Features::NONE,
            absent: absent_from_env(),
        }
    }
}

/// With the `testing` feature, the features `LANTERNA_ABSENT_FEATURES` (a
/// comma-separated list of [`Feature::name`]s, or `all`) names; an unknown
/// name is warned about and skipped. Without it, none.
fn absent_from_env() -> Features {
    if !cfg!(feature = "testing") {
        return Features::NONE;
    }
    let Ok(list) = std::env::var("LANTERNA_ABSENT_FEATURES") else {
        return Features::NONE;
    };
    if list.trim() == "all" {
        return Features::all();
    }
    list.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .filter_map(|s| {
            let f = Feature::from_name(s);
            if f.is_none() {
                log::warn!("lanterna: LANTERNA_ABSENT_FEATURES names no feature '{s}'");
            }
            f
        })
        .collect()
}

impl ContextDesc {
    /// Sets the validation level.
    pub fn validation(mut self, validation: Validation) -> Self {
        self.validation = validation;
        self
    }

    /// Strict mode (see [`ContextDesc::strict`](ContextDesc#structfield.strict)): validation
    /// errors during a submission become its `Err`. Turns validation on if
    /// it was off.
    pub fn strict(mut self, strict: bool) -> Self {
        self.strict = strict;
        if strict && self.validation == Validation::Off {
            self.validation = Validation::On;
        }
        self
    }

    /// Requires `features` (one [`Feature`] or a [`Features`] set) besides
    /// any required before: a device without them is passed over, and when
    /// no device has them the context fails with
    /// [`Error::MissingFeatures`] naming what the best device lacks.
    ///
    /// ```no_run
    /// use lanterna::{Context, ContextDesc, Feature};
    /// let ctx = Context::with_desc(ContextDesc::default().require(Feature::DescriptorIndexing))?;
    /// assert!(ctx.features().contains(Feature::DescriptorIndexing));
    /// # Ok::<(), lanterna::Error>(())
    /// ```
    pub fn require(mut self, features: impl Into<Features>) -> Self {
        self.required = self.required.union(features.into());
        self
    }

    /// Makes the context act as if the device lacked `features`: they are
    /// neither enabled nor in [`Context::features`](super::Context::features), and requiring one
    /// fails as on a device without it. For testing fallbacks on a device
    /// that has everything; `LANTERNA_ABSENT_FEATURES=ray-query,...` does
    /// the same for every context of a test run.
    #[cfg(feature = "testing")]
    pub fn act_as_if_absent(mut self, features: impl Into<Features>) -> Self {
        self.absent = self.absent.union(features.into());
        self
    }

    /// The features this context will treat as absent (see
    /// `act_as_if_absent`, `testing` feature).
    pub fn absent(&self) -> Features {
        self.absent
    }

    /// Keeps the pipeline cache in `dir` (see
    /// [`ContextDesc::pipeline_cache_dir`]), or in memory with `None`.
    pub fn pipeline_cache_dir(mut self, dir: Option<std::path::PathBuf>) -> Self {
        self.pipeline_cache_dir = dir;
        self
    }

    /// Makes the context able to present to windows of `display` (a winit
    /// event loop or window): the instance gets the surface extensions of
    /// that kind of display, and only devices that offer VK_KHR_swapchain
    /// are chosen.
    #[cfg(feature = "window")]
    pub fn presenting_to(mut self, display: &impl HasDisplayHandle) -> Result<Self> {
        let handle = display.display_handle().map_err(|e| Error::Presentation {
            reason: format!("the display gives no handle: {e}"),
        })?;
        let names = ash_window::enumerate_required_extensions(handle.as_raw()).map_err(|_| {
            Error::Presentation {
                reason: "Vulkan has no surface extension for this kind of display \
                         (Lanterna presents to X11 and Wayland windows)"
                    .to_string(),
            }
        })?;
        self.surface_extensions = names
            .iter()
            // SAFETY: ash-window returns pointers to ash's static,
            // NUL-terminated extension names.
            .map(|&p| unsafe { CStr::from_ptr(p) })
            .collect();
        Ok(self)
    }
}
