//! Compute pipelines built from reflection.

use std::sync::Arc;

use ash::vk;

use super::layout::ResourceLayout;
use super::objects::LayoutObjects;
use super::specialize::{resolve, Specialization};
use crate::context::{Context, Shared};
use crate::error::{InterfaceError, Result, VkContext};
use crate::shader::{ShaderModule, Stage};

/// A compute pipeline; its layout is derived from the shader.
pub struct ComputePipeline {
    shared: Arc<Shared>,
    /// The frame serial when it was made (see `context::frames`).
    born: u64,
    raw: vk::Pipeline,
    objects: LayoutObjects,
    resources: ResourceLayout,
    name: String,
    workgroup: [u32; 3],
}

impl std::fmt::Debug for ComputePipeline {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ComputePipeline")
            .field("name", &self.name)
            .field("resources", &self.resources)
            .finish()
    }
}

impl ComputePipeline {
    /// Builds a compute pipeline from `shader` (its first entry point).
    pub fn new(ctx: &Context, name: &str, shader: &ShaderModule) -> Result<Self> {
        Self::specialized(ctx, name, shader, &Specialization::new())
    }

    /// Builds a compute pipeline from `shader` with its specialization
    /// constants set by `spec` (by name or constant_id, checked against the
    /// shader: see [`SpecializeError`](super::SpecializeError)).
    pub fn specialized(
        ctx: &Context,
        name: &str,
        shader: &ShaderModule,
        spec: &Specialization,
    ) -> Result<Self> {
        let r = shader.reflection();
        if r.stage != Stage::Compute {
            return Err(InterfaceError::WrongStage {
                pipeline: name.to_string(),
                shader: r.module.clone(),
                found: r.stage,
                expected: Stage::Compute,
            }
            .into());
        }
        let located = (r.inputs.iter().map(|v| ("input", v)))
            .chain(r.outputs.iter().map(|v| ("output", v)))
            .next();
        if let Some((direction, v)) = located {
            return Err(InterfaceError::ComputeInterface {
                pipeline: name.to_string(),
                shader: r.module.clone(),
                direction,
                location: v.location,
                name: v.name.clone(),
            }
            .into());
        }
        let resources = ResourceLayout::merge(name, &[r])?;
        let resolved = resolve(name, spec, &[r])?.pop().unwrap_or_default();
        let workgroup = r.workgroup_size.map_or([1, 1, 1], |w| {
            let mut size = w.size;
            for (s, id) in size.iter_mut().zip(w.spec_ids) {
                let value = resolved.values.iter().find(|(i, _)| Some(*i) == id);
                match value.map(|v| v.1) {
                    Some(crate::reflect::SpecValue::U32(v)) => *s = v,
                    Some(crate::reflect::SpecValue::I32(v)) => *s = u32::try_from(v).unwrap_or(0),
                    _ => {}
                }
            }
            size
        });
        let limits = &ctx.shared.info.limits;
        let (max_size, max_invocations) = (
            limits.max_compute_work_group_size,
            limits.max_compute_work_group_invocations,
        );
        let invocations = workgroup.iter().map(|&n| n as u64).product::<u64>();
        if workgroup
            .iter()
            .zip(max_size)
            .any(|(&n, max)| n == 0 || n > max)
            || invocations > max_invocations as u64
        {
            return Err(InterfaceError::WorkgroupSize {
                pipeline: name.to_string(),
                shader: r.module.clone(),
                size: workgroup,
                device: ctx.shared.info.name.clone(),
                max_size,
                max_invocations,
            }
            .into());
        }
        let (entries, data) = resolved.info_parts();
        let info = vk::SpecializationInfo::default()
            .map_entries(&entries)
            .data(&data);
        let shared = ctx.shared.clone();
        super::limits::check(name, &resources, &shared.info.limits)?;
        let mut p = ComputePipeline {
            born: shared.born(),
            shared: shared.clone(),
            raw: vk::Pipeline::null(),
            objects: LayoutObjects::new(&shared, &resources)?,
            resources,
            name: name.to_string(),
            workgroup,
        };
        let entry = std::ffi::CString::new(r.entry_point.as_str()).unwrap_or_default();
        let (module, with_info) = shader.raw_for(&resolved.values)?;
        let mut stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(module)
            .name(&entry);
        if with_info && !entries.is_empty() {
            stage = stage.specialization_info(&info);
        }
        let info = vk::ComputePipelineCreateInfo::default()
            .stage(stage)
            .layout(p.objects.layout);
        // SAFETY: the module and layout are live objects of this device.
        let result = unsafe {
            shared
                .device()
                .create_compute_pipelines(shared.pipeline_cache, &[info], None)
        };
        // One create info, so on failure nothing was made.
        p.raw = result.map_err(|(_, r)| r).vk("vkCreateComputePipelines")?[0];
        Ok(p)
    }

    pub(crate) fn raw(&self) -> vk::Pipeline {
        self.raw
    }

    /// The pipeline's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The shader's workgroup size (`local_size_x/y/z`), with its
    /// specialization constants applied; `[1, 1, 1]` when it declares none.
    pub fn workgroup_size(&self) -> [u32; 3] {
        self.workgroup
    }

    /// The descriptor sets and push constants of its shader.
    pub fn resources(&self) -> &ResourceLayout {
        &self.resources
    }
}

super::objects::layout_source!(ComputePipeline);

impl Drop for ComputePipeline {
    fn drop(&mut self) {
        super::objects::destroy_pipeline(&self.shared, self.born, self.raw);
    }
}
