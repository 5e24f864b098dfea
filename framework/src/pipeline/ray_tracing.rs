//! Ray-tracing pipelines built from reflection: a ray-generation shader,
//! miss shaders, hit groups and callables, one layout merged from every
//! stage's declarations, and the shader binding table the framework lays
//! out with the device's alignments ([`ShaderBindingTable`](super::ShaderBindingTable)).

use std::sync::Arc;

use ash::vk;

use super::binding_table::{RayTracingProperties, ShaderBindingTable};
use super::layout::ResourceLayout;
use super::objects::LayoutObjects;
use super::specialize::{resolve, Specialization};
use crate::context::{Context, Feature, Shared};
use crate::error::{Error, InterfaceError, Result, VkContext};
use crate::shader::{ShaderModule, Stage};

/// What runs when a ray hits geometry whose instance selects this group:
/// a closest-hit shader, an any-hit shader, or both; with an intersection
/// shader, the group is for procedural (AABB) geometry.
#[derive(Debug, Clone, Copy, Default)]
pub struct HitGroup<'a> {
    /// Runs once, on the closest hit the search accepted.
    pub closest_hit: Option<&'a ShaderModule>,
    /// Runs on every candidate hit of non-opaque geometry; may ignore it.
    pub any_hit: Option<&'a ShaderModule>,
    /// Finds the hits of procedural geometry (none: triangles).
    pub intersection: Option<&'a ShaderModule>,
}

impl<'a> HitGroup<'a> {
    /// A triangle hit group of one closest-hit shader.
    pub fn closest_hit(shader: &'a ShaderModule) -> Self {
        HitGroup {
            closest_hit: Some(shader),
            ..Default::default()
        }
    }

    /// A triangle hit group of one any-hit shader (shadow rays that only
    /// ask whether something is in the way, through alpha-tested leaves).
    pub fn any_hit_only(shader: &'a ShaderModule) -> Self {
        HitGroup {
            any_hit: Some(shader),
            ..Default::default()
        }
    }

    /// This group with `shader` as its any-hit shader.
    pub fn with_any_hit(mut self, shader: &'a ShaderModule) -> Self {
        self.any_hit = Some(shader);
        self
    }

    /// This group with `shader` as its intersection shader: a procedural
    /// hit group.
    pub fn with_intersection(mut self, shader: &'a ShaderModule) -> Self {
        self.intersection = Some(shader);
        self
    }
}

/// How to build a [`RayTracingPipeline`]. The shader binding table follows
/// the order given here: miss shader `i` is the trace's miss index `i`,
/// hit group `i` is the hit-group index `i` (an instance's SBT offset plus
/// the trace's offset and stride), callable `i` is callable index `i`.
#[derive(Debug, Clone)]
pub struct RayTracingPipelineDesc<'a> {
    /// A name for error messages.
    pub name: &'a str,
    /// The ray-generation shader (one per pipeline here; the table's
    /// ray-generation record).
    pub ray_generation: &'a ShaderModule,
    /// Miss shaders, by miss index.
    pub miss: Vec<&'a ShaderModule>,
    /// Hit groups, by hit-group index.
    pub hit_groups: Vec<HitGroup<'a>>,
    /// Callable shaders, by callable index.
    pub callable: Vec<&'a ShaderModule>,
    /// How deep `traceRay` calls may nest (1: only the ray-generation
    /// shader traces); at most the device's `maxRayRecursionDepth`.
    pub max_recursion_depth: u32,
    /// Values of the shaders' specialization constants (by name or id).
    pub specialization: Specialization,
}

impl<'a> RayTracingPipelineDesc<'a> {
    /// A pipeline of `ray_generation` alone, recursion depth 1; add its
    /// miss shaders and hit groups.
    pub fn new(name: &'a str, ray_generation: &'a ShaderModule) -> Self {
        RayTracingPipelineDesc {
            name,
            ray_generation,
            miss: Vec::new(),
            hit_groups: Vec::new(),
            callable: Vec::new(),
            max_recursion_depth: 1,
            specialization: Specialization::new(),
        }
    }

    /// Adds a miss shader (the next miss index).
    pub fn miss(mut self, shader: &'a ShaderModule) -> Self {
        self.miss.push(shader);
        self
    }

    /// Adds a hit group (the next hit-group index).
    pub fn hit_group(mut self, group: HitGroup<'a>) -> Self {
        self.hit_groups.push(group);
        self
    }

    /// Adds a callable shader (the next callable index).
    pub fn callable(mut self, shader: &'a ShaderModule) -> Self {
        self.callable.push(shader);
        self
    }

    /// Sets how deep traces may nest.
    pub fn max_recursion_depth(mut self, depth: u32) -> Self {
        self.max_recursion_depth = depth;
        self
    }

    /// Sets the specialization constants.
    pub fn specialization(mut self, spec: Specialization) -> Self {
        self.specialization = spec;
        self
    }

    /// Every shader with the stage its slot expects, in the pipeline's
    /// stage order (ray generation, misses, hit groups' closest-hit,
    /// any-hit and intersection shaders, callables).
    fn slots(&self) -> Vec<(&'a ShaderModule, Stage)> {
        let mut slots = vec![(self.ray_generation, Stage::RayGeneration)];
        slots.extend(self.miss.iter().map(|m| (*m, Stage::Miss)));
        for g in &self.hit_groups {
            slots.extend(g.closest_hit.map(|m| (m, Stage::ClosestHit)));
            slots.extend(g.any_hit.map(|m| (m, Stage::AnyHit)));
            slots.extend(g.intersection.map(|m| (m, Stage::Intersection)));
        }
        slots.extend(self.callable.iter().map(|m| (*m, Stage::Callable)));
        slots
    }

    /// The shader groups over [`slots`](Self::slots)' stage indices.
    fn groups(&self) -> Vec<vk::RayTracingShaderGroupCreateInfoKHR<'static>> {
        let general = |i: u32| {
            vk::RayTracingShaderGroupCreateInfoKHR::default()
                .ty(vk::RayTracingShaderGroupTypeKHR::GENERAL)
                .general_shader(i)
                .closest_hit_shader(vk::SHADER_UNUSED_KHR)
                .any_hit_shader(vk::SHADER_UNUSED_KHR)
                .intersection_shader(vk::SHADER_UNUSED_KHR)
        };
        let mut next = 0u32;
        let mut take = |present: bool| {
            present.then(|| {
                next += 1;
                next - 1
            })
        };
        let mut groups = vec![general(take(true).unwrap_or(0))];
        for _ in &self.miss {
            groups.push(general(take(true).unwrap_or(0)));
        }
        for g in &self.hit_groups {
            let closest = take(g.closest_hit.is_some());
            let any = take(g.any_hit.is_some());
            let intersection = take(g.intersection.is_some());
            let ty = if intersection.is_some() {
                vk::RayTracingShaderGroupTypeKHR::PROCEDURAL_HIT_GROUP
            } else {
                vk::RayTracingShaderGroupTypeKHR::TRIANGLES_HIT_GROUP
            };
            let unused = vk::SHADER_UNUSED_KHR;
            groups.push(
                vk::RayTracingShaderGroupCreateInfoKHR::default()
                    .ty(ty)
                    .general_shader(unused)
                    .closest_hit_shader(closest.unwrap_or(unused))
                    .any_hit_shader(any.unwrap_or(unused))
                    .intersection_shader(intersection.unwrap_or(unused)),
            );
        }
        for _ in &self.callable {
            groups.push(general(take(true).unwrap_or(0)));
        }
        groups
    }
}

/// A ray-tracing pipeline, its layout derived from every stage, with its
/// shader binding table. Trace with
/// [`Dispatch::ray_tracing`](crate::graph::Dispatch::ray_tracing) in a graph or
/// [`Recorder::ray_tracing`](crate::commands::Recorder::ray_tracing).
pub struct RayTracingPipeline {
    shared: Arc<Shared>,
    /// The frame serial when it was made (see `context::frames`).
    born: u64,
    raw: vk::Pipeline,
    objects: LayoutObjects,
    resources: ResourceLayout,
    table: ShaderBindingTable,
    properties: RayTracingProperties,
    loader: ash::khr::ray_tracing_pipeline::Device,
    name: String,
}

impl std::fmt::Debug for RayTracingPipeline {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RayTracingPipeline")
            .field("name", &self.name)
            .field("resources", &self.resources)
            .field("table", &self.table.layout())
            .finish()
    }
}

impl RayTracingPipeline {
    /// Builds the pipeline and its shader binding table. Fails with a typed
    /// error when the device has no ray-tracing pipelines, a shader's stage
    /// is not its slot's, a shader reads shader-record data (the table
    /// holds group handles only), a hit group is empty, the recursion depth
    /// is past the device's, or the stages' declarations conflict.
    pub fn new(ctx: &Context, desc: &RayTracingPipelineDesc<'_>) -> Result<Self> {
        let name = desc.name;
        if !ctx.features().contains(Feature::RayTracingPipeline) {
            return Err(Error::MissingFeatures {
                device: ctx.device_info().name.clone(),
                missing: Feature::RayTracingPipeline.into(),
            });
        }
        let slots = desc.slots();
        for (shader, expected) in &slots {
            let r = shader.reflection();
            if r.stage != *expected {
                return Err(InterfaceError::WrongStage {
                    pipeline: name.to_string(),
                    shader: r.module.clone(),
                    found: r.stage,
                    expected: *expected,
                }
                .into());
            }
        }
        if let Some((shader, _)) = slots.iter().find(|(s, _)| s.declares_shader_record()) {
            return Err(Error::InvalidInput {
                what: format!(
                    "shader '{}' of ray-tracing pipeline '{name}'",
                    shader.reflection().module
                ),
                why: "it reads shader-record data (shaderRecordEXT), and Lanterna's binding \
                      table holds group handles only: pass the data in a storage buffer \
                      indexed by gl_InstanceCustomIndexEXT (or the hit group's index)"
                    .into(),
            });
        }
        if let Some(i) = desc.hit_groups.iter().position(|g| {
            g.closest_hit.is_none() && g.any_hit.is_none() && g.intersection.is_none()
        }) {
            return Err(Error::InvalidInput {
                what: format!("hit group {i} of ray-tracing pipeline '{name}'"),
                why: "it has no shader: give it a closest-hit or any-hit shader".into(),
            });
        }
        let properties = RayTracingProperties::of(ctx);
        let depth = desc.max_recursion_depth;
        if depth == 0 || depth > properties.max_recursion_depth {
            return Err(InterfaceError::RecursionDepth {
                pipeline: name.to_string(),
                depth,
                device: ctx.device_info().name.clone(),
                limit: properties.max_recursion_depth,
            }
            .into());
        }
        let reflections: Vec<_> = slots.iter().map(|(s, _)| s.reflection()).collect();
        let resources = ResourceLayout::merge(name, &reflections)?;
        super::limits::check(name, &resources, &ctx.shared.info.limits)?;
        let resolved = resolve(name, &desc.specialization, &reflections)?;
        let shared = ctx.shared.clone();
        let mut p = RayTracingPipeline {
            born: shared.born(),
            shared: shared.clone(),
            raw: vk::Pipeline::null(),
            objects: LayoutObjects::new(&shared, &resources)?,
            resources,
            table: ShaderBindingTable::empty(),
            properties,
            loader: loader(ctx),
            name: name.to_string(),
        };
        let entries: Vec<std::ffi::CString> = reflections
            .iter()
            .map(|r| std::ffi::CString::new(r.entry_point.as_str()).unwrap_or_default())
            .collect();
        let parts: Vec<_> = resolved.iter().map(|s| s.info_parts()).collect();
        let infos: Vec<vk::SpecializationInfo<'_>> = parts
            .iter()
            .map(|(e, d)| vk::SpecializationInfo::default().map_entries(e).data(d))
            .collect();
        let mut stages = Vec::with_capacity(slots.len());
        for (k, (shader, stage)) in slots.iter().enumerate() {
            let (module, with_info) = shader.raw_for(&resolved[k].values)?;
            let mut info = vk::PipelineShaderStageCreateInfo::default()
                .stage(stage.to_vk())
                .module(module)
                .name(&entries[k]);
            if with_info && !parts[k].0.is_empty() {
                info = info.specialization_info(&infos[k]);
            }
            stages.push(info);
        }
        let groups = desc.groups();
        let info = vk::RayTracingPipelineCreateInfoKHR::default()
            .stages(&stages)
            .groups(&groups)
            .max_pipeline_ray_recursion_depth(depth)
            .layout(p.objects.layout);
        let loader = &p.loader;
        // SAFETY: the modules and layout are live objects of this device,
        // the group indices index `stages` (built from the same slots).
        let result = unsafe {
            loader.create_ray_tracing_pipelines(
                vk::DeferredOperationKHR::null(),
                shared.pipeline_cache,
                &[info],
                None,
            )
        };
        p.raw = result
            .map_err(|(_, r)| r)
            .vk("vkCreateRayTracingPipelinesKHR")?[0];
        let counts = [
            1,
            desc.miss.len(),
            desc.hit_groups.len(),
            desc.callable.len(),
        ];
        p.table = ShaderBindingTable::new(ctx, &p.loader, name, p.raw, counts, &properties)?;
        Ok(p)
    }

    pub(crate) fn raw(&self) -> vk::Pipeline {
        self.raw
    }

    /// The pipeline's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The descriptor sets and push constants of its shaders.
    pub fn resources(&self) -> &ResourceLayout {
        &self.resources
    }

    /// Its shader binding table.
    pub fn binding_table(&self) -> &ShaderBindingTable {
        &self.table
    }

    /// The device's ray-tracing properties it was built under.
    pub fn properties(&self) -> RayTracingProperties {
        self.properties
    }

    pub(crate) fn loader(&self) -> &ash::khr::ray_tracing_pipeline::Device {
        &self.loader
    }

    /// Checks a trace of `size` rays against the device's limits: each
    /// dimension at most `maxComputeWorkGroupCount × maxComputeWorkGroupSize`,
    /// all of them at most `maxRayDispatchInvocationCount`.
    pub fn check_trace(&self, size: [u32; 3], device: &crate::context::DeviceInfo) -> Result<()> {
        let l = &device.limits;
        let max_size = [0, 1, 2].map(|k| {
            u64::from(l.max_compute_work_group_count[k])
                * u64::from(l.max_compute_work_group_size[k])
        });
        let rays: u128 = size.iter().map(|&n| u128::from(n)).product();
        let fits = size.iter().zip(max_size).all(|(&n, m)| u64::from(n) <= m);
        if fits && rays <= u128::from(self.properties.max_dispatch_invocations) {
            return Ok(());
        }
        Err(InterfaceError::TraceSize {
            pipeline: self.name.clone(),
            size,
            device: device.name.clone(),
            max_size,
            max_invocations: self.properties.max_dispatch_invocations,
        }
        .into())
    }
}

/// The ray-tracing pipeline entry points of `ctx`'s device.
pub(crate) fn loader(ctx: &Context) -> ash::khr::ray_tracing_pipeline::Device {
    ash::khr::ray_tracing_pipeline::Device::new(&ctx.shared.instance.instance, ctx.shared.device())
}

super::objects::layout_source!(RayTracingPipeline);

impl Drop for RayTracingPipeline {
    fn drop(&mut self) {
        super::objects::destroy_pipeline(&self.shared, self.born, self.raw);
    }
}
