//! The descriptor set and the graphics pipeline of the baseline: the same
//! layout Lanterna derives by reflection, written out by hand.

use std::ffi::CStr;

use ash::vk;

use crate::gpu::{vkr, R};

/// The objects the baseline's frame binds.
pub(crate) struct Objects {
    pub sampler: vk::Sampler,
    pub set_layout: vk::DescriptorSetLayout,
    pub layout: vk::PipelineLayout,
    pub pool: vk::DescriptorPool,
    pub set: vk::DescriptorSet,
    pub vs: vk::ShaderModule,
    pub fs: vk::ShaderModule,
    pub pipeline: vk::Pipeline,
}

impl Objects {
    /// Creates everything and writes the set: scene and material uniform
    /// buffers, the black cube, the sampler.
    pub(crate) fn new(
        d: &ash::Device,
        sceneb: vk::Buffer,
        matb: vk::Buffer,
        cube_view: vk::ImageView,
        (vs_words, fs_words): (&[u32], &[u32]),
        specialized: bool,
    ) -> R<Self> {
        // SAFETY: plain Vulkan creation calls with create infos that outlive
        // them; the handles are destroyed by `destroy` after the device idles.
        unsafe {
            let sampler = d
                .create_sampler(
                    &vk::SamplerCreateInfo::default()
                        .mag_filter(vk::Filter::LINEAR)
                        .min_filter(vk::Filter::LINEAR)
                        .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
                        .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
                        .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE),
                    None,
                )
                .map_err(vkr("vkCreateSampler"))?;
            let stage = |s| {
                vk::DescriptorSetLayoutBinding::default()
                    .descriptor_count(1)
                    .stage_flags(s)
            };
            let bindings = [
                stage(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT)
                    .binding(0)
                    .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER),
                stage(vk::ShaderStageFlags::FRAGMENT)
                    .binding(1)
                    .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER),
                stage(vk::ShaderStageFlags::FRAGMENT)
                    .binding(2)
                    .descriptor_type(vk::DescriptorType::SAMPLED_IMAGE),
                stage(vk::ShaderStageFlags::FRAGMENT)
                    .binding(3)
                    .descriptor_type(vk::DescriptorType::SAMPLER),
            ];
            let set_layout = d
                .create_descriptor_set_layout(
                    &vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings),
                    None,
                )
                .map_err(vkr("vkCreateDescriptorSetLayout"))?;
            let layouts = [set_layout];
            let layout = d
                .create_pipeline_layout(
                    &vk::PipelineLayoutCreateInfo::default().set_layouts(&layouts),
                    None,
                )
                .map_err(vkr("vkCreatePipelineLayout"))?;
            let sizes = [
                vk::DescriptorPoolSize {
                    ty: vk::DescriptorType::UNIFORM_BUFFER,
                    descriptor_count: 2,
                },
                vk::DescriptorPoolSize {
                    ty: vk::DescriptorType::SAMPLED_IMAGE,
                    descriptor_count: 1,
                },
                vk::DescriptorPoolSize {
                    ty: vk::DescriptorType::SAMPLER,
                    descriptor_count: 1,
                },
            ];
            let pool = d
                .create_descriptor_pool(
                    &vk::DescriptorPoolCreateInfo::default()
                        .max_sets(1)
                        .pool_sizes(&sizes),
                    None,
                )
                .map_err(vkr("vkCreateDescriptorPool"))?;
            let set = d
                .allocate_descriptor_sets(
                    &vk::DescriptorSetAllocateInfo::default()
                        .descriptor_pool(pool)
                        .set_layouts(&layouts),
                )
                .map_err(vkr("vkAllocateDescriptorSets"))?[0];
            let scene_info = [vk::DescriptorBufferInfo {
                buffer: sceneb,
                offset: 0,
                range: vk::WHOLE_SIZE,
            }];
            let mat_info = [vk::DescriptorBufferInfo {
                buffer: matb,
                offset: 0,
                range: vk::WHOLE_SIZE,
            }];
            let cube_info = [vk::DescriptorImageInfo {
                sampler: vk::Sampler::null(),
                image_view: cube_view,
                image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            }];
            let sampler_info = [vk::DescriptorImageInfo {
                sampler,
                image_view: vk::ImageView::null(),
                image_layout: vk::ImageLayout::UNDEFINED,
            }];
            let writes = [
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(0)
                    .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                    .buffer_info(&scene_info),
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(1)
                    .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                    .buffer_info(&mat_info),
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(2)
                    .descriptor_type(vk::DescriptorType::SAMPLED_IMAGE)
                    .image_info(&cube_info),
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(3)
                    .descriptor_type(vk::DescriptorType::SAMPLER)
                    .image_info(&sampler_info),
            ];
            d.update_descriptor_sets(&writes, &[]);

            let vs = d
                .create_shader_module(&vk::ShaderModuleCreateInfo::default().code(vs_words), None)
                .map_err(vkr("vkCreateShaderModule"))?;
            let fs = d
                .create_shader_module(&vk::ShaderModuleCreateInfo::default().code(fs_words), None)
                .map_err(vkr("vkCreateShaderModule"))?;
            let main: &CStr = c"main";
            let stages = [
                vk::PipelineShaderStageCreateInfo::default()
                    .stage(vk::ShaderStageFlags::VERTEX)
                    .module(vs)
                    .name(main),
                vk::PipelineShaderStageCreateInfo::default()
                    .stage(vk::ShaderStageFlags::FRAGMENT)
                    .module(fs)
                    .name(main),
            ];
            let vbind = [
                vk::VertexInputBindingDescription {
                    binding: 0,
                    stride: 32,
                    input_rate: vk::VertexInputRate::VERTEX,
                },
                vk::VertexInputBindingDescription {
                    binding: 1,
                    stride: 32,
                    input_rate: vk::VertexInputRate::INSTANCE,
                },
            ];
            let vattr = [
                vk::VertexInputAttributeDescription {
                    location: 0,
                    binding: 0,
                    format: vk::Format::R32G32B32_SFLOAT,
                    offset: 0,
                },
                vk::VertexInputAttributeDescription {
                    location: 1,
                    binding: 0,
                    format: vk::Format::R32G32B32_SFLOAT,
                    offset: 12,
                },
                vk::VertexInputAttributeDescription {
                    location: 2,
                    binding: 0,
                    format: vk::Format::R32G32_SFLOAT,
                    offset: 24,
                },
                vk::VertexInputAttributeDescription {
                    location: 3,
                    binding: 1,
                    format: vk::Format::R32G32B32_SFLOAT,
                    offset: 0,
                },
                vk::VertexInputAttributeDescription {
                    location: 4,
                    binding: 1,
                    format: vk::Format::R32_SFLOAT,
                    offset: 12,
                },
                vk::VertexInputAttributeDescription {
                    location: 5,
                    binding: 1,
                    format: vk::Format::R32G32B32A32_SFLOAT,
                    offset: 16,
                },
            ];
            // Only the inputs the vertex shader declares: the specialized
            // one reads no uv, scale or rotation (locations 2, 4, 5).
            let vattr: Vec<_> = vattr
                .into_iter()
                .filter(|a| !specialized || [0, 1, 3].contains(&a.location))
                .collect();
            let vinput = vk::PipelineVertexInputStateCreateInfo::default()
                .vertex_binding_descriptions(&vbind)
                .vertex_attribute_descriptions(&vattr);
            let pipeline = graphics_pipeline(d, &stages, &vinput, layout, vk::CullModeFlags::BACK)?;
            Ok(Objects {
                sampler,
                set_layout,
                layout,
                pool,
                set,
                vs,
                fs,
                pipeline,
            })
        }
    }

    /// Destroys everything; the device must be idle.
    pub(crate) fn destroy(&self, d: &ash::Device) {
        // SAFETY: the caller has waited for the device; nothing uses these.
        unsafe {
            d.destroy_pipeline(self.pipeline, None);
            d.destroy_shader_module(self.vs, None);
            d.destroy_shader_module(self.fs, None);
            d.destroy_descriptor_pool(self.pool, None);
            d.destroy_pipeline_layout(self.layout, None);
            d.destroy_descriptor_set_layout(self.set_layout, None);
            d.destroy_sampler(self.sampler, None);
        }
    }
}

/// The lit-spheres and many-draws pipeline state: triangle lists, depth
/// test LESS with writes, one RGBA8 attachment and D32 depth (dynamic
/// rendering), dynamic viewport and scissor.
pub(crate) fn graphics_pipeline(
    d: &ash::Device,
    stages: &[vk::PipelineShaderStageCreateInfo<'_>],
    vinput: &vk::PipelineVertexInputStateCreateInfo<'_>,
    layout: vk::PipelineLayout,
    cull: vk::CullModeFlags,
) -> R<vk::Pipeline> {
    let ia = vk::PipelineInputAssemblyStateCreateInfo::default()
        .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let vp = vk::PipelineViewportStateCreateInfo::default()
        .viewport_count(1)
        .scissor_count(1);
    let rs = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(cull)
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0);
    let ms = vk::PipelineMultisampleStateCreateInfo::default()
        .rasterization_samples(vk::SampleCountFlags::TYPE_1);
    let ds = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(true)
        .depth_write_enable(true)
        .depth_compare_op(vk::CompareOp::LESS);
    let att = [vk::PipelineColorBlendAttachmentState::default()
        .color_write_mask(vk::ColorComponentFlags::RGBA)];
    let cb = vk::PipelineColorBlendStateCreateInfo::default().attachments(&att);
    let dyn_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dyn_states);
    let formats = [vk::Format::R8G8B8A8_UNORM];
    let mut rendering = vk::PipelineRenderingCreateInfo::default()
        .color_attachment_formats(&formats)
        .depth_attachment_format(vk::Format::D32_SFLOAT);
    let info = vk::GraphicsPipelineCreateInfo::default()
        .stages(stages)
        .vertex_input_state(vinput)
        .input_assembly_state(&ia)
        .viewport_state(&vp)
        .rasterization_state(&rs)
        .multisample_state(&ms)
        .depth_stencil_state(&ds)
        .color_blend_state(&cb)
        .dynamic_state(&dynamic)
        .layout(layout)
        .push_next(&mut rendering);
    // SAFETY: the create info and everything it points to outlive the
    // call; the shader modules and layout are live.
    unsafe { d.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None) }
        .map_err(|(_, e)| format!("vkCreateGraphicsPipelines: {e:?}"))
        .map(|p| p[0])
}
