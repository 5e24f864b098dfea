//! Images, their memory and their default view.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::vulkan::Allocation;

use super::block::MemoryBlock;
use super::format::aspect_of;
use crate::context::{Context, Shared};
use crate::error::{Error, Result, VkContext};

/// A subresource range as a comparable key: aspect, mips, layers.
type RangeKey = (u32, u32, u32, u32, u32);

/// How to create an [`Image`]: a 2D image (array) with its mip chain.
#[derive(Debug, Clone)]
pub struct ImageDesc<'a> {
    /// A name for the allocator's reports and for error messages.
    pub name: &'a str,
    /// Texel format.
    pub format: vk::Format,
    /// Width in texels; at least 1.
    pub width: u32,
    /// Height in texels; at least 1.
    pub height: u32,
    /// Mip levels; at least 1.
    pub mip_levels: u32,
    /// Array layers; at least 1.
    pub array_layers: u32,
    /// How the image is used.
    pub usage: vk::ImageUsageFlags,
    /// A cubemap: six layers, square, viewed as a cube.
    pub cube: bool,
    /// Samples a texel (`TYPE_1` but for a multisampled attachment).
    pub samples: vk::SampleCountFlags,
}

impl<'a> ImageDesc<'a> {
    /// A square cubemap of `size`×`size` faces, one level.
    pub fn new_cube(
        name: &'a str,
        format: vk::Format,
        size: u32,
        usage: vk::ImageUsageFlags,
    ) -> Self {
        ImageDesc {
            name,
            format,
            width: size,
            height: size,
            mip_levels: 1,
            array_layers: 6,
            usage,
            cube: true,
            samples: vk::SampleCountFlags::TYPE_1,
        }
    }

    /// A single-level, single-layer 2D image.
    pub fn new_2d(
        name: &'a str,
        format: vk::Format,
        width: u32,
        height: u32,
        usage: vk::ImageUsageFlags,
    ) -> Self {
        ImageDesc {
            name,
            format,
            width,
            height,
            mip_levels: 1,
            array_layers: 1,
            usage,
            cube: false,
            samples: vk::SampleCountFlags::TYPE_1,
        }
    }
}

/// A device-local image with a view of all its levels and layers (when its
/// usage allows views). Destroyed,
/// and its memory freed, when dropped.
pub struct Image {
    shared: Arc<Shared>,
    /// The frame serial when it was made (see `context::frames`).
    born: u64,
    raw: vk::Image,
    uid: u64,
    view: vk::ImageView,
    allocation: Option<Allocation>,
    format: vk::Format,
    width: u32,
    height: u32,
    mip_levels: u32,
    array_layers: u32,
    name: String,
    cube: bool,
    /// Views of subresource ranges, made on demand (render graph attachments).
    range_views: std::sync::Mutex<Vec<(RangeKey, vk::ImageView)>>,
    /// The block it is bound into, when aliased; kept alive with it.
    _block: Option<Arc<MemoryBlock>>,
    /// Owned by a swapchain: only the views are destroyed here.
    swapchain_owned: bool,
}

impl std::fmt::Debug for Image {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Image")
            .field("name", &self.name)
            .field("format", &self.format)
            .field("extent", &(self.width, self.height))
            .finish()
    }
}

impl Image {
    /// Creates an image, binds fresh device-local memory and makes its view.
    pub fn new(ctx: &Context, desc: &ImageDesc<'_>) -> Result<Self> {
        Self::create(ctx, desc, None)
    }

    /// Creates an image bound into `block` at `offset` (aliasing: other
    /// resources may share those bytes at other times).
    pub fn new_in_block(
        ctx: &Context,
        desc: &ImageDesc<'_>,
        block: &Arc<MemoryBlock>,
        offset: u64,
    ) -> Result<Self> {
        Self::create(ctx, desc, Some((block, offset)))
    }

    fn create(
        ctx: &Context,
        desc: &ImageDesc<'_>,
        block: Option<(&Arc<MemoryBlock>, u64)>,
    ) -> Result<Self> {
        let limits = &ctx.shared.info.limits;
        let max = limits.max_image_dimension2_d;
        if desc.width == 0 || desc.height == 0 || desc.width > max || desc.height > max {
            return Err(Error::InvalidInput {
                what: format!(
                    "image '{}' extent {}x{}",
                    desc.name, desc.width, desc.height
                ),
                why: format!("width and height must be between 1 and {max}"),
            });
        }
        let max_mips = 32 - desc.width.max(desc.height).leading_zeros();
        if desc.mip_levels == 0 || desc.mip_levels > max_mips {
            return Err(Error::InvalidInput {
                what: format!("image '{}' mip levels {}", desc.name, desc.mip_levels),
                why: format!(
                    "a {}x{} image has 1 to {max_mips} levels",
                    desc.width, desc.height
                ),
            });
        }
        if desc.array_layers == 0 || desc.array_layers > limits.max_image_array_layers {
            return Err(Error::InvalidInput {
                what: format!("image '{}' array layers {}", desc.name, desc.array_layers),
                why: format!("1 to {} layers", limits.max_image_array_layers),
            });
        }
        if desc.cube && (desc.array_layers != 6 || desc.width != desc.height) {
            return Err(Error::InvalidInput {
                what: format!("cubemap '{}'", desc.name),
                why: format!(
                    "a cubemap has 6 square layers, not {} of {}x{}",
                    desc.array_layers, desc.width, desc.height
                ),
            });
        }
        let shared = ctx.shared.clone();
        let device = shared.device();
        let info = vk::ImageCreateInfo::default()
            .flags(if desc.cube {
                vk::ImageCreateFlags::CUBE_COMPATIBLE
            } else {
                vk::ImageCreateFlags::empty()
            })
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D {
                width: desc.width,
                height: desc.height,
                depth: 1,
            })
            .mip_levels(desc.mip_levels)
            .array_layers(desc.array_layers)
            .samples(desc.samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid create info on a live device.
        let raw = unsafe { device.create_image(&info, None) }.vk("vkCreateImage")?;
        let mut image = Image {
            born: shared.born(),
            shared: shared.clone(),
            raw,
            uid: super::next_uid(),
            view: vk::ImageView::null(),
            allocation: None,
            format: desc.format,
            width: desc.width,
            height: desc.height,
            mip_levels: desc.mip_levels,
            array_layers: desc.array_layers,
            name: desc.name.to_string(),
            cube: desc.cube,
            range_views: Default::default(),
            _block: block.map(|(b, _)| b.clone()),
            swapchain_owned: false,
        };
        // SAFETY: `raw` is a live image of this device.
        let requirements = unsafe { device.get_image_memory_requirements(raw) };
        if let Some((block, offset)) = block {
            let (memory, at) =
                block.bind_point(offset, &requirements, &format!("image '{}'", desc.name))?;
            // SAFETY: `bind_point` checked size, alignment and memory type.
            unsafe { device.bind_image_memory(raw, memory, at) }.vk("vkBindImageMemory")?;
        } else {
            let allocation = shared.allocate(
                desc.name,
                requirements,
                gpu_allocator::MemoryLocation::GpuOnly,
                false,
            )?;
            // SAFETY: the allocation satisfies the image's requirements.
            let bound =
                unsafe { device.bind_image_memory(raw, allocation.memory(), allocation.offset()) };
            image.allocation = Some(allocation);
            bound.vk("vkBindImageMemory")?;
        }

        // Only these usages may be viewed; a transfer-only image gets no view.
        let viewable = vk::ImageUsageFlags::SAMPLED
            | vk::ImageUsageFlags::STORAGE
            | vk::ImageUsageFlags::COLOR_ATTACHMENT
            | vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
            | vk::ImageUsageFlags::INPUT_ATTACHMENT
            | vk::ImageUsageFlags::TRANSIENT_ATTACHMENT;
        if !desc.usage.intersects(viewable) {
            return Ok(image);
        }
        let view_type = if desc.cube {
            vk::ImageViewType::CUBE
        } else if desc.array_layers > 1 {
            vk::ImageViewType::TYPE_2D_ARRAY
        } else {
            vk::ImageViewType::TYPE_2D
        };
        let mut range = image.full_range();
        // A view of a depth/stencil image shows its depth aspect.
        if range.aspect_mask.contains(vk::ImageAspectFlags::DEPTH) {
            range.aspect_mask = vk::ImageAspectFlags::DEPTH;
        }
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(view_type)
            .format(desc.format)
            .subresource_range(range);
        // SAFETY: the image is bound to memory; the range lies within it.
        image.view =
            unsafe { device.create_image_view(&view_info, None) }.vk("vkCreateImageView")?;
        Ok(image)
    }

    /// Wraps an image of a swapchain (which owns it and its memory) with a
    /// 2D view of it.
    #[cfg_attr(not(feature = "window"), allow(dead_code))]
    pub(crate) fn from_swapchain(
        shared: &Arc<Shared>,
        raw: vk::Image,
        format: vk::Format,
        extent: vk::Extent2D,
        name: String,
    ) -> Result<Self> {
        let mut image = Image {
            born: shared.born(),
            shared: shared.clone(),
            raw,
            uid: super::next_uid(),
            view: vk::ImageView::null(),
            allocation: None,
            format,
            width: extent.width,
            height: extent.height,
            mip_levels: 1,
            array_layers: 1,
            name,
            cube: false,
            range_views: Default::default(),
            _block: None,
            swapchain_owned: true,
        };
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format)
            .subresource_range(image.full_range());
        // SAFETY: `raw` is a live swapchain image of this device.
        image.view = unsafe { shared.device().create_image_view(&view_info, None) }
            .vk("vkCreateImageView")?;
        Ok(image)
    }

    /// The Vulkan handle, for code inside the framework.
    /// This image's identity, never shared with another image.
    pub(crate) fn uid(&self) -> u64 {
        self.uid
    }

    pub(crate) fn raw(&self) -> vk::Image {
        self.raw
    }

    /// The view of all levels and layers, for code inside the framework;
    /// null for an image whose usage allows no view (transfer only).
    pub(crate) fn view(&self) -> vk::ImageView {
        self.view
    }

    /// A view of `range` (2D, or 2D array for several layers), made once and
    /// kept with the image.
    pub(crate) fn range_view(&self, range: vk::ImageSubresourceRange) -> Result<vk::ImageView> {
        let key = (
            range.aspect_mask.as_raw(),
            range.base_mip_level,
            range.level_count,
            range.base_array_layer,
            range.layer_count,
        );
        let mut views = self.range_views.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((_, v)) = views.iter().find(|(k, _)| *k == key) {
            return Ok(*v);
        }
        let mut view_range = range;
        if view_range.aspect_mask.contains(vk::ImageAspectFlags::DEPTH) {
            view_range.aspect_mask = vk::ImageAspectFlags::DEPTH;
        }
        let info = vk::ImageViewCreateInfo::default()
            .image(self.raw)
            .view_type(if range.layer_count > 1 {
                vk::ImageViewType::TYPE_2D_ARRAY
            } else {
                vk::ImageViewType::TYPE_2D
            })
            .format(self.format)
            .subresource_range(view_range);
        // SAFETY: the range lies within the image, which is bound to memory.
        let view = unsafe { self.shared.device().create_image_view(&info, None) }
            .vk("vkCreateImageView")?;
        views.push((key, view));
        Ok(view)
    }

    /// Whether it is a cubemap (its default view is a cube).
    pub fn is_cube(&self) -> bool {
        self.cube
    }

    /// Mip levels.
    pub fn mip_levels(&self) -> u32 {
        self.mip_levels
    }

    /// Array layers (6 for a cubemap).
    pub fn array_layers(&self) -> u32 {
        self.array_layers
    }

    /// Every mip level and layer of every aspect.
    pub fn full_range(&self) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange {
            aspect_mask: aspect_of(self.format),
            base_mip_level: 0,
            level_count: self.mip_levels,
            base_array_layer: 0,
            layer_count: self.array_layers,
        }
    }

    /// Texel format.
    pub fn format(&self) -> vk::Format {
        self.format
    }

    /// Width and height of level 0.
    pub fn extent_2d(&self) -> vk::Extent2D {
        vk::Extent2D {
            width: self.width,
            height: self.height,
        }
    }

    /// The name given at creation.
    pub fn name(&self) -> &str {
        &self.name
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        // Frames submitted since it was made may still use it.
        self.shared.wait_frames_since(self.born);
        // SAFETY: one-shot submissions are waited for before `submit`
        // returns, and the frames that could use it were waited for above.
        unsafe {
            let views = self
                .range_views
                .get_mut()
                .unwrap_or_else(|p| p.into_inner());
            for (_, v) in views.drain(..) {
                self.shared.device().destroy_image_view(v, None);
            }
            if self.view != vk::ImageView::null() {
                self.shared.device().destroy_image_view(self.view, None);
            }
            if !self.swapchain_owned {
                self.shared.device().destroy_image(self.raw, None);
            }
        }
        if let Some(allocation) = self.allocation.take() {
            if let Err(e) = self.shared.allocator().free(allocation) {
                log::error!("freeing image '{}': {e}", self.name);
            }
        }
    }
}
