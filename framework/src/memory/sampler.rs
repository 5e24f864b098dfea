//! Samplers.

use std::sync::Arc;

use ash::vk;

use crate::context::{Context, Shared};
use crate::error::{Result, VkContext};

/// How a sampler filters and addresses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SamplerDesc {
    /// Magnification and minification filter.
    pub filter: vk::Filter,
    /// Addressing in u, v and w.
    pub address_mode: vk::SamplerAddressMode,
}

impl SamplerDesc {
    /// Linear filtering, clamped to the edge.
    pub const LINEAR_CLAMP: SamplerDesc = SamplerDesc {
        filter: vk::Filter::LINEAR,
        address_mode: vk::SamplerAddressMode::CLAMP_TO_EDGE,
    };
    /// Nearest filtering, clamped to the edge.
    pub const NEAREST_CLAMP: SamplerDesc = SamplerDesc {
        filter: vk::Filter::NEAREST,
        address_mode: vk::SamplerAddressMode::CLAMP_TO_EDGE,
    };
    /// Linear filtering, repeating.
    pub const LINEAR_REPEAT: SamplerDesc = SamplerDesc {
        filter: vk::Filter::LINEAR,
        address_mode: vk::SamplerAddressMode::REPEAT,
    };
}

/// A `VkSampler`, destroyed when dropped.
pub struct Sampler {
    shared: Arc<Shared>,
    raw: vk::Sampler,
}

impl std::fmt::Debug for Sampler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sampler").finish_non_exhaustive()
    }
}

impl Sampler {
    /// Creates a sampler over every mip level.
    pub fn new(ctx: &Context, desc: SamplerDesc) -> Result<Self> {
        let mipmap = if desc.filter == vk::Filter::NEAREST {
            vk::SamplerMipmapMode::NEAREST
        } else {
            vk::SamplerMipmapMode::LINEAR
        };
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(desc.filter)
            .min_filter(desc.filter)
            .mipmap_mode(mipmap)
            .address_mode_u(desc.address_mode)
            .address_mode_v(desc.address_mode)
            .address_mode_w(desc.address_mode)
            .max_lod(vk::LOD_CLAMP_NONE);
        let shared = ctx.shared.clone();
        // SAFETY: valid create info on a live device.
        let raw = unsafe { shared.device().create_sampler(&info, None) }.vk("vkCreateSampler")?;
        Ok(Sampler { shared, raw })
    }

    pub(crate) fn raw(&self) -> vk::Sampler {
        self.raw
    }
}

impl Drop for Sampler {
    fn drop(&mut self) {
        // SAFETY: submissions complete before `submit` returns.
        unsafe { self.shared.device().destroy_sampler(self.raw, None) };
    }
}
