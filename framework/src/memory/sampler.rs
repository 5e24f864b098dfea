//! Samplers.

use std::sync::Arc;

use ash::vk;

use crate::context::{Context, Shared};
use crate::error::{Result, VkContext};

/// How a sampler filters and addresses: glTF's sampler (separate
/// magnification, minification and mip filters; wrap in u and v) maps onto
/// it one to one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SamplerDesc {
    /// Magnification filter.
    pub mag_filter: vk::Filter,
    /// Minification filter.
    pub min_filter: vk::Filter,
    /// Between mip levels; `None`: level 0 only (no mipmapping).
    pub mipmap: Option<vk::SamplerMipmapMode>,
    /// Addressing in u.
    pub address_u: vk::SamplerAddressMode,
    /// Addressing in v (and w).
    pub address_v: vk::SamplerAddressMode,
    /// The most anisotropic samples (1: off). Clamped to the device's
    /// `maxSamplerAnisotropy`, and off where the device has no
    /// `samplerAnisotropy`.
    pub max_anisotropy: u8,
}

impl SamplerDesc {
    /// One filter (for magnification, minification and between mips, which
    /// are used if the image has them) and one addressing mode.
    pub const fn new(filter: vk::Filter, address: vk::SamplerAddressMode) -> Self {
        let mipmap = if filter.as_raw() == vk::Filter::NEAREST.as_raw() {
            vk::SamplerMipmapMode::NEAREST
        } else {
            vk::SamplerMipmapMode::LINEAR
        };
        SamplerDesc {
            mag_filter: filter,
            min_filter: filter,
            mipmap: Some(mipmap),
            address_u: address,
            address_v: address,
            max_anisotropy: 1,
        }
    }

    /// This sampler filtering with up to `samples` anisotropic samples
    /// where the device can (16 is what viewers use).
    pub const fn anisotropic(mut self, samples: u8) -> Self {
        self.max_anisotropy = samples;
        self
    }

    /// Linear filtering, clamped to the edge.
    pub const LINEAR_CLAMP: SamplerDesc =
        SamplerDesc::new(vk::Filter::LINEAR, vk::SamplerAddressMode::CLAMP_TO_EDGE);
    /// Nearest filtering, clamped to the edge.
    pub const NEAREST_CLAMP: SamplerDesc =
        SamplerDesc::new(vk::Filter::NEAREST, vk::SamplerAddressMode::CLAMP_TO_EDGE);
    /// Linear filtering, repeating.
    pub const LINEAR_REPEAT: SamplerDesc =
        SamplerDesc::new(vk::Filter::LINEAR, vk::SamplerAddressMode::REPEAT);
}

/// A `VkSampler`, destroyed when dropped.
pub struct Sampler {
    shared: Arc<Shared>,
    /// The frame serial when it was made (see `context::frames`).
    born: u64,
    raw: vk::Sampler,
    uid: u64,
}

impl std::fmt::Debug for Sampler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sampler").finish_non_exhaustive()
    }
}

impl Sampler {
    /// Creates a sampler (over every mip level when `desc.mipmap` is set).
    pub fn new(ctx: &Context, desc: SamplerDesc) -> Result<Self> {
        let info = &ctx.shared.info;
        let anisotropy = if info.features.contains(crate::Feature::SamplerAnisotropy) {
            (desc.max_anisotropy.max(1) as f32).min(info.limits.max_sampler_anisotropy.max(1.0))
        } else {
            1.0
        };
        // Without mipmapping, max_lod 0.25 keeps level 0 (the Vulkan
        // spec's recommended way to turn mip selection off).
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(desc.mag_filter)
            .min_filter(desc.min_filter)
            .mipmap_mode(desc.mipmap.unwrap_or(vk::SamplerMipmapMode::NEAREST))
            .address_mode_u(desc.address_u)
            .address_mode_v(desc.address_v)
            .address_mode_w(desc.address_v)
            .anisotropy_enable(anisotropy > 1.0)
            .max_anisotropy(anisotropy)
            .max_lod(if desc.mipmap.is_some() {
                vk::LOD_CLAMP_NONE
            } else {
                0.25
            });
        let shared = ctx.shared.clone();
        // SAFETY: valid create info on a live device.
        let raw = unsafe { shared.device().create_sampler(&info, None) }.vk("vkCreateSampler")?;
        Ok(Sampler {
            born: shared.born(),
            shared,
            raw,
            uid: super::next_uid(),
        })
    }

    /// This sampler's identity, never shared with another sampler.
    pub(crate) fn uid(&self) -> u64 {
        self.uid
    }

    pub(crate) fn raw(&self) -> vk::Sampler {
        self.raw
    }
}

impl Drop for Sampler {
    fn drop(&mut self) {
        // Frames submitted since it was made may still use it.
        self.shared.wait_frames_since(self.born);
        // SAFETY: one-shot submissions complete before `submit` returns, and
        // the frames that could use it were waited for above.
        unsafe { self.shared.device().destroy_sampler(self.raw, None) };
    }
}
