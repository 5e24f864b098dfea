//! The optional device capabilities Lanterna knows: which the device offers
//! (queried once when a context starts), which the context enabled, and the
//! Vulkan feature structs that ask for them at device creation.
//!
//! A [`Feature`] is one capability as a program needs it, which may take
//! several Vulkan feature bits and extensions (descriptor indexing is ten
//! bits of `VkPhysicalDeviceVulkan12Features`); [`Features`] is a set of
//! them. A feature is enabled when the device offers it and everything it
//! builds on ([`Feature::needs`]), so [`Context::features`](crate::Context::features)
//! is exactly what a program may use.

use std::ffi::CStr;
use std::fmt;

use ash::vk;

/// One optional device capability, enabled when the device offers it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum Feature {
    /// Bindless descriptors (Vulkan 1.2's descriptor indexing): runtime
    /// descriptor arrays, partially bound and variable-count bindings,
    /// update-after-bind for sampled images, storage images and storage
    /// buffers, and non-uniform indexing of those arrays.
    DescriptorIndexing,
    /// Buffer device addresses (Vulkan 1.2's `bufferDeviceAddress`): a
    /// buffer's GPU address, which shaders and acceleration-structure builds
    /// read through.
    BufferDeviceAddress,
    /// Indirect draws of many commands (`multiDrawIndirect`) that may start
    /// at an instance other than 0 (`drawIndirectFirstInstance`).
    MultiDrawIndirect,
    /// Indirect draws whose count a buffer holds (Vulkan 1.2's
    /// `drawIndirectCount`), so a GPU pass can write it.
    DrawIndirectCount,
    /// Timeline semaphores (Vulkan 1.2). Lanterna needs them: a device
    /// without them is passed over.
    TimelineSemaphore,
    /// Query pools reset from the host (Vulkan 1.2's `hostQueryReset`): pass
    /// timestamps are then reset before any queue runs, so an async lane's
    /// submission need not wait for the main lane's first one to stamp.
    HostQueryReset,
    /// Anisotropic texture filtering (`samplerAnisotropy`, up to the
    /// device's `max_sampler_anisotropy`); without it samplers filter
    /// isotropically.
    SamplerAnisotropy,
    /// Primitive restart on list topologies
    /// (VK_EXT_primitive_topology_list_restart); without it restart works
    /// on strips only.
    ListRestart,
    /// Task and mesh shaders (VK_EXT_mesh_shader).
    MeshShader,
    /// Acceleration structures (VK_KHR_acceleration_structure, with
    /// VK_KHR_deferred_host_operations).
    AccelerationStructure,
    /// Ray queries from any shader stage (VK_KHR_ray_query).
    RayQuery,
    /// Ray-tracing pipelines (VK_KHR_ray_tracing_pipeline).
    RayTracingPipeline,
    /// Descriptors written into buffers (VK_EXT_descriptor_buffer).
    DescriptorBuffer,
    /// `gl_DrawID`, `gl_BaseVertex` and `gl_BaseInstance` in vertex
    /// shaders (Vulkan 1.1's `shaderDrawParameters`), which batched
    /// indirect draws index their rows by.
    DrawParameters,
    /// 64-bit integers in shaders (`shaderInt64`): the address arithmetic
    /// of buffer references, 64-bit atomics' operands.
    Int64,
}

impl Feature {
    /// Every feature, in a fixed order (the order sets list them in).
    pub const ALL: [Feature; 15] = [
        Feature::DescriptorIndexing,
        Feature::BufferDeviceAddress,
        Feature::MultiDrawIndirect,
        Feature::DrawIndirectCount,
        Feature::TimelineSemaphore,
        Feature::HostQueryReset,
        Feature::SamplerAnisotropy,
        Feature::ListRestart,
        Feature::MeshShader,
        Feature::AccelerationStructure,
        Feature::RayQuery,
        Feature::RayTracingPipeline,
        Feature::DescriptorBuffer,
        Feature::DrawParameters,
        Feature::Int64,
    ];

    /// The feature's name in messages and in `LANTERNA_ABSENT_FEATURES`,
    /// e.g. `descriptor-indexing`.
    pub fn name(self) -> &'static str {
        match self {
            Feature::DescriptorIndexing => "descriptor-indexing",
            Feature::BufferDeviceAddress => "buffer-device-address",
            Feature::MultiDrawIndirect => "multi-draw-indirect",
            Feature::DrawIndirectCount => "draw-indirect-count",
            Feature::TimelineSemaphore => "timeline-semaphore",
            Feature::HostQueryReset => "host-query-reset",
            Feature::SamplerAnisotropy => "sampler-anisotropy",
            Feature::ListRestart => "list-restart",
            Feature::MeshShader => "mesh-shader",
            Feature::AccelerationStructure => "acceleration-structure",
            Feature::RayQuery => "ray-query",
            Feature::RayTracingPipeline => "ray-tracing-pipeline",
            Feature::DescriptorBuffer => "descriptor-buffer",
            Feature::DrawParameters => "draw-parameters",
            Feature::Int64 => "int64",
        }
    }

    /// What Vulkan calls it: the feature bits and extension a device must
    /// offer, as `vulkaninfo` prints them.
    pub fn vulkan_name(self) -> &'static str {
        match self {
            Feature::DescriptorIndexing => {
                "Vulkan 1.2 descriptorIndexing (runtimeDescriptorArray, \
                 descriptorBindingPartiallyBound, descriptorBindingVariableDescriptorCount, \
                 update-after-bind and non-uniform indexing of sampled images, storage \
                 images and storage buffers)"
            }
            Feature::BufferDeviceAddress => "Vulkan 1.2 bufferDeviceAddress",
            Feature::MultiDrawIndirect => "multiDrawIndirect and drawIndirectFirstInstance",
            Feature::DrawIndirectCount => "Vulkan 1.2 drawIndirectCount",
            Feature::TimelineSemaphore => "Vulkan 1.2 timelineSemaphore",
            Feature::HostQueryReset => "Vulkan 1.2 hostQueryReset",
            Feature::SamplerAnisotropy => "samplerAnisotropy",
            Feature::ListRestart => {
                "VK_EXT_primitive_topology_list_restart primitiveTopologyListRestart"
            }
            Feature::MeshShader => "VK_EXT_mesh_shader taskShader and meshShader",
            Feature::AccelerationStructure => {
                "VK_KHR_acceleration_structure accelerationStructure \
                 (with VK_KHR_deferred_host_operations)"
            }
            Feature::RayQuery => "VK_KHR_ray_query rayQuery",
            Feature::RayTracingPipeline => "VK_KHR_ray_tracing_pipeline rayTracingPipeline",
            Feature::DescriptorBuffer => "VK_EXT_descriptor_buffer descriptorBuffer",
            Feature::DrawParameters => "Vulkan 1.1 shaderDrawParameters",
            Feature::Int64 => "shaderInt64",
        }
    }

    /// The feature with this [`name`](Feature::name), if any.
    pub fn from_name(name: &str) -> Option<Feature> {
        Feature::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The features this one builds on: it is enabled only with them.
    pub fn needs(self) -> Features {
        match self {
            Feature::AccelerationStructure => Feature::BufferDeviceAddress.into(),
            Feature::RayQuery | Feature::RayTracingPipeline => {
                Features::from_iter([Feature::AccelerationStructure, Feature::BufferDeviceAddress])
            }
            Feature::DescriptorBuffer => Feature::BufferDeviceAddress.into(),
            _ => Features::NONE,
        }
    }

    /// The device extensions the feature needs enabled.
    pub(crate) fn extensions(self) -> &'static [&'static CStr] {
        match self {
            Feature::ListRestart => &[ash::ext::primitive_topology_list_restart::NAME],
            Feature::MeshShader => &[ash::ext::mesh_shader::NAME],
            Feature::AccelerationStructure => &[
                ash::khr::acceleration_structure::NAME,
                ash::khr::deferred_host_operations::NAME,
            ],
            Feature::RayQuery => &[ash::khr::ray_query::NAME],
            Feature::RayTracingPipeline => &[ash::khr::ray_tracing_pipeline::NAME],
            Feature::DescriptorBuffer => &[ash::ext::descriptor_buffer::NAME],
            _ => &[],
        }
    }

    /// For a SPIR-V capability that needs a device feature Lanterna never
    /// enables: the capability's name and that feature, as Vulkan names it.
    /// A module declaring one is refused before the driver sees it.
    pub fn never_enabled(capability: u32) -> Option<(&'static str, &'static str)> {
        Some(match capability {
            9 => ("Float16", "Vulkan 1.2 shaderFloat16"),
            10 => ("Float64", "shaderFloat64"),
            12 => ("Int64Atomics", "Vulkan 1.2 shaderBufferInt64Atomics"),
            22 => ("Int16", "shaderInt16"),
            39 => ("Int8", "Vulkan 1.2 shaderInt8"),
            5336 => (
                "RayTracingPositionFetchKHR",
                "VK_KHR_ray_tracing_position_fetch rayTracingPositionFetch",
            ),
            5391 => (
                "RayQueryPositionFetchKHR",
                "VK_KHR_ray_tracing_position_fetch rayTracingPositionFetch",
            ),
            _ => return None,
        })
    }

    /// The feature a SPIR-V capability needs enabled, with the
    /// capability's name, for those capabilities that need one of Lanterna's
    /// features (others need none, or a feature Lanterna does not enable).
    pub fn of_capability(capability: u32) -> Option<(&'static str, Feature)> {
        Some(match capability {
            11 => ("Int64", Feature::Int64),
            4427 => ("DrawParameters", Feature::DrawParameters),
            4472 => ("RayQueryKHR", Feature::RayQuery),
            4479 => ("RayTracingKHR", Feature::RayTracingPipeline),
            5283 => ("MeshShadingEXT", Feature::MeshShader),
            5301 => ("ShaderNonUniform", Feature::DescriptorIndexing),
            5302 => ("RuntimeDescriptorArray", Feature::DescriptorIndexing),
            5307 => (
                "SampledImageArrayNonUniformIndexing",
                Feature::DescriptorIndexing,
            ),
            5308 => (
                "StorageBufferArrayNonUniformIndexing",
                Feature::DescriptorIndexing,
            ),
            5309 => (
                "StorageImageArrayNonUniformIndexing",
                Feature::DescriptorIndexing,
            ),
            5347 => (
                "PhysicalStorageBufferAddresses",
                Feature::BufferDeviceAddress,
            ),
            _ => return None,
        })
    }

    fn bit(self) -> u32 {
        1 << (self as u32)
    }
}

impl fmt::Display for Feature {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A set of [`Feature`]s: what a device offers, what a context enabled, what
/// a program requires ([`ContextDesc::require`](crate::ContextDesc::require)).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Features(u32);

impl Features {
    /// The empty set.
    pub const NONE: Features = Features(0);

    /// Every feature Lanterna knows.
    pub fn all() -> Features {
        Feature::ALL.into_iter().collect()
    }

    /// Whether `feature` is in the set.
    pub fn contains(self, feature: Feature) -> bool {
        self.0 & feature.bit() != 0
    }

    /// Whether every feature of `other` is in the set.
    pub fn contains_all(self, other: Features) -> bool {
        self.0 & other.0 == other.0
    }

    /// The set with `feature` added.
    pub fn with(self, feature: Feature) -> Features {
        Features(self.0 | feature.bit())
    }

    /// The set with `feature` taken out.
    pub fn without(self, feature: Feature) -> Features {
        Features(self.0 & !feature.bit())
    }

    /// The features of both sets.
    pub fn union(self, other: Features) -> Features {
        Features(self.0 | other.0)
    }

    /// The features of this set that `other` lacks.
    pub fn difference(self, other: Features) -> Features {
        Features(self.0 & !other.0)
    }

    /// Whether the set is empty.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// How many features the set holds.
    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// The features, in [`Feature::ALL`]'s order.
    pub fn iter(self) -> impl Iterator<Item = Feature> {
        Feature::ALL.into_iter().filter(move |f| self.contains(*f))
    }

    /// The set less every feature whose [`needs`](Feature::needs) it does
    /// not hold (repeated until nothing changes): what can be enabled of
    /// what a device offers.
    pub fn usable(self) -> Features {
        let mut set = self;
        loop {
            let next: Features = set.iter().filter(|f| set.contains_all(f.needs())).collect();
            if next == set {
                return set;
            }
            set = next;
        }
    }

    /// Parses a comma-separated list of [`Feature::name`]s (spaces allowed);
    /// `Err` names the first unknown one.
    pub fn parse_list(list: &str) -> Result<Features, String> {
        list.split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(|s| Feature::from_name(s).ok_or_else(|| s.to_string()))
            .collect()
    }
}

impl From<Feature> for Features {
    fn from(feature: Feature) -> Self {
        Features(feature.bit())
    }
}

impl FromIterator<Feature> for Features {
    fn from_iter<I: IntoIterator<Item = Feature>>(iter: I) -> Self {
        iter.into_iter().fold(Features::NONE, Features::with)
    }
}

impl fmt::Debug for Features {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_set()
            .entries(self.iter().map(Feature::name))
            .finish()
    }
}

impl fmt::Display for Features {
    /// The names, comma-separated; `none` for the empty set.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            return f.write_str("none");
        }
        for (i, feature) in self.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            f.write_str(feature.name())?;
        }
        Ok(())
    }
}

/// Whether the extension list holds `name`.
pub(crate) fn has_extension(extensions: &[vk::ExtensionProperties], name: &CStr) -> bool {
    extensions
        .iter()
        .any(|e| e.extension_name_as_c_str().is_ok_and(|n| n == name))
}

/// What `physical` offers of the features (each one's extensions present and
/// its bits true), before [`Features::usable`].
pub(crate) fn query(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
    extensions: &[vk::ExtensionProperties],
) -> Features {
    let has = |f: Feature| f.extensions().iter().all(|n| has_extension(extensions, n));
    let mut chain = FeatureChain::default();
    let mut f2 = chain.link(has);
    // SAFETY: `physical` was enumerated from this instance, and the chain
    // holds only structs of core versions the device has (1.3 was checked)
    // or of extensions it offers.
    unsafe { instance.get_physical_device_features2(physical, &mut f2) };
    let core = f2.features;
    let offered = chain.offered(core);
    offered.iter().filter(|f| has(*f)).collect()
}

/// The feature structs of every [`Feature`], to query a device's bits or to
/// ask for them at device creation.
#[derive(Default)]
pub(crate) struct FeatureChain {
    v11: vk::PhysicalDeviceVulkan11Features<'static>,
    v12: vk::PhysicalDeviceVulkan12Features<'static>,
    v13: vk::PhysicalDeviceVulkan13Features<'static>,
    list_restart: vk::PhysicalDevicePrimitiveTopologyListRestartFeaturesEXT<'static>,
    mesh: vk::PhysicalDeviceMeshShaderFeaturesEXT<'static>,
    acceleration: vk::PhysicalDeviceAccelerationStructureFeaturesKHR<'static>,
    ray_query: vk::PhysicalDeviceRayQueryFeaturesKHR<'static>,
    ray_pipeline: vk::PhysicalDeviceRayTracingPipelineFeaturesKHR<'static>,
    descriptor_buffer: vk::PhysicalDeviceDescriptorBufferFeaturesEXT<'static>,
}

impl FeatureChain {
    /// Asks for `enabled`'s bits and what Lanterna always needs (timeline
    /// semaphores, dynamic rendering, synchronization2), with maintenance4
    /// when `maintenance4`; the second value is the core features to enable.
    pub fn enable(enabled: Features, maintenance4: bool) -> (Self, vk::PhysicalDeviceFeatures) {
        let on = |f: Feature| {
            if enabled.contains(f) {
                vk::TRUE
            } else {
                vk::FALSE
            }
        };
        let mut chain = FeatureChain::default();
        chain.v13.dynamic_rendering = vk::TRUE;
        chain.v13.synchronization2 = vk::TRUE;
        chain.v13.maintenance4 = if maintenance4 { vk::TRUE } else { vk::FALSE };
        let di = on(Feature::DescriptorIndexing);
        chain.v11.shader_draw_parameters = on(Feature::DrawParameters);
        let v = &mut chain.v12;
        v.timeline_semaphore = vk::TRUE;
        v.host_query_reset = on(Feature::HostQueryReset);
        v.buffer_device_address = on(Feature::BufferDeviceAddress);
        v.draw_indirect_count = on(Feature::DrawIndirectCount);
        v.descriptor_indexing = di;
        v.runtime_descriptor_array = di;
        v.descriptor_binding_partially_bound = di;
        v.descriptor_binding_variable_descriptor_count = di;
        v.descriptor_binding_update_unused_while_pending = di;
        v.descriptor_binding_sampled_image_update_after_bind = di;
        v.descriptor_binding_storage_image_update_after_bind = di;
        v.descriptor_binding_storage_buffer_update_after_bind = di;
        v.shader_sampled_image_array_non_uniform_indexing = di;
        v.shader_storage_image_array_non_uniform_indexing = di;
        v.shader_storage_buffer_array_non_uniform_indexing = di;
        chain.list_restart.primitive_topology_list_restart = on(Feature::ListRestart);
        chain.mesh.task_shader = on(Feature::MeshShader);
        chain.mesh.mesh_shader = on(Feature::MeshShader);
        chain.acceleration.acceleration_structure = on(Feature::AccelerationStructure);
        chain.ray_query.ray_query = on(Feature::RayQuery);
        chain.ray_pipeline.ray_tracing_pipeline = on(Feature::RayTracingPipeline);
        chain.descriptor_buffer.descriptor_buffer = on(Feature::DescriptorBuffer);
        let core = vk::PhysicalDeviceFeatures {
            sampler_anisotropy: on(Feature::SamplerAnisotropy),
            multi_draw_indirect: on(Feature::MultiDrawIndirect),
            draw_indirect_first_instance: on(Feature::MultiDrawIndirect),
            shader_int64: on(Feature::Int64),
            ..Default::default()
        };
        (chain, core)
    }

    /// A `VkPhysicalDeviceFeatures2` chaining the 1.1, 1.2 and 1.3 structs and
    /// the struct of each feature `chained` accepts (those whose extensions the
    /// device has; a struct of an extension not enabled must not be
    /// chained at device creation).
    pub fn link(&mut self, chained: impl Fn(Feature) -> bool) -> vk::PhysicalDeviceFeatures2<'_> {
        let mut f2 = vk::PhysicalDeviceFeatures2::default()
            .push_next(&mut self.v11)
            .push_next(&mut self.v12)
            .push_next(&mut self.v13);
        if chained(Feature::ListRestart) {
            f2 = f2.push_next(&mut self.list_restart);
        }
        if chained(Feature::MeshShader) {
            f2 = f2.push_next(&mut self.mesh);
        }
        if chained(Feature::AccelerationStructure) {
            f2 = f2.push_next(&mut self.acceleration);
        }
        if chained(Feature::RayQuery) {
            f2 = f2.push_next(&mut self.ray_query);
        }
        if chained(Feature::RayTracingPipeline) {
            f2 = f2.push_next(&mut self.ray_pipeline);
        }
        if chained(Feature::DescriptorBuffer) {
            f2 = f2.push_next(&mut self.descriptor_buffer);
        }
        f2
    }

    /// The features whose bits are all true in the chain (as queried) and
    /// in `core`.
    fn offered(&self, core: vk::PhysicalDeviceFeatures) -> Features {
        let v = &self.v12;
        let t = |b: vk::Bool32| b == vk::TRUE;
        let bits = [
            (
                Feature::DescriptorIndexing,
                [
                    v.descriptor_indexing,
                    v.runtime_descriptor_array,
                    v.descriptor_binding_partially_bound,
                    v.descriptor_binding_variable_descriptor_count,
                    v.descriptor_binding_update_unused_while_pending,
                    v.descriptor_binding_sampled_image_update_after_bind,
                    v.descriptor_binding_storage_image_update_after_bind,
                    v.descriptor_binding_storage_buffer_update_after_bind,
                    v.shader_sampled_image_array_non_uniform_indexing,
                    v.shader_storage_image_array_non_uniform_indexing,
                    v.shader_storage_buffer_array_non_uniform_indexing,
                ]
                .into_iter()
                .all(t),
            ),
            (Feature::BufferDeviceAddress, t(v.buffer_device_address)),
            (
                Feature::MultiDrawIndirect,
                t(core.multi_draw_indirect) && t(core.draw_indirect_first_instance),
            ),
            (Feature::DrawIndirectCount, t(v.draw_indirect_count)),
            (Feature::TimelineSemaphore, t(v.timeline_semaphore)),
            (Feature::HostQueryReset, t(v.host_query_reset)),
            (Feature::SamplerAnisotropy, t(core.sampler_anisotropy)),
            (
                Feature::ListRestart,
                t(self.list_restart.primitive_topology_list_restart),
            ),
            (
                Feature::MeshShader,
                t(self.mesh.task_shader) && t(self.mesh.mesh_shader),
            ),
            (
                Feature::AccelerationStructure,
                t(self.acceleration.acceleration_structure),
            ),
            (Feature::RayQuery, t(self.ray_query.ray_query)),
            (
                Feature::RayTracingPipeline,
                t(self.ray_pipeline.ray_tracing_pipeline),
            ),
            (
                Feature::DescriptorBuffer,
                t(self.descriptor_buffer.descriptor_buffer),
            ),
            (Feature::DrawParameters, t(self.v11.shader_draw_parameters)),
            (Feature::Int64, t(core.shader_int64)),
        ];
        bits.into_iter()
            .filter(|(_, on)| *on)
            .map(|(f, _)| f)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_sets_list_in_order() {
        for f in Feature::ALL {
            assert_eq!(Feature::from_name(f.name()), Some(f));
        }
        assert_eq!(Features::all().len(), Feature::ALL.len());
        let set = Features::parse_list(" ray-query, descriptor-indexing ").unwrap();
        assert_eq!(set.to_string(), "descriptor-indexing, ray-query");
        assert_eq!(
            Features::parse_list("ray-query,warp-drive"),
            Err("warp-drive".into())
        );
        assert_eq!(Features::NONE.to_string(), "none");
    }

    #[test]
    fn a_feature_is_usable_only_with_what_it_builds_on() {
        let all = Features::all();
        assert_eq!(all.usable(), all);
        // Without device addresses nothing of ray tracing or descriptor
        // buffers is left, transitively.
        let no_bda = all.without(Feature::BufferDeviceAddress).usable();
        for f in [
            Feature::AccelerationStructure,
            Feature::RayQuery,
            Feature::RayTracingPipeline,
            Feature::DescriptorBuffer,
        ] {
            assert!(!no_bda.contains(f), "{f}");
        }
        assert!(no_bda.contains(Feature::DescriptorIndexing));
        let no_as = all.without(Feature::AccelerationStructure).usable();
        assert!(!no_as.contains(Feature::RayQuery));
        assert!(no_as.contains(Feature::DescriptorBuffer));
    }
}
