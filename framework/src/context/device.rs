//! Choosing a physical device and creating the logical device.

use ash::vk;

use super::features::{self, Feature, FeatureChain, Features};
use super::instance::version_string;
use crate::error::{Error, Result, VkContext};

/// What Lanterna learned about the device it chose.
#[derive(Debug, Clone)]
pub struct DeviceInfo {
    /// The driver's device name, e.g. `llvmpipe (LLVM 15.0.6, 256 bits)`.
    pub name: String,
    /// Discrete, integrated, virtual or CPU.
    pub device_type: vk::PhysicalDeviceType,
    /// The Vulkan version the device supports.
    pub api_version: u32,
    /// The driver's name, e.g. `llvmpipe` (VkPhysicalDeviceDriverProperties).
    pub driver_name: String,
    /// The driver's own version text, e.g. `Mesa 25.0.7-2~bpo12+1 (LLVM 15.0.6)`.
    pub driver_info: String,
    /// The device's limits.
    pub limits: vk::PhysicalDeviceLimits,
    /// PCI vendor id.
    pub vendor_id: u32,
    /// Device id.
    pub device_id: u32,
    /// The UUID pipeline cache data must carry to be reused.
    pub pipeline_cache_uuid: [u8; 16],
    /// Valid bits of the queue's timestamps; 0: the queue has none (no
    /// per-pass GPU times).
    pub timestamp_bits: u32,
    /// The optional features the context enabled: what the device offers
    /// and everything each builds on, less what
    /// `ContextDesc::act_as_if_absent` took out (see
    /// [`Context::features`](crate::Context::features)).
    pub features: Features,
    /// A queue family with compute and no graphics, whose first queue the
    /// context opens for render graphs' async lane; `None`: the device has
    /// none (the async lane is then a second submission to the main queue).
    pub compute_family: Option<u32>,
}

/// A physical device that fits, with its graphics+compute queue family.
pub(crate) struct Candidate {
    pub physical: vk::PhysicalDevice,
    pub queue_family: u32,
    /// Vulkan 1.3's maintenance4 (relaxed stage interface matching), enabled
    /// when offered.
    pub maintenance4: bool,
    /// VK_KHR_swapchain is enabled (a presenting context).
    pub swapchain: bool,
    pub info: DeviceInfo,
}

fn type_rank(t: vk::PhysicalDeviceType) -> u32 {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 3,
        _ => 4,
    }
}

/// What a context asks of its device besides Vulkan 1.3.
pub(crate) struct Wanted<'a> {
    /// Only devices whose name contains this (case-insensitive).
    pub name_filter: Option<&'a str>,
    /// Only devices that offer VK_KHR_swapchain.
    pub presenting: bool,
    /// Only devices that offer these features.
    pub required: Features,
    /// Features treated as not offered (testing the fallbacks).
    pub absent: Features,
}

/// Picks the best device: discrete, then integrated, virtual, CPU, among
/// those that fit `wanted`. When devices fit but for a required feature,
/// [`Error::MissingFeatures`] names what the best of them lacks.
pub(crate) fn pick(instance: &ash::Instance, wanted: &Wanted<'_>) -> Result<Candidate> {
    let name_filter = wanted.name_filter;
    // Lanterna's frames need timeline semaphores on every device.
    let required = wanted.required.with(Feature::TimelineSemaphore);
    // SAFETY: the instance is live.
    let physicals = match unsafe { instance.enumerate_physical_devices() } {
        Ok(p) => p,
        Err(vk::Result::ERROR_INITIALIZATION_FAILED) => Vec::new(),
        Err(result) => {
            return Err(Error::Vulkan {
                call: "vkEnumeratePhysicalDevices",
                result,
            })
        }
    };
    if physicals.is_empty() {
        return Err(Error::NoDevice {
            details: "the Vulkan loader reports no physical device".to_string(),
        });
    }

    let mut rejected = Vec::new();
    let mut fits = Vec::new();
    for physical in physicals {
        match check(instance, physical, wanted.presenting, wanted.absent) {
            Ok(c) => {
                let wanted = name_filter
                    .is_none_or(|f| c.info.name.to_lowercase().contains(&f.to_lowercase()));
                if wanted {
                    fits.push(c);
                } else {
                    rejected.push(format!(
                        "'{}' (name does not contain LANTERNA_DEVICE='{}')",
                        c.info.name,
                        name_filter.unwrap_or_default()
                    ));
                }
            }
            Err(why) => rejected.push(why),
        }
    }
    fits.sort_by_key(|c| type_rank(c.info.device_type));
    if let Some(best) = fits.first() {
        if !fits.iter().any(|c| c.info.features.contains_all(required)) {
            return Err(Error::MissingFeatures {
                device: best.info.name.clone(),
                missing: required.difference(best.info.features),
            });
        }
    }
    fits.into_iter()
        .find(|c| c.info.features.contains_all(required))
        .ok_or_else(|| Error::NoDevice {
            details: format!("passed over {}", rejected.join("; ")),
        })
}

/// Whether a device has Vulkan 1.3, dynamic rendering, synchronization2
/// and a graphics+compute queue; `Err` says which is
/// missing. The candidate's features are what it offers less `absent`.
fn check(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
    presenting: bool,
    absent: Features,
) -> Result<Candidate, String> {
    // SAFETY: `physical` was enumerated from this instance.
    let props = unsafe { instance.get_physical_device_properties(physical) };
    let name = props
        .device_name_as_c_str()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|_| "<unnamed>".to_string());
    if props.api_version < vk::API_VERSION_1_3 {
        return Err(format!(
            "'{name}' (Vulkan {}, needs 1.3)",
            version_string(props.api_version)
        ));
    }
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut p2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
    // SAFETY: as above; a Vulkan 1.2 core struct on a 1.3 device.
    unsafe { instance.get_physical_device_properties2(physical, &mut p2) };
    let text = |s: Result<&std::ffi::CStr, _>| {
        s.map(|n: &std::ffi::CStr| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    let (driver_name, driver_info) = (
        text(driver.driver_name_as_c_str()),
        text(driver.driver_info_as_c_str()),
    );
    let mut f13 = vk::PhysicalDeviceVulkan13Features::default();
    let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut f13);
    // SAFETY: as above; `f2` chains a valid 1.3 feature struct.
    unsafe { instance.get_physical_device_features2(physical, &mut f2) };
    let maintenance4 = f13.maintenance4 == vk::TRUE;
    // SAFETY: as above.
    let extensions =
        unsafe { instance.enumerate_device_extension_properties(physical) }.unwrap_or_default();
    let features = features::query(instance, physical, &extensions)
        .difference(absent)
        .usable();
    let has_swapchain = features::has_extension(&extensions, ash::khr::swapchain::NAME);
    if presenting && !has_swapchain {
        return Err(format!("'{name}' (no VK_KHR_swapchain, cannot present)"));
    }
    if f13.dynamic_rendering == vk::FALSE || f13.synchronization2 == vk::FALSE {
        return Err(format!(
            "'{name}' (no dynamicRendering or synchronization2)"
        ));
    }
    // SAFETY: as above.
    let families = unsafe { instance.get_physical_device_queue_family_properties(physical) };
    let wanted = vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE;
    let queue_family = families
        .iter()
        .position(|f| f.queue_flags.contains(wanted) && f.queue_count > 0)
        .ok_or_else(|| format!("'{name}' (no graphics+compute queue)"))?;
    let compute_family = dedicated_compute_family(&families);
    Ok(Candidate {
        physical,
        queue_family: queue_family as u32,
        maintenance4,
        swapchain: presenting,
        info: DeviceInfo {
            name,
            device_type: props.device_type,
            api_version: props.api_version,
            driver_name,
            driver_info,
            limits: props.limits,
            vendor_id: props.vendor_id,
            device_id: props.device_id,
            pipeline_cache_uuid: props.pipeline_cache_uuid,
            timestamp_bits: families[queue_family].timestamp_valid_bits,
            features,
            compute_family,
        },
    })
}

/// The first queue family with compute and without graphics (a dedicated
/// compute family, for render graphs' async lane), if the device has one.
pub(crate) fn dedicated_compute_family(families: &[vk::QueueFamilyProperties]) -> Option<u32> {
    families
        .iter()
        .position(|f| {
            f.queue_flags.contains(vk::QueueFlags::COMPUTE)
                && !f.queue_flags.contains(vk::QueueFlags::GRAPHICS)
                && f.queue_count > 0
        })
        .map(|i| i as u32)
}

/// Owns the logical device; destroys it when dropped.
pub(crate) struct DeviceOwner {
    pub device: ash::Device,
}

impl DeviceOwner {
    pub fn new(instance: &ash::Instance, candidate: &Candidate) -> Result<Self> {
        let priorities = [1.0f32];
        let mut queues = vec![vk::DeviceQueueCreateInfo::default()
            .queue_family_index(candidate.queue_family)
            .queue_priorities(&priorities)];
        if let Some(family) = candidate.info.compute_family {
            queues.push(
                vk::DeviceQueueCreateInfo::default()
                    .queue_family_index(family)
                    .queue_priorities(&priorities),
            );
        }
        let enabled = candidate.info.features;
        let (mut chain, core) = FeatureChain::enable(enabled, candidate.maintenance4);
        let mut f2 = chain.link(|f| enabled.contains(f));
        f2.features = core;
        let mut extensions: Vec<*const std::ffi::c_char> = enabled
            .iter()
            .flat_map(|f| f.extensions())
            .map(|n| n.as_ptr())
            .collect();
        if candidate.swapchain {
            extensions.push(ash::khr::swapchain::NAME.as_ptr());
        }
        let info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_extension_names(&extensions)
            .push_next(&mut f2);
        let guard = super::instance::lifecycle();
        // SAFETY: `candidate` was checked to support these features and queue.
        let device = unsafe { instance.create_device(candidate.physical, &info, None) }
            .vk("vkCreateDevice")?;
        drop(guard);
        Ok(DeviceOwner { device })
    }
}

impl Drop for DeviceOwner {
    fn drop(&mut self) {
        let _guard = super::instance::lifecycle();
        // SAFETY: every object created from this device was destroyed by the
        // owners dropped before this one, and the device is idle.
        unsafe { self.device.destroy_device(None) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn family(flags: vk::QueueFlags, count: u32) -> vk::QueueFamilyProperties {
        vk::QueueFamilyProperties {
            queue_flags: flags,
            queue_count: count,
            ..Default::default()
        }
    }

    #[test]
    fn the_async_lane_takes_a_compute_family_without_graphics() {
        use vk::QueueFlags as Q;
        // A discrete GPU's usual layout: graphics+compute, compute only,
        // transfer only.
        let gpu = [
            family(Q::GRAPHICS | Q::COMPUTE | Q::TRANSFER, 16),
            family(Q::COMPUTE | Q::TRANSFER, 8),
            family(Q::TRANSFER, 2),
        ];
        assert_eq!(dedicated_compute_family(&gpu), Some(1));
        // lavapipe: one family of everything.
        let one = [family(Q::GRAPHICS | Q::COMPUTE | Q::TRANSFER, 1)];
        assert_eq!(dedicated_compute_family(&one), None);
        // A compute family with no queues does not count.
        let empty = [family(Q::GRAPHICS | Q::COMPUTE, 1), family(Q::COMPUTE, 0)];
        assert_eq!(dedicated_compute_family(&empty), None);
    }
}
