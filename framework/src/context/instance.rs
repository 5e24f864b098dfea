//! Loading Vulkan and creating the instance, its layers and its messenger.

use std::ffi::{c_char, c_void, CStr};
use std::sync::Arc;

use ash::vk;

use super::debug::{self, Validation, ValidationLog};
use crate::error::{Error, Result, VkContext};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Held while instances and devices are created and destroyed. Some layer
/// and loader versions keep process-global tables that these calls modify,
/// and contexts may be created on several threads at once (tests do):
/// serialising the four calls costs nothing measurable and removes the race.
pub(crate) static LIFECYCLE: std::sync::Mutex<()> = std::sync::Mutex::new(());

pub(crate) fn lifecycle() -> std::sync::MutexGuard<'static, ()> {
    LIFECYCLE.lock().unwrap_or_else(|p| p.into_inner())
}

/// Owns the loader, the instance and the debug messenger; destroys the
/// messenger, then the instance, when dropped.
pub(crate) struct InstanceOwner {
    /// The loader library, loaded as long as the instance lives.
    #[cfg_attr(not(feature = "window"), allow(dead_code))]
    pub entry: ash::Entry,
    pub instance: ash::Instance,
    /// Present when VK_EXT_debug_utils is enabled (labels, object names).
    pub debug_utils: Option<ash::ext::debug_utils::Instance>,
    /// VK_KHR_surface's functions, when the instance can present.
    #[cfg_attr(not(feature = "window"), allow(dead_code))]
    pub surface: Option<ash::khr::surface::Instance>,
    messenger: vk::DebugUtilsMessengerEXT,
    /// Kept alive here: the messenger's user data points into it.
    pub log: Arc<ValidationLog>,
    pub validation: Validation,
}

impl InstanceOwner {
    pub fn new(
        library: Option<&str>,
        validation: Validation,
        surface_extensions: &[&'static CStr],
        log: Arc<ValidationLog>,
    ) -> Result<Self> {
        let entry = load_entry(library)?;

        // SAFETY: the entry was loaded successfully; the call has no inputs.
        let version = unsafe { entry.try_enumerate_instance_version() }
            .vk("vkEnumerateInstanceVersion")?
            .unwrap_or(vk::API_VERSION_1_0);
        if version < vk::API_VERSION_1_3 {
            return Err(Error::InstanceVersionTooOld {
                found: version_string(version),
            });
        }

        // SAFETY: plain enumeration on a loaded entry.
        let available_ext = unsafe { entry.enumerate_instance_extension_properties(None) }
            .vk("vkEnumerateInstanceExtensionProperties")?;
        let has_ext = |name: &CStr, list: &[vk::ExtensionProperties]| {
            list.iter()
                .any(|e| e.extension_name_as_c_str().is_ok_and(|n| n == name))
        };

        let mut layers: Vec<*const c_char> = Vec::new();
        let mut extensions: Vec<*const c_char> = Vec::new();
        let mut debug_utils = has_ext(ash::ext::debug_utils::NAME, &available_ext);

        if validation != Validation::Off {
            // SAFETY: plain enumeration on a loaded entry.
            let available_layers = unsafe { entry.enumerate_instance_layer_properties() }
                .vk("vkEnumerateInstanceLayerProperties")?;
            let found = available_layers
                .iter()
                .any(|l| l.layer_name_as_c_str().is_ok_and(|n| n == VALIDATION_LAYER));
            if !found {
                return Err(Error::LayerMissing {
                    layer: VALIDATION_LAYER.to_string_lossy().into_owned(),
                    package: "vulkan-validationlayers",
                });
            }
            layers.push(VALIDATION_LAYER.as_ptr());
            // SAFETY: the layer name is a valid NUL-terminated string.
            let layer_ext =
                unsafe { entry.enumerate_instance_extension_properties(Some(VALIDATION_LAYER)) }
                    .vk("vkEnumerateInstanceExtensionProperties")?;
            debug_utils |= has_ext(ash::ext::debug_utils::NAME, &layer_ext);
            if validation == Validation::Sync {
                if !has_ext(ash::ext::validation_features::NAME, &layer_ext) {
                    return Err(Error::LayerMissing {
                        layer: "VK_EXT_validation_features (synchronization validation)"
                            .to_string(),
                        package: "vulkan-validationlayers",
                    });
                }
                extensions.push(ash::ext::validation_features::NAME.as_ptr());
            }
            if !debug_utils {
                return Err(Error::LayerMissing {
                    layer: "VK_EXT_debug_utils".to_string(),
                    package: "vulkan-validationlayers",
                });
            }
        }
        if debug_utils {
            extensions.push(ash::ext::debug_utils::NAME.as_ptr());
        }
        for &name in surface_extensions {
            if !has_ext(name, &available_ext) {
                return Err(Error::Presentation {
                    reason: format!(
                        "the Vulkan loader offers no {} (install libvulkan1 and \
                         mesa-vulkan-drivers, or render headless)",
                        name.to_string_lossy()
                    ),
                });
            }
            extensions.push(name.as_ptr());
        }

        let app = vk::ApplicationInfo::default()
            .application_name(c"lanterna")
            .engine_name(c"lanterna")
            .api_version(vk::API_VERSION_1_3);
        let sync_features = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&sync_features);
        let mut messenger_info = messenger_create_info(&log);
        let mut info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layers)
            .enabled_extension_names(&extensions);
        if validation != Validation::Off {
            // Chained so that instance creation and destruction are reported too.
            info = info.push_next(&mut messenger_info);
        }
        if validation == Validation::Sync {
            info = info.push_next(&mut features);
        }

        let guard = lifecycle();
        // SAFETY: every pointer in `info` refers to locals that outlive the call.
        let instance = unsafe { entry.create_instance(&info, None) }.map_err(|result| {
            if result == vk::Result::ERROR_INCOMPATIBLE_DRIVER {
                Error::NoDevice {
                    details: "the loader found no Vulkan driver (ICD)".to_string(),
                }
            } else {
                Error::Vulkan {
                    call: "vkCreateInstance",
                    result,
                }
            }
        })?;

        drop(guard);
        let mut owner = InstanceOwner {
            surface: (!surface_extensions.is_empty())
                .then(|| ash::khr::surface::Instance::new(&entry, &instance)),
            debug_utils: debug_utils
                .then(|| ash::ext::debug_utils::Instance::new(&entry, &instance)),
            entry,
            instance,
            messenger: vk::DebugUtilsMessengerEXT::null(),
            log,
            validation,
        };
        if validation != Validation::Off {
            if let Some(du) = &owner.debug_utils {
                let info = messenger_create_info(&owner.log);
                // SAFETY: the instance is live; the user data outlives the
                // messenger (both are owned by `owner`, the log dropped last).
                owner.messenger = unsafe { du.create_debug_utils_messenger(&info, None) }
                    .vk("vkCreateDebugUtilsMessengerEXT")?;
            }
        }
        Ok(owner)
    }
}

impl Drop for InstanceOwner {
    fn drop(&mut self) {
        // SAFETY: every child object was destroyed by the owners dropped before
        // this one; the messenger belongs to this instance.
        unsafe {
            if let Some(du) = &self.debug_utils {
                if self.messenger != vk::DebugUtilsMessengerEXT::null() {
                    du.destroy_debug_utils_messenger(self.messenger, None);
                }
            }
            let _guard = lifecycle();
            self.instance.destroy_instance(None);
        }
    }
}

fn messenger_create_info(
    log: &Arc<ValidationLog>,
) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(debug::severities())
        .message_type(debug::message_types())
        .pfn_user_callback(Some(debug::callback))
        .user_data(Arc::as_ptr(log) as *mut c_void)
}

fn load_entry(library: Option<&str>) -> Result<ash::Entry> {
    match library {
        // SAFETY: loading the system's Vulkan loader runs its initializers,
        // which is what every Vulkan application does.
        None => unsafe { ash::Entry::load() }.map_err(|e| Error::LoaderMissing {
            path: "libvulkan.so.1".to_string(),
            reason: e.to_string(),
        }),
        // SAFETY: as above, for a loader the user named explicitly.
        Some(path) => unsafe { ash::Entry::load_from(path) }.map_err(|e| Error::LoaderMissing {
            path: path.to_string(),
            reason: e.to_string(),
        }),
    }
}

/// `major.minor.patch` of a packed Vulkan version.
pub(crate) fn version_string(v: u32) -> String {
    format!(
        "{}.{}.{}",
        vk::api_version_major(v),
        vk::api_version_minor(v),
        vk::api_version_patch(v)
    )
}
