//! The swapchain: its images, their semaphores, creation and recreation,
//! acquiring and presenting. Frames go through
//! [`GraphRunner::acquire`](crate::graph::GraphRunner::acquire) and
//! [`GraphRunner::present`](crate::graph::GraphRunner::present), which
//! wait for the frames in flight before anything here is recreated.

use std::sync::Arc;

use ash::vk;

use super::surface::Surface;
use crate::context::{Context, Shared};
use crate::error::{Error, Result, VkContext};
use crate::memory::Image;

/// How a swapchain shows its images.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PresentMode {
    /// Waits for vertical blank (vsync on): FIFO, always available.
    Fifo,
    /// Replaces the queued image, never tears (vsync off, preferred).
    Mailbox,
    /// Shows at once, may tear (vsync off, when there is no mailbox).
    Immediate,
}

impl PresentMode {
    fn raw(self) -> vk::PresentModeKHR {
        match self {
            PresentMode::Fifo => vk::PresentModeKHR::FIFO,
            PresentMode::Mailbox => vk::PresentModeKHR::MAILBOX,
            PresentMode::Immediate => vk::PresentModeKHR::IMMEDIATE,
        }
    }
}

/// What swapchain to make: the window's size in pixels and vsync.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SwapchainDesc {
    /// Width in pixels (the surface's own extent wins where it has one).
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Vsync on: FIFO. Off: mailbox, else immediate, else FIFO.
    pub vsync: bool,
    /// sRGB images (the hardware encodes linear colour as it is written,
    /// as a viewer of glTF models wants); else UNORM, which shows what a
    /// headless render of docs/lighting.md's linear values writes to PNG.
    pub srgb: bool,
}

impl SwapchainDesc {
    /// `width`×`height` with vsync on.
    pub fn new(width: u32, height: u32) -> Self {
        SwapchainDesc {
            width,
            height,
            vsync: true,
            srgb: false,
        }
    }
}

/// A swapchain on a [`Surface`], which it owns. Its images are 8-bit UNORM
/// (BGRA or RGBA, so they show what a headless render writes to PNG), usable
/// as color attachments and, where the surface allows, as copy sources
/// (screenshots) and destinations.
pub struct Swapchain {
    shared: Arc<Shared>,
    /// VK_KHR_swapchain's functions (the device's, cloned).
    functions: ash::khr::swapchain::Device,
    raw: vk::SwapchainKHR,
    images: Vec<Arc<Image>>,
    /// Signalled by the frame rendering into image i, waited for by its
    /// present: one per image, so a semaphore is reused only once its image
    /// comes back from the presentation engine.
    render_done: Vec<vk::Semaphore>,
    format: vk::Format,
    extent: vk::Extent2D,
    /// The images' usage: color attachment, plus copies where allowed.
    usage: vk::ImageUsageFlags,
    mode: PresentMode,
    desc: SwapchainDesc,
    /// Must be recreated before the next acquire.
    stale: bool,
    /// Recreations so far (0 after `new`).
    generation: u64,
    // Dropped last: the swapchain is destroyed before its surface.
    surface: Surface,
}

impl std::fmt::Debug for Swapchain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Swapchain")
            .field("format", &self.format)
            .field("extent", &self.extent)
            .field("images", &self.images.len())
            .field("mode", &self.mode)
            .field("generation", &self.generation)
            .finish()
    }
}

/// One acquired swapchain image, to be rendered through a graph
/// ([`RenderGraph::import_swapchain`](crate::graph::RenderGraph::import_swapchain))
/// and handed back with
/// [`GraphRunner::present`](crate::graph::GraphRunner::present).
#[derive(Debug)]
#[must_use = "an acquired frame must be presented"]
pub struct SwapchainFrame {
    /// Set once a present of it was submitted: it cannot be presented twice.
    pub(crate) presented: std::cell::Cell<bool>,
    pub(crate) image: Arc<Image>,
    pub(crate) index: u32,
    pub(crate) acquired: vk::Semaphore,
    pub(crate) render_done: vk::Semaphore,
    pub(crate) swapchain: vk::SwapchainKHR,
}

impl SwapchainFrame {
    /// The image's size.
    pub fn extent(&self) -> vk::Extent2D {
        self.image.extent_2d()
    }

    /// The image's format.
    pub fn format(&self) -> vk::Format {
        self.image.format()
    }

    /// Which of the swapchain's images it is.
    pub fn index(&self) -> u32 {
        self.index
    }
}

impl Swapchain {
    /// A swapchain on `surface` as `desc` says. A zero-sized window (a
    /// minimized one) makes no images yet: acquiring gives no frame until it
    /// is resized.
    pub fn new(ctx: &Context, surface: Surface, desc: SwapchainDesc) -> Result<Self> {
        let Some(functions) = ctx.shared.swapchain_device.clone() else {
            return Err(Error::Presentation {
                reason: "the context was made without VK_KHR_swapchain: create it with \
                         ContextDesc::default().presenting_to(&window)"
                    .to_string(),
            });
        };
        let mut swapchain = Swapchain {
            shared: ctx.shared.clone(),
            functions,
            raw: vk::SwapchainKHR::null(),
            images: Vec::new(),
            render_done: Vec::new(),
            format: vk::Format::UNDEFINED,
            extent: vk::Extent2D::default(),
            usage: vk::ImageUsageFlags::empty(),
            mode: PresentMode::Fifo,
            desc,
            stale: true,
            generation: 0,
            surface,
        };
        swapchain.build()?;
        swapchain.generation = 0;
        Ok(swapchain)
    }

    /// The window now has this size: the swapchain is recreated before the
    /// next frame.
    pub fn resize(&mut self, width: u32, height: u32) {
        if (width, height) != (self.desc.width, self.desc.height) {
            self.desc.width = width;
            self.desc.height = height;
            self.stale = true;
        }
    }

    /// Turns vsync on or off (recreated before the next frame).
    pub fn set_vsync(&mut self, vsync: bool) {
        if vsync != self.desc.vsync {
            self.desc.vsync = vsync;
            self.stale = true;
        }
    }

    /// The images' size (zero while the window has no area).
    pub fn extent(&self) -> vk::Extent2D {
        self.extent
    }

    /// The images' format.
    pub fn format(&self) -> vk::Format {
        self.format
    }

    /// The present mode in use.
    pub fn present_mode(&self) -> PresentMode {
        self.mode
    }

    /// How many images it has.
    pub fn image_count(&self) -> usize {
        self.images.len()
    }

    /// How many times it was recreated.
    pub fn recreations(&self) -> u64 {
        self.generation
    }

    /// Whether its images can be copied from (screenshots).
    pub fn can_copy_from(&self) -> bool {
        self.usage.contains(vk::ImageUsageFlags::TRANSFER_SRC)
    }

    fn functions(&self) -> &ash::khr::swapchain::Device {
        &self.functions
    }

    /// Whether the next acquire must recreate it first.
    pub(crate) fn is_stale(&self) -> bool {
        self.stale
    }

    /// Whether it has images to render to (the window has an area).
    pub(crate) fn has_images(&self) -> bool {
        !self.images.is_empty()
    }

    /// Recreates the swapchain for the current size and vsync setting. The
    /// caller has made sure no frame using it is in flight.
    pub(crate) fn rebuild(&mut self) -> Result<()> {
        self.shared.wait_idle()?;
        self.build()
    }

    fn build(&mut self) -> Result<()> {
        let loader = self.surface.loader();
        let physical = self.shared.physical;
        let surface = self.surface.raw;
        // SAFETY: live physical device and surface (for the three queries).
        let caps = unsafe { loader.get_physical_device_surface_capabilities(physical, surface) }
            .vk("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?;
        // SAFETY: as above.
        let formats = unsafe { loader.get_physical_device_surface_formats(physical, surface) }
            .vk("vkGetPhysicalDeviceSurfaceFormatsKHR")?;
        // SAFETY: as above.
        let modes = unsafe { loader.get_physical_device_surface_present_modes(physical, surface) }
            .vk("vkGetPhysicalDeviceSurfacePresentModesKHR")?;

        let unorm = [vk::Format::B8G8R8A8_UNORM, vk::Format::R8G8B8A8_UNORM];
        let srgb = [
            vk::Format::B8G8R8A8_SRGB,
            vk::Format::R8G8B8A8_SRGB,
            vk::Format::B8G8R8A8_UNORM,
            vk::Format::R8G8B8A8_UNORM,
        ];
        let preferred: &[vk::Format] = if self.desc.srgb { &srgb } else { &unorm };
        let chosen = preferred
            .iter()
            .find_map(|f| formats.iter().find(|s| s.format == *f))
            .or_else(|| formats.first())
            .copied()
            .ok_or_else(|| Error::Presentation {
                reason: "the surface offers no image format".to_string(),
            })?;
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: self
                    .desc
                    .width
                    .clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: self
                    .desc
                    .height
                    .clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        };
        let wanted = if self.desc.vsync {
            vec![PresentMode::Fifo]
        } else {
            vec![
                PresentMode::Mailbox,
                PresentMode::Immediate,
                PresentMode::Fifo,
            ]
        };
        let mode = wanted
            .into_iter()
            .find(|m| modes.contains(&m.raw()))
            .unwrap_or(PresentMode::Fifo);
        let copies = vk::ImageUsageFlags::TRANSFER_SRC | vk::ImageUsageFlags::TRANSFER_DST;
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | (caps.supported_usage_flags & copies);
        let mut count = caps.min_image_count + 1;
        if caps.max_image_count > 0 {
            count = count.min(caps.max_image_count);
        }
        let alpha = [
            vk::CompositeAlphaFlagsKHR::OPAQUE,
            vk::CompositeAlphaFlagsKHR::INHERIT,
            vk::CompositeAlphaFlagsKHR::PRE_MULTIPLIED,
            vk::CompositeAlphaFlagsKHR::POST_MULTIPLIED,
        ]
        .into_iter()
        .find(|a| caps.supported_composite_alpha.contains(*a))
        .unwrap_or(vk::CompositeAlphaFlagsKHR::OPAQUE);

        // The old images and semaphores go first (nothing is in flight).
        self.images.clear();
        self.destroy_semaphores();
        let old = std::mem::replace(&mut self.raw, vk::SwapchainKHR::null());
        self.extent = vk::Extent2D::default();
        if extent.width == 0 || extent.height == 0 {
            // A minimized window: nothing to render to until it grows.
            self.destroy_raw(old);
            self.stale = false;
            return Ok(());
        }
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface)
            .min_image_count(count)
            .image_format(chosen.format)
            .image_color_space(chosen.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(usage)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(alpha)
            .present_mode(mode.raw())
            .clipped(true)
            .old_swapchain(old);
        let functions = self.functions();
        // SAFETY: the surface is live and supported by the queue; `old` (if
        // any) is retired by this call and idle.
        let created = unsafe { functions.create_swapchain(&info, None) };
        self.destroy_raw(old);
        self.raw = created.vk("vkCreateSwapchainKHR")?;
        // SAFETY: the swapchain was just created.
        let raws = unsafe { self.functions().get_swapchain_images(self.raw) }
            .vk("vkGetSwapchainImagesKHR")?;
        for (i, raw) in raws.into_iter().enumerate() {
            self.images.push(Arc::new(Image::from_swapchain(
                &self.shared,
                raw,
                chosen.format,
                extent,
                format!("swapchain image {i}"),
            )?));
            // SAFETY: plain semaphore creation.
            let semaphore = unsafe {
                self.shared
                    .device()
                    .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
            }
            .vk("vkCreateSemaphore")?;
            self.render_done.push(semaphore);
        }
        self.format = chosen.format;
        self.extent = extent;
        self.usage = usage;
        self.mode = mode;
        self.stale = false;
        self.generation += 1;
        log::info!(
            "swapchain: {}x{} {:?} {:?}, {} images",
            extent.width,
            extent.height,
            chosen.format,
            mode,
            self.images.len()
        );
        Ok(())
    }

    fn destroy_raw(&self, raw: vk::SwapchainKHR) {
        if raw != vk::SwapchainKHR::null() {
            // SAFETY: retired and idle; its image views were destroyed with
            // the `Image`s above.
            unsafe { self.functions().destroy_swapchain(raw, None) };
        }
    }

    fn destroy_semaphores(&mut self) {
        for s in self.render_done.drain(..) {
            // SAFETY: the device is idle, so no submission or present still
            // waits on or signals it.
            unsafe { self.shared.device().destroy_semaphore(s, None) };
        }
    }

    /// Acquires the next image, signalling `acquired`. `None`: out of date
    /// (marked stale, to be rebuilt).
    pub(crate) fn acquire_raw(
        &mut self,
        acquired: vk::Semaphore,
    ) -> Result<Option<SwapchainFrame>> {
        // SAFETY: the swapchain is live; `acquired` is unsignalled (its last
        // signal was waited for by a finished frame).
        let result = match self.shared.faults.check(crate::fault::FaultPoint::Acquire) {
            Some(fault) => Err(fault),
            None => unsafe {
                self.functions()
                    .acquire_next_image(self.raw, u64::MAX, acquired, vk::Fence::null())
            },
        };
        match result {
            Ok((index, suboptimal)) => {
                if suboptimal {
                    // Still usable: render this one, rebuild after it.
                    self.stale = true;
                }
                let i = index as usize;
                Ok(Some(SwapchainFrame {
                    presented: std::cell::Cell::new(false),
                    image: self.images[i].clone(),
                    index,
                    acquired,
                    render_done: self.render_done[i],
                    swapchain: self.raw,
                }))
            }
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                self.stale = true;
                Ok(None)
            }
            Err(vk::Result::ERROR_SURFACE_LOST_KHR) => Err(Error::SurfaceLost),
            Err(result) => Err(result).vk("vkAcquireNextImageKHR"),
        }
    }

    /// Queues `frame` for presentation after its rendering signalled.
    pub(crate) fn present_raw(&mut self, frame: &SwapchainFrame) -> Result<()> {
        let waits = [frame.render_done];
        let chains = [self.raw];
        let indices = [frame.index];
        let info = vk::PresentInfoKHR::default()
            .wait_semaphores(&waits)
            .swapchains(&chains)
            .image_indices(&indices);
        let fault = self.shared.faults.check(crate::fault::FaultPoint::Present);
        let result = {
            let queue = self.shared.queue.lock().unwrap_or_else(|p| p.into_inner());
            // SAFETY: the queue is locked; the image was acquired and the
            // submission that renders it signals `render_done`.
            let presented = unsafe { self.functions().queue_present(*queue, &info) };
            // An injected fault replaces the result of a real present, so
            // the semaphore is still waited for.
            match fault {
                Some(f) => presented.and(Err(f)),
                None => presented,
            }
        };
        match result {
            Ok(false) => Ok(()),
            Ok(true) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                self.stale = true;
                Ok(())
            }
            Err(vk::Result::ERROR_SURFACE_LOST_KHR) => Err(Error::SurfaceLost),
            Err(result) => Err(result).vk("vkQueuePresentKHR"),
        }
    }

    /// The raw handle, to check a frame belongs to this swapchain.
    pub(crate) fn raw(&self) -> vk::SwapchainKHR {
        self.raw
    }
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        // Presents and frames may still use the images and semaphores.
        let _ = self.shared.wait_idle();
        self.images.clear();
        self.destroy_semaphores();
        let raw = std::mem::replace(&mut self.raw, vk::SwapchainKHR::null());
        self.destroy_raw(raw);
    }
}
