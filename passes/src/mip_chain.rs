//! A graph image's mip chain: levels 1.. filled from level 0, each by a
//! linear blit of the level above, one transfer pass a level so that the
//! graph places the barriers between them.
//!
//! ```no_run
//! use lanterna::graph::{ImageInfo, RenderGraph};
//! use lanterna::vk;
//!
//! let mut g = RenderGraph::new();
//! let info = ImageInfo::new_2d(vk::Format::R16G16B16A16_SFLOAT, 640, 400).mips(10);
//! let picture = g.image("picture", info);
//! // ... a pass writes level 0 of `picture` ...
//! lanterna_passes::mip_chain::declare(&mut g, picture);
//! // ... later passes sample every level ...
//! ```

use lanterna::graph::{Access, ImageHandle, ImageRange, RenderGraph};

/// Levels a full chain of a `width` × `height` image has (down to 1 × 1).
pub fn full_levels(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

/// Declares the passes that fill levels 1.. of `image` (a colour image the
/// device blits linearly) from level 0; nothing for a single level.
pub fn declare(g: &mut RenderGraph<'_>, image: ImageHandle) {
    let Some(info) = g.image_info(image) else {
        return;
    };
    for level in 1..info.mip_levels {
        g.add_transfer_pass(&format!("mip level {level}"))
            .access(
                image,
                Access::TransferSrc,
                Some(ImageRange::mip(level - 1, &info)),
            )
            .access(
                image,
                Access::TransferDst,
                Some(ImageRange::mip(level, &info)),
            )
            .record(move |cx| {
                let target = cx.image(image)?;
                cx.commands()?.blit_mip_level(target, level)
            });
    }
}
