//! A Vulkan surface on a window.

use std::sync::Arc;

use ash::vk;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};

use crate::context::{Context, Shared};
use crate::error::{Error, Result, VkContext};

/// What a surface can be made on: a window (winit's `Window` is one) that
/// can be shared between threads. The surface keeps it alive.
pub trait WindowSource: HasWindowHandle + HasDisplayHandle + Send + Sync {}

impl<T: HasWindowHandle + HasDisplayHandle + Send + Sync> WindowSource for T {}

/// A `VkSurfaceKHR` on a window; the window lives at least as long.
pub struct Surface {
    /// Keeps the instance alive until the surface is destroyed.
    _shared: Arc<Shared>,
    pub(crate) raw: vk::SurfaceKHR,
    /// VK_KHR_surface's functions (the instance's, cloned).
    loader: ash::khr::surface::Instance,
    /// Kept alive: the surface refers to the window's native handles.
    _window: Arc<dyn WindowSource>,
}

impl std::fmt::Debug for Surface {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Surface").field("raw", &self.raw).finish()
    }
}

impl Surface {
    /// A surface on `window`. The context must have been made with
    /// [`ContextDesc::presenting_to`](crate::ContextDesc::presenting_to) on
    /// the window's display, and its queue must be able to present there.
    pub fn new<W: WindowSource + 'static>(ctx: &Context, window: Arc<W>) -> Result<Self> {
        let shared = ctx.shared.clone();
        let Some(loader) = shared.instance.surface.clone() else {
            return Err(Error::Presentation {
                reason: "the context was made without surface extensions: create it with \
                         ContextDesc::default().presenting_to(&window)"
                    .to_string(),
            });
        };
        let handle_error = |e: raw_window_handle::HandleError| Error::Presentation {
            reason: format!("the window gives no native handle: {e}"),
        };
        let display = window.display_handle().map_err(handle_error)?.as_raw();
        let native = window.window_handle().map_err(handle_error)?.as_raw();
        // SAFETY: the handles come from a live window, which the surface
        // keeps alive (`_window`) until it is destroyed in `Drop`; the
        // instance was created with this display's surface extensions.
        let raw = unsafe {
            ash_window::create_surface(
                &shared.instance.entry,
                &shared.instance.instance,
                display,
                native,
                None,
            )
        }
        .vk("vkCreate*SurfaceKHR")?;
        let surface = Surface {
            _shared: shared.clone(),
            raw,
            loader,
            _window: window,
        };
        // SAFETY: the physical device, family and surface are live.
        let supported = unsafe {
            surface.loader.get_physical_device_surface_support(
                shared.physical,
                shared.queue_family,
                surface.raw,
            )
        }
        .vk("vkGetPhysicalDeviceSurfaceSupportKHR")?;
        if !supported {
            return Err(Error::Presentation {
                reason: format!(
                    "the queue of '{}' cannot present to this window",
                    shared.info.name
                ),
            });
        }
        Ok(surface)
    }

    pub(crate) fn loader(&self) -> &ash::khr::surface::Instance {
        &self.loader
    }
}

impl Drop for Surface {
    fn drop(&mut self) {
        // SAFETY: the swapchain on it (which owns the surface) was destroyed
        // first; the surface belongs to this instance.
        unsafe { self.loader().destroy_surface(self.raw, None) };
    }
}
