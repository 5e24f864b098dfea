//! The Vulkan context: instance, validation, device, queue, allocator and the
//! one-shot submission every other part records through.

mod debug;
mod desc;
mod device;
mod disk_cache;
mod features;
mod frames;
mod instance;

use std::sync::{Arc, Mutex, MutexGuard};

use ash::vk;
use gpu_allocator::vulkan::{
    Allocation, AllocationCreateDesc, AllocationScheme, Allocator, AllocatorCreateDesc,
};

pub use debug::{Severity, Validation, ValidationFailure, ValidationLog, ValidationMessage};
pub use desc::ContextDesc;
pub use device::DeviceInfo;
pub use disk_cache::default_pipeline_cache_dir;
pub use disk_cache::PIPELINE_CACHE_FILE_LIMIT;
pub(crate) use disk_cache::{header_matches, read_cache as read_cache_file};
pub use features::{Feature, Features};

use crate::error::{Error, Result, VkContext};
use device::DeviceOwner;
use instance::InstanceOwner;

/// A queue of the device's dedicated compute family (render graphs' async
/// lane).
pub(crate) struct AsyncQueue {
    pub family: u32,
    pub queue: Mutex<vk::Queue>,
}

/// Everything a live device needs, shared by the context and every object
/// created from it. Fields drop in order: allocator, device, instance.
pub(crate) struct Shared {
    pub command_pool: Mutex<vk::CommandPool>,
    pub queue: Mutex<vk::Queue>,
    pub queue_family: u32,
    /// The dedicated compute family's queue, where the device has one.
    pub async_queue: Option<AsyncQueue>,
    pub physical: vk::PhysicalDevice,
    pub info: DeviceInfo,
    pub debug_device: Option<ash::ext::debug_utils::Device>,
    /// Faults armed for testing error paths.
    pub faults: crate::fault::Faults,
    /// The device's memory heaps (for out-of-memory reports).
    pub memory: vk::PhysicalDeviceMemoryProperties,
    /// VK_KHR_swapchain's functions, on a presenting context.
    #[cfg_attr(not(feature = "window"), allow(dead_code))]
    pub swapchain_device: Option<ash::khr::swapchain::Device>,
    /// The cache every pipeline of the context is created through.
    pub pipeline_cache: vk::PipelineCache,
    /// Where it is written when the context ends.
    pub pipeline_cache_file: Option<std::path::PathBuf>,
    /// How long each step of creating the context took.
    pub startup: Vec<(&'static str, std::time::Duration)>,
    /// Strict mode: validation errors during a submission are its error.
    pub strict: bool,
    /// The frame timeline resources wait on when they are dropped.
    pub frames: frames::FrameSerials,
    pub allocator: Mutex<Allocator>,
    pub device: DeviceOwner,
    pub instance: InstanceOwner,
}

impl Shared {
    /// The logical device.
    pub fn device(&self) -> &ash::Device {
        &self.device.device
    }

    /// The serial of the newest frame submitted, for a resource made now.
    pub fn born(&self) -> u64 {
        self.frames.submitted()
    }

    /// The serial of the newest frame the device has finished: what was
    /// last used by frames up to it may be reused.
    pub fn completed(&self) -> u64 {
        self.frames.completed(self.device())
    }

    /// For a resource made at serial `born` that is about to be destroyed
    /// or overwritten: waits for the frames submitted since, which may use
    /// it.
    pub fn wait_frames_since(&self, born: u64) {
        self.frames.wait_since(self.device(), born)
    }

    /// In strict mode, a mark to pass to [`Shared::strict_check`] after
    /// the submission.
    pub fn strict_mark(&self) -> Option<u64> {
        self.strict.then(|| self.instance.log.error_mark())
    }

    /// In strict mode, the first validation error since `mark` as an
    /// [`Error::Validation`] of `during`.
    pub fn strict_check(&self, mark: Option<u64>, during: &str) -> Result<()> {
        let Some(mark) = mark else { return Ok(()) };
        let (errors, total) = self.instance.log.errors_since(mark);
        if total == 0 {
            return Ok(());
        }
        let first = errors.first();
        Err(Error::Validation {
            during: during.to_string(),
            vuid: first.map(|m| m.id.clone()).unwrap_or_default(),
            message: first.map(|m| m.text.clone()).unwrap_or_default(),
            count: total,
        })
    }

    /// The allocator, locked. A poisoned lock is recovered: the allocator's
    /// state is consistent between calls.
    pub fn allocator(&self) -> MutexGuard<'_, Allocator> {
        self.allocator.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Waits until the device is idle, holding the queue (which
    /// vkDeviceWaitIdle must not race with a submission on).
    #[cfg_attr(not(feature = "window"), allow(dead_code))]
    pub fn wait_idle(&self) -> Result<()> {
        let _queue = self.queue.lock().unwrap_or_else(|p| p.into_inner());
        // SAFETY: the queue is locked, so nothing is submitted meanwhile.
        unsafe { self.device().device_wait_idle() }.vk("vkDeviceWaitIdle")
    }

    /// Allocates memory for `requirements` from the allocator; a failure
    /// names the resource and the size asked for.
    pub fn allocate(
        &self,
        name: &str,
        requirements: vk::MemoryRequirements,
        location: gpu_allocator::MemoryLocation,
        linear: bool,
    ) -> Result<Allocation> {
        let out_of_memory = || Error::OutOfMemory {
            what: name.to_string(),
            size: requirements.size,
            available: self.available_bytes(requirements.memory_type_bits),
        };
        if self
            .faults
            .check(crate::fault::FaultPoint::Allocate)
            .is_some()
        {
            return Err(out_of_memory());
        }
        let result = self.allocator().allocate(&AllocationCreateDesc {
            name,
            requirements,
            location,
            linear,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        });
        result.map_err(|source| match source {
            gpu_allocator::AllocationError::OutOfMemory => out_of_memory(),
            source => Error::Allocation {
                name: name.to_string(),
                size: requirements.size,
                source,
            },
        })
    }

    /// The largest heap among `type_bits`' memory types, less what this
    /// context's allocator holds: roughly what another allocation may get.
    fn available_bytes(&self, type_bits: u32) -> u64 {
        let m = &self.memory;
        let largest = (0..m.memory_type_count as usize)
            .filter(|&i| type_bits & (1 << i) != 0)
            .map(|i| m.memory_heaps[m.memory_types[i].heap_index as usize].size)
            .max()
            .unwrap_or(0);
        let held = self.allocator().generate_report().total_capacity_bytes;
        largest.saturating_sub(held)
    }

    /// Fails with an injected fault due at a submission.
    pub fn submit_fault(&self, call: &'static str) -> Result<()> {
        match self.faults.check(crate::fault::FaultPoint::Submit) {
            None => Ok(()),
            Some(result) => Err(result).vk(call),
        }
    }
}

impl Drop for Shared {
    fn drop(&mut self) {
        let pool = *self
            .command_pool
            .get_mut()
            .unwrap_or_else(|p| p.into_inner());
        // SAFETY: no other owner of `Shared` remains, so nothing else records
        // or submits; waiting for idle makes destroying the pool valid.
        unsafe {
            let _ = self.device().device_wait_idle();
            self.device().destroy_command_pool(pool, None);
        }
        self.frames.destroy(self.device());
        if let Some(file) = &self.pipeline_cache_file {
            if let Err(e) = disk_cache::save(self.device(), self.pipeline_cache, file) {
                log::warn!("lanterna: the pipeline cache was not saved: {e}");
            }
        }
        // SAFETY: every pipeline made through the cache has been created.
        unsafe {
            self.device()
                .destroy_pipeline_cache(self.pipeline_cache, None)
        };
        let live = self.allocator().generate_report().allocations.len();
        if live > 0 {
            log::error!("{live} allocation(s) still live when the context was destroyed");
        }
    }
}

/// A Vulkan 1.3 device with one graphics+compute queue, validation and a
/// memory allocator. Cheap to clone: clones share the device.
///
/// Objects created from a context keep it alive, so it is destroyed (the
/// allocator, then the device, then the instance) when the last of them is
/// dropped.
#[derive(Clone)]
pub struct Context {
    pub(crate) shared: Arc<Shared>,
}

impl std::fmt::Debug for Context {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Context")
            .field("device", &self.shared.info.name)
            .field("validation", &self.shared.instance.validation)
            .finish()
    }
}

impl Context {
    /// A context configured from the environment (see [`ContextDesc`]).
    pub fn new() -> Result<Self> {
        Self::with_desc(ContextDesc::default())
    }

    /// A context as `desc` says.
    pub fn with_desc(desc: ContextDesc) -> Result<Self> {
        Self::with_log(desc, Arc::new(ValidationLog::default()))
    }

    /// Like [`Context::with_desc`], with messages going to `log`: the caller
    /// keeps its own handle, which outlives the context and so also sees the
    /// messages sent while the device and instance are destroyed (leaks).
    pub fn with_log(desc: ContextDesc, log: Arc<ValidationLog>) -> Result<Self> {
        let mut clock = std::time::Instant::now();
        let mut startup = Vec::new();
        let mut lap = |what: &'static str| {
            let now = std::time::Instant::now();
            startup.push((what, now - clock));
            clock = now;
        };
        let instance = InstanceOwner::new(
            desc.vulkan_library.as_deref(),
            desc.validation,
            &desc.surface_extensions,
            log,
        )?;
        let presenting = !desc.surface_extensions.is_empty();
        let candidate = device::pick(
            &instance.instance,
            &device::Wanted {
                name_filter: desc.device_name.as_deref(),
                presenting,
                required: desc.required,
                absent: desc.absent,
            },
        )?;
        let device = DeviceOwner::new(&instance.instance, &candidate)?;
        let raw = &device.device;
        lap("instance and device");

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.instance.clone(),
            device: raw.clone(),
            physical_device: candidate.physical,
            debug_settings: Default::default(),
            // Memory for buffers with device addresses (ray tracing's
            // builds, bindless rows) needs the allocation flag.
            buffer_device_address: candidate
                .info
                .features
                .contains(Feature::BufferDeviceAddress),
            allocation_sizes: Default::default(),
        })
        .map_err(|source| Error::Allocation {
            name: "allocator".to_string(),
            size: 0,
            source,
        })?;
        lap("allocator");

        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(candidate.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: the device is live and the family index valid.
        let pool =
            unsafe { raw.create_command_pool(&pool_info, None) }.vk("vkCreateCommandPool")?;
        // SAFETY: queue 0 of this family was requested at device creation.
        let queue = unsafe { raw.get_device_queue(candidate.queue_family, 0) };
        let async_queue = candidate.info.compute_family.map(|family| AsyncQueue {
            family,
            // SAFETY: queue 0 of the compute family was requested too.
            queue: Mutex::new(unsafe { raw.get_device_queue(family, 0) }),
        });
        let debug_device = instance
            .debug_utils
            .as_ref()
            .map(|_| ash::ext::debug_utils::Device::new(&instance.instance, raw));
        // SAFETY: the physical device was enumerated from this instance.
        let memory = unsafe {
            instance
                .instance
                .get_physical_device_memory_properties(candidate.physical)
        };
        let faults = crate::fault::Faults::from_env()?;
        let swapchain_device =
            presenting.then(|| ash::khr::swapchain::Device::new(&instance.instance, raw));
        let pipeline_cache_file = desc
            .pipeline_cache_dir
            .as_deref()
            .map(|dir| disk_cache::file_for(dir, &candidate.info));
        let pipeline_cache =
            match disk_cache::create(raw, &candidate.info, pipeline_cache_file.as_deref()) {
                Ok(c) => c,
                Err(e) => {
                    // SAFETY: nothing was made from the pool yet.
                    unsafe { raw.destroy_command_pool(pool, None) };
                    return Err(e);
                }
            };
        let frames = match frames::FrameSerials::new(raw) {
            Ok(f) => f,
            Err(e) => {
                // SAFETY: nothing was made from the pool or the cache yet.
                unsafe {
                    raw.destroy_pipeline_cache(pipeline_cache, None);
                    raw.destroy_command_pool(pool, None);
                }
                return Err(e);
            }
        };
        lap("pipeline cache");

        log::info!(
            "lanterna: device '{}' ({:?}), validation {:?}, features: {}",
            candidate.info.name,
            candidate.info.device_type,
            desc.validation,
            candidate.info.features
        );
        Ok(Context {
            shared: Arc::new(Shared {
                command_pool: Mutex::new(pool),
                queue: Mutex::new(queue),
                queue_family: candidate.queue_family,
                async_queue,
                physical: candidate.physical,
                info: candidate.info,
                debug_device,
                faults,
                memory,
                swapchain_device,
                pipeline_cache,
                pipeline_cache_file,
                strict: desc.strict && desc.validation != Validation::Off,
                startup,
                frames,
                allocator: Mutex::new(allocator),
                device,
                instance,
            }),
        })
    }

    /// The chosen device.
    pub fn device_info(&self) -> &DeviceInfo {
        &self.shared.info
    }

    /// The optional features this context enabled: what the device offers
    /// of those Lanterna knows, each with what it builds on, less any the
    /// context was told to treat as absent. A program checks here before it
    /// takes a path that needs one, and falls back (or fails with a typed
    /// error) where it is missing.
    pub fn features(&self) -> Features {
        self.shared.info.features
    }

    /// How long each step of creating the context took, in order.
    pub fn startup_timings(&self) -> &[(&'static str, std::time::Duration)] {
        &self.shared.startup
    }

    /// The file the pipeline cache is kept in, when it is kept in one.
    pub fn pipeline_cache_file(&self) -> Option<&std::path::Path> {
        self.shared.pipeline_cache_file.as_deref()
    }

    /// Writes the pipeline cache to its file now (it is also written when
    /// the context ends); without a file, does nothing.
    pub fn save_pipeline_cache(&self) -> Result<()> {
        match &self.shared.pipeline_cache_file {
            Some(file) => disk_cache::save(self.shared.device(), self.shared.pipeline_cache, file),
            None => Ok(()),
        }
    }

    /// The validation level in effect.
    pub fn validation(&self) -> Validation {
        self.shared.instance.validation
    }

    /// The log of validation messages; keep a clone to read it after the
    /// context is gone.
    pub fn validation_log(&self) -> Arc<ValidationLog> {
        self.shared.instance.log.clone()
    }

    /// How many handles to the device are live besides this one: clones of
    /// the context and every buffer, image, shader module and pipeline made
    /// from it. The device is destroyed when the count reaches zero and the
    /// last handle is dropped.
    pub fn live_handles(&self) -> usize {
        Arc::strong_count(&self.shared) - 1
    }

    /// Makes the `nth` call (1: the next) at `point` fail with `result`
    /// (see [`fault`](crate::fault)): for tests of an application's error
    /// paths. Submissions report [`Error::DeviceLost`] for
    /// `ERROR_DEVICE_LOST`, allocations [`Error::OutOfMemory`], swapchains
    /// recreate themselves on `ERROR_OUT_OF_DATE_KHR` and report
    /// [`Error::SurfaceLost`].
    pub fn inject_fault(&self, point: crate::fault::FaultPoint, nth: u32, result: vk::Result) {
        self.shared.faults.inject(point, nth, result);
    }

    /// How many memory allocations are live (buffers and images not yet
    /// dropped).
    pub fn live_allocations(&self) -> usize {
        self.shared.allocator().generate_report().allocations.len()
    }
}
