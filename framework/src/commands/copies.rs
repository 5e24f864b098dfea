//! Copies, fills and blits a [`Recorder`] records: buffer to buffer (whole
//! or by regions), image to image (scaled) and image to buffer.

use ash::vk;

use super::Recorder;
use crate::error::{Error, Result};
use crate::memory::{Buffer, Image};

impl Recorder<'_> {
    /// Fills all of `buffer` with the 32-bit word `value` (a transfer
    /// pass's `copy_dst`: zeroing counters, say).
    pub fn fill_buffer(&mut self, buffer: &Buffer, value: u32) {
        // SAFETY: the buffer is borrowed for the recording; WHOLE_SIZE
        // rounds down to a multiple of 4 as vkCmdFillBuffer allows.
        unsafe {
            self.device()
                .cmd_fill_buffer(self.cmd, buffer.raw(), 0, vk::WHOLE_SIZE, value)
        };
    }

    /// Copies all of `src` into `dst` (same size), both in transfer layouts.
    pub fn copy_buffer(&mut self, src: &Buffer, dst: &Buffer) -> Result<()> {
        if src.size() > dst.size() {
            return Err(Error::SizeMismatch {
                what: format!("copy of buffer '{}' into '{}'", src.name(), dst.name()),
                given: src.size(),
                expected: dst.size(),
            });
        }
        let region = vk::BufferCopy {
            src_offset: 0,
            dst_offset: 0,
            size: src.size(),
        };
        // SAFETY: both buffers are borrowed for the recording; sizes checked.
        unsafe {
            self.device()
                .cmd_copy_buffer(self.cmd, src.raw(), dst.raw(), &[region])
        };
        Ok(())
    }

    /// Copies each `(src_offset, dst_offset, size)` region of `src` into
    /// `dst` in one `vkCmdCopyBuffer`. A region past either buffer's end,
    /// or destinations that overlap, are errors.
    pub fn copy_regions(
        &mut self,
        src: &Buffer,
        dst: &Buffer,
        regions: &[(u64, u64, u64)],
    ) -> Result<()> {
        let mut at: Vec<(u64, u64)> = Vec::with_capacity(regions.len());
        for &(from, to, size) in regions {
            for (b, o) in [(src, from), (dst, to)] {
                if o.checked_add(size).is_none_or(|end| end > b.size()) {
                    return Err(Error::SizeMismatch {
                        what: format!(
                            "copy of {size} bytes at offset {o} of buffer '{}'",
                            b.name()
                        ),
                        given: b.size(),
                        expected: o.saturating_add(size),
                    });
                }
            }
            at.push((to, to + size));
        }
        at.sort_unstable();
        if let Some(w) = at.windows(2).find(|w| w[0].1 > w[1].0) {
            return Err(Error::InvalidInput {
                what: format!("copy into buffer '{}'", dst.name()),
                why: format!(
                    "regions {}..{} and {}..{} overlap: each destination byte is written once",
                    w[0].0, w[0].1, w[1].0, w[1].1
                ),
            });
        }
        let copies: Vec<vk::BufferCopy> = regions
            .iter()
            .filter(|r| r.2 > 0)
            .map(|&(src_offset, dst_offset, size)| vk::BufferCopy {
                src_offset,
                dst_offset,
                size,
            })
            .collect();
        if copies.is_empty() {
            return Ok(());
        }
        // SAFETY: both buffers are borrowed for the recording; every region
        // was checked against both sizes, and the destinations are disjoint.
        unsafe {
            self.device()
                .cmd_copy_buffer(self.cmd, src.raw(), dst.raw(), &copies)
        };
        Ok(())
    }

    /// Copies `size` bytes of `src` at `src_offset` into `dst` at
    /// `dst_offset` (`(src_offset, dst_offset, size)`); a range past either
    /// buffer's end is an error.
    pub fn copy_region(
        &mut self,
        src: &Buffer,
        dst: &Buffer,
        (from, to, size): (u64, u64, u64),
    ) -> Result<()> {
        for (b, at) in [(src, from), (dst, to)] {
            if at.checked_add(size).is_none_or(|end| end > b.size()) {
                return Err(Error::SizeMismatch {
                    what: format!(
                        "copy of {size} bytes at offset {at} of buffer '{}'",
                        b.name()
                    ),
                    given: b.size(),
                    expected: at.saturating_add(size),
                });
            }
        }
        if size == 0 {
            return Ok(());
        }
        let region = vk::BufferCopy {
            src_offset: from,
            dst_offset: to,
            size,
        };
        // SAFETY: both buffers are borrowed for the recording; the ranges
        // were checked against their sizes.
        unsafe {
            self.device()
                .cmd_copy_buffer(self.cmd, src.raw(), dst.raw(), &[region])
        };
        Ok(())
    }

    /// Scales level 0 of `src` (in `TRANSFER_SRC_OPTIMAL`) onto all of
    /// level 0 of `dst` (in `TRANSFER_DST_OPTIMAL`) with linear filtering,
    /// converting between color formats: what a graph transfer pass that
    /// declares `copy_src(src)` and `copy_dst(dst)` may record.
    pub fn blit_image(&mut self, src: &Image, dst: &Image) -> Result<()> {
        let color = vk::ImageAspectFlags::COLOR;
        if src.full_range().aspect_mask != color || dst.full_range().aspect_mask != color {
            return Err(Error::InvalidInput {
                what: format!("blit from '{}' to '{}'", src.name(), dst.name()),
                why: "both images must be color images".to_string(),
            });
        }
        let corner = |e: vk::Extent2D| vk::Offset3D {
            x: e.width as i32,
            y: e.height as i32,
            z: 1,
        };
        let layers = vk::ImageSubresourceLayers {
            aspect_mask: color,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        };
        let region = vk::ImageBlit {
            src_subresource: layers,
            src_offsets: [vk::Offset3D::default(), corner(src.extent_2d())],
            dst_subresource: layers,
            dst_offsets: [vk::Offset3D::default(), corner(dst.extent_2d())],
        };
        // SAFETY: both are color images in the layouts named, alive for the
        // submission; the regions lie within level 0 of each.
        unsafe {
            self.device().cmd_blit_image(
                self.cmd,
                src.raw(),
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                dst.raw(),
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[region],
                vk::Filter::LINEAR,
            )
        };
        Ok(())
    }

    /// Copies level 0, layer 0 of `image` (in `TRANSFER_SRC_OPTIMAL`, as a
    /// graph pass that declares `copy_src(image)` leaves it) into `buffer`,
    /// tightly packed: a screenshot or a readback. The buffer must hold it.
    pub fn copy_image_into(&mut self, image: &Image, buffer: &Buffer) -> Result<()> {
        let extent = image.extent_2d();
        let texel =
            crate::memory::texel_size(image.format()).ok_or_else(|| Error::InvalidInput {
                what: format!("copy of image '{}'", image.name()),
                why: format!("{:?} has no fixed texel size", image.format()),
            })? as u64;
        let need = extent.width as u64 * extent.height as u64 * texel;
        if buffer.size() < need {
            return Err(Error::SizeMismatch {
                what: format!(
                    "copy of image '{}' into buffer '{}'",
                    image.name(),
                    buffer.name()
                ),
                given: buffer.size(),
                expected: need,
            });
        }
        self.copy_image_to_buffer(image, buffer);
        Ok(())
    }

    /// Copies level 0, layer 0 of `image` (in `TRANSFER_SRC_OPTIMAL`) into
    /// `buffer`, tightly packed.
    pub(crate) fn copy_image_to_buffer(&mut self, image: &Image, buffer: &Buffer) {
        let extent = image.extent_2d();
        let region = vk::BufferImageCopy {
            image_subresource: vk::ImageSubresourceLayers {
                aspect_mask: image.full_range().aspect_mask,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            },
            image_extent: vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            },
            ..Default::default()
        };
        // SAFETY: the image is in TRANSFER_SRC_OPTIMAL and the buffer holds a
        // level-0 layer; both outlive the submission.
        unsafe {
            self.device().cmd_copy_image_to_buffer(
                self.cmd,
                image.raw(),
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                buffer.raw(),
                &[region],
            )
        };
    }
}
