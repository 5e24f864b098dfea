//! Mip chains made on the GPU: an upload that fills level 0 and blits each
//! level from the one above with linear filtering (what glTF viewers do
//! for a sampler whose minification filter asks for mipmaps).

use ash::vk;

use super::{Recorder, ResourceState};
use crate::context::Context;
use crate::error::{Error, Result};
use crate::memory::{texel_size, Buffer, BufferDesc, Image, ImageDesc, MemoryLocation};

/// The number of levels of a full mip chain of a `width`×`height` image.
pub fn mip_count(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

impl Context {
    /// A sampled image of `format` holding `texels` (level 0, tightly
    /// packed) and, when `mipmaps`, a full mip chain generated from it on
    /// the GPU (linear blits level by level), left in
    /// `SHADER_READ_ONLY_OPTIMAL`. A format the device cannot blit with
    /// linear filtering is refused with [`Error::InvalidInput`].
    pub fn upload_texture(
        &self,
        name: &str,
        format: vk::Format,
        (width, height): (u32, u32),
        texels: &[u8],
        mipmaps: bool,
    ) -> Result<Image> {
        self.upload_levels(
            name,
            format,
            (width, height),
            texels,
            vk::ImageUsageFlags::SAMPLED,
            mipmaps,
        )
    }

    /// The one upload of texels: an image of `format` with `usage` (plus
    /// the transfer usages it needs), level 0 copied from a staging buffer
    /// and, when `mipmaps`, the rest of a full chain blitted from it; left
    /// in `SHADER_READ_ONLY_OPTIMAL`.
    pub(super) fn upload_levels(
        &self,
        name: &str,
        format: vk::Format,
        (width, height): (u32, u32),
        texels: &[u8],
        usage: vk::ImageUsageFlags,
        mipmaps: bool,
    ) -> Result<Image> {
        let texel = texel_size(format).ok_or_else(|| Error::InvalidInput {
            what: format!("upload of image '{name}'"),
            why: format!("format {format:?} cannot be uploaded"),
        })?;
        let expected = width as u64 * height as u64 * texel as u64;
        if texels.len() as u64 != expected {
            return Err(Error::SizeMismatch {
                what: format!("texels of image '{name}' ({width}x{height} {format:?})"),
                given: texels.len() as u64,
                expected,
            });
        }
        let levels = if mipmaps { mip_count(width, height) } else { 1 };
        if levels > 1 {
            // SAFETY: a plain query of the context's physical device.
            let features = unsafe {
                self.shared
                    .instance
                    .instance
                    .get_physical_device_format_properties(self.shared.physical, format)
            }
            .optimal_tiling_features;
            let needed = vk::FormatFeatureFlags::BLIT_SRC
                | vk::FormatFeatureFlags::BLIT_DST
                | vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR;
            if !features.contains(needed) {
                return Err(Error::InvalidInput {
                    what: format!("mipmaps of image '{name}'"),
                    why: format!(
                        "this device cannot blit {format:?} with linear filtering; \
                         upload it without mipmaps"
                    ),
                });
            }
        }
        let mut desc = ImageDesc::new_2d(
            name,
            format,
            width,
            height,
            usage
                | vk::ImageUsageFlags::TRANSFER_DST
                | if levels > 1 {
                    vk::ImageUsageFlags::TRANSFER_SRC
                } else {
                    vk::ImageUsageFlags::empty()
                },
        );
        desc.mip_levels = levels;
        let image = Image::new(self, &desc)?;
        let staging_name = format!("{name} (staging)");
        let mut staging = Buffer::new(
            self,
            &BufferDesc {
                name: &staging_name,
                size: expected,
                usage: vk::BufferUsageFlags::TRANSFER_SRC,
                location: MemoryLocation::CpuToGpu,
            },
        )?;
        staging.write(0, texels)?;
        self.submit(|rec| {
            rec.transition(&image, ResourceState::UNDEFINED, TRANSFER_DST);
            let region = vk::BufferImageCopy {
                image_subresource: layers(0),
                image_extent: vk::Extent3D {
                    width,
                    height,
                    depth: 1,
                },
                ..Default::default()
            };
            // SAFETY: the image is in TRANSFER_DST_OPTIMAL; the buffer holds
            // exactly its level 0; both outlive the submission.
            unsafe {
                rec.device().cmd_copy_buffer_to_image(
                    rec.raw(),
                    staging.raw(),
                    image.raw(),
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &[region],
                )
            };
            rec.generate_mipmaps(&image, ResourceState::SHADER_READ);
            Ok(())
        })?;
        Ok(image)
    }
}

const TRANSFER_DST: ResourceState = ResourceState {
    layout: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
    stage: vk::PipelineStageFlags2::ALL_TRANSFER,
    access: vk::AccessFlags2::TRANSFER_WRITE,
};

fn layers(level: u32) -> vk::ImageSubresourceLayers {
    vk::ImageSubresourceLayers {
        aspect_mask: vk::ImageAspectFlags::COLOR,
        mip_level: level,
        base_array_layer: 0,
        layer_count: 1,
    }
}

impl Recorder<'_> {
    /// Fills levels 1.. of `image` (a color image whose every level is in
    /// `TRANSFER_DST_OPTIMAL` after a transfer write, level 0 holding the
    /// picture) by blitting each level from the one above with linear
    /// filtering, and leaves every level in `to`.
    pub fn generate_mipmaps(&mut self, image: &Image, to: ResourceState) {
        let levels = image.mip_levels();
        let src = ResourceState {
            layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            stage: vk::PipelineStageFlags2::ALL_TRANSFER,
            access: vk::AccessFlags2::TRANSFER_READ,
        };
        for level in 1..levels {
            self.level_barrier(image, level - 1, 1, TRANSFER_DST, src);
            // Level - 1 is now in TRANSFER_SRC_OPTIMAL, level still in
            // TRANSFER_DST_OPTIMAL.
            self.blit_from_above(image, level);
        }
        if levels > 1 {
            self.level_barrier(image, 0, levels - 1, src, to);
        }
        self.level_barrier(image, levels - 1, 1, TRANSFER_DST, to);
    }

    /// Scales level `level − 1` of `image` (in `TRANSFER_SRC_OPTIMAL`) onto
    /// level `level` (in `TRANSFER_DST_OPTIMAL`) with linear filtering: one
    /// step of a mip chain, what a graph transfer pass that declares the
    /// first level `TransferSrc` and the second `TransferDst` may record
    /// (the graph then places the barriers between the steps).
    pub fn blit_mip_level(&mut self, image: &Image, level: u32) -> crate::Result<()> {
        if level == 0 || level >= image.mip_levels() {
            return Err(crate::Error::InvalidInput {
                what: format!("a blit into level {level} of '{}'", image.name()),
                why: format!(
                    "it has levels 0 to {}; level 1 or more is blitted from the one above",
                    image.mip_levels().saturating_sub(1)
                ),
            });
        }
        // The caller's pass declared level - 1 as a transfer source and
        // level as a transfer destination, so the graph put them in those
        // layouts.
        self.blit_from_above(image, level);
        Ok(())
    }

    /// Blits level `level − 1` of `image` onto level `level` (1 or more,
    /// within the image), linearly; the levels must be in
    /// `TRANSFER_SRC_OPTIMAL` and `TRANSFER_DST_OPTIMAL`.
    fn blit_from_above(&mut self, image: &Image, level: u32) {
        let extent = image.extent_2d();
        let size = |level: u32| vk::Offset3D {
            x: (extent.width >> level).max(1) as i32,
            y: (extent.height >> level).max(1) as i32,
            z: 1,
        };
        let blit = vk::ImageBlit {
            src_subresource: layers(level - 1),
            src_offsets: [vk::Offset3D::default(), size(level - 1)],
            dst_subresource: layers(level),
            dst_offsets: [vk::Offset3D::default(), size(level)],
        };
        // SAFETY: both callers put level - 1 in TRANSFER_SRC_OPTIMAL and
        // level in TRANSFER_DST_OPTIMAL and keep level within the image;
        // the regions lie within those levels; the image outlives the
        // recording.
        unsafe {
            self.device().cmd_blit_image(
                self.raw(),
                image.raw(),
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                image.raw(),
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[blit],
                vk::Filter::LINEAR,
            )
        };
    }

    /// One barrier over levels `base..base + count` of a color image.
    fn level_barrier(
        &mut self,
        image: &Image,
        base: u32,
        count: u32,
        from: ResourceState,
        to: ResourceState,
    ) {
        let range = vk::ImageSubresourceRange {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            base_mip_level: base,
            level_count: count,
            base_array_layer: 0,
            layer_count: 1,
        };
        self.transition_range(image, range, from, to);
    }
}
