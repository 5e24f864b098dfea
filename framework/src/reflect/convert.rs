//! Reflection through spirq, turned into Lanterna's own plain types.

use spirq::prelude::*;
use spirq::ty::{ScalarType, Type};

use super::types::{
    Descriptor, DescriptorKind, InterfaceVar, Member, PushConstants, Reflection, Scalar,
    ScalarKind, ShaderType, SpecConstant, Stage,
};

/// Reflects every entry point with spirq. The caller has run the structural
/// scan and catches panics.
pub(crate) fn reflect_with_spirq(words: &[u32], module: &str) -> Result<Vec<Reflection>, String> {
    let entry_points = ReflectConfig::new()
        .spv(words)
        // Every declared resource, used or not, as other reflectors
        // (spirv-cross) list them and as a pipeline layout needs them.
        .ref_all_rscs(true)
        .combine_img_samplers(true)
        .gen_unique_names(false)
        .reflect()
        .map_err(|e| e.to_string())?;
    let defaults = super::scan::spec_defaults(words);
    let functions = super::workgroup::entry_functions(words);
    entry_points
        .into_iter()
        .map(|ep| {
            let mut r = convert_entry_point(ep, module)?;
            for s in &mut r.spec_constants {
                s.default = defaults.get(&s.id).copied();
            }
            if r.stage == Stage::Compute {
                let function = functions
                    .iter()
                    .find(|(name, _)| *name == r.entry_point)
                    .map(|f| f.1);
                r.workgroup_size = super::workgroup::workgroup_size(words, function);
            }
            Ok(r)
        })
        .collect()
}

fn stage_of(model: spirq::spirv::ExecutionModel) -> Result<Stage, String> {
    use spirq::spirv::ExecutionModel as M;
    Ok(match model {
        M::Vertex => Stage::Vertex,
        M::TessellationControl => Stage::TessellationControl,
        M::TessellationEvaluation => Stage::TessellationEvaluation,
        M::Geometry => Stage::Geometry,
        M::Fragment => Stage::Fragment,
        M::GLCompute => Stage::Compute,
        M::TaskNV | M::TaskEXT => Stage::Task,
        M::MeshNV | M::MeshEXT => Stage::Mesh,
        M::RayGenerationNV => Stage::RayGeneration,
        M::IntersectionNV => Stage::Intersection,
        M::AnyHitNV => Stage::AnyHit,
        M::ClosestHitNV => Stage::ClosestHit,
        M::MissNV => Stage::Miss,
        M::CallableNV => Stage::Callable,
        M::Kernel => return Err("OpenCL kernels are not Vulkan shaders".to_string()),
    })
}

fn convert_entry_point(ep: EntryPoint, module: &str) -> Result<Reflection, String> {
    let stage = stage_of(ep.exec_model)?;
    let mut r = Reflection {
        module: module.to_string(),
        stage,
        entry_point: ep.name.clone(),
        inputs: Vec::new(),
        outputs: Vec::new(),
        descriptors: Vec::new(),
        push_constants: Vec::new(),
        spec_constants: Vec::new(),
        workgroup_size: None,
    };
    for var in ep.vars {
        match var {
            Variable::Input { name, location, ty } => r.inputs.push(InterfaceVar {
                location: location.loc(),
                component: location.comp(),
                name: non_empty(name),
                ty: convert_type(&ty),
            }),
            Variable::Output { name, location, ty } => r.outputs.push(InterfaceVar {
                location: location.loc(),
                component: location.comp(),
                name: non_empty(name),
                ty: convert_type(&ty),
            }),
            Variable::Descriptor {
                name,
                desc_bind,
                desc_ty,
                ty,
                nbind,
            } => {
                let block_name = match &ty {
                    Type::Struct(s) => s.name.clone().or_else(|| wrapped_name(s)),
                    _ => None,
                };
                let members = block_members(convert_type(&ty));
                let format = match &ty {
                    Type::StorageImage(s) => storage_format(s.fmt),
                    _ => None,
                };
                r.descriptors.push(Descriptor {
                    non_uniform: false,
                    format,
                    set: desc_bind.set(),
                    binding: desc_bind.bind(),
                    name: non_empty(name).or(non_empty(block_name)),
                    kind: convert_descriptor(&desc_ty),
                    count: nbind,
                    block_size: ty
                        .nbyte()
                        .and_then(|n| u32::try_from(n).ok())
                        .filter(|&n| n > 0),
                    members,
                });
            }
            Variable::PushConstant { name, ty } => {
                let (offset, end) = match &ty {
                    Type::Struct(s) => s.members.iter().fold((u32::MAX, 0u32), |(lo, hi), m| {
                        let off = m.offset.unwrap_or(0) as u32;
                        let size = m.ty.nbyte().unwrap_or(0) as u32;
                        (lo.min(off), hi.max(off.saturating_add(size)))
                    }),
                    _ => (0, 0),
                };
                let offset = if offset == u32::MAX { 0 } else { offset };
                let members = block_members(convert_type(&ty));
                let block_name = match &ty {
                    Type::Struct(s) => s.name.clone().or_else(|| wrapped_name(s)),
                    _ => None,
                };
                r.push_constants.push(PushConstants {
                    name: non_empty(name).or(non_empty(block_name)),
                    offset,
                    size: end.saturating_sub(offset),
                    members,
                });
            }
            Variable::SpecConstant { name, spec_id, ty } => r.spec_constants.push(SpecConstant {
                id: spec_id,
                name: non_empty(name),
                ty: convert_type(&ty),
                default: None,
            }),
        }
    }
    r.inputs.sort_by_key(|v| (v.location, v.component));
    r.outputs.sort_by_key(|v| (v.location, v.component));
    r.descriptors.sort_by_key(|d| (d.set, d.binding));
    r.spec_constants.sort_by_key(|s| s.id);
    r.spec_constants.dedup_by_key(|s| s.id);
    Ok(r)
}

/// The members of a block. naga wraps a block in an unnamed struct with
/// one unnamed member at offset 0; such a wrapper is looked through.
fn block_members(ty: ShaderType) -> Vec<Member> {
    match ty {
        ShaderType::Struct { name, mut members } => {
            let wrapped = name.is_none()
                && members.len() == 1
                && members[0].name.is_none()
                && members[0].offset.unwrap_or(0) == 0
                && matches!(members[0].ty, ShaderType::Struct { .. });
            if wrapped {
                block_members(members.remove(0).ty)
            } else {
                members
            }
        }
        _ => Vec::new(),
    }
}

fn non_empty(name: Option<String>) -> Option<String> {
    name.filter(|n| !n.is_empty())
}

fn convert_scalar(s: &ScalarType) -> Option<Scalar> {
    Some(match s {
        ScalarType::Integer { bits, is_signed } => Scalar {
            kind: if *is_signed {
                ScalarKind::SInt
            } else {
                ScalarKind::UInt
            },
            bits: *bits,
        },
        ScalarType::Float { bits } => Scalar {
            kind: ScalarKind::Float,
            bits: *bits,
        },
        ScalarType::Boolean => Scalar {
            kind: ScalarKind::Bool,
            bits: 32,
        },
        ScalarType::Void => return None,
    })
}

fn convert_type(ty: &Type) -> ShaderType {
    let opaque = || ShaderType::Opaque(ty.to_string());
    match ty {
        Type::Scalar(s) => convert_scalar(s)
            .map(ShaderType::Scalar)
            .unwrap_or_else(opaque),
        Type::Vector(v) => match convert_scalar(&v.scalar_ty) {
            Some(scalar) => ShaderType::Vector {
                scalar,
                count: v.nscalar,
            },
            None => opaque(),
        },
        Type::Matrix(m) => match convert_scalar(&m.vector_ty.scalar_ty) {
            Some(scalar) => ShaderType::Matrix {
                scalar,
                columns: m.nvector,
                rows: m.vector_ty.nscalar,
                stride: m.stride.map(|s| s as u32),
            },
            None => opaque(),
        },
        Type::Array(a) => ShaderType::Array {
            element: Box::new(convert_type(&a.element_ty)),
            count: a.nelement,
            stride: a.stride.map(|s| s as u32),
        },
        Type::Struct(s) => ShaderType::Struct {
            name: non_empty(s.name.clone()),
            members: s
                .members
                .iter()
                .map(|m| Member {
                    name: non_empty(m.name.clone()),
                    offset: m.offset.map(|o| o as u32),
                    ty: convert_type(&m.ty),
                })
                .collect(),
        },
        _ => opaque(),
    }
}

/// The Vulkan format of a storage image's declared SPIR-V format
/// (`None` for `Unknown`, written without one).
fn storage_format(f: spirq::spirv::ImageFormat) -> Option<ash::vk::Format> {
    use ash::vk::Format as V;
    use spirq::spirv::ImageFormat as I;
    Some(match f {
        I::Rgba32f => V::R32G32B32A32_SFLOAT,
        I::Rgba16f => V::R16G16B16A16_SFLOAT,
        I::R32f => V::R32_SFLOAT,
        I::Rgba8 => V::R8G8B8A8_UNORM,
        I::Rgba8Snorm => V::R8G8B8A8_SNORM,
        I::Rg32f => V::R32G32_SFLOAT,
        I::Rg16f => V::R16G16_SFLOAT,
        I::R11fG11fB10f => V::B10G11R11_UFLOAT_PACK32,
        I::R16f => V::R16_SFLOAT,
        I::Rgba16 => V::R16G16B16A16_UNORM,
        I::Rgb10A2 => V::A2B10G10R10_UNORM_PACK32,
        I::Rg16 => V::R16G16_UNORM,
        I::Rg8 => V::R8G8_UNORM,
        I::R16 => V::R16_UNORM,
        I::R8 => V::R8_UNORM,
        I::Rgba16Snorm => V::R16G16B16A16_SNORM,
        I::Rg16Snorm => V::R16G16_SNORM,
        I::Rg8Snorm => V::R8G8_SNORM,
        I::R16Snorm => V::R16_SNORM,
        I::R8Snorm => V::R8_SNORM,
        I::Rgba32i => V::R32G32B32A32_SINT,
        I::Rgba16i => V::R16G16B16A16_SINT,
        I::Rgba8i => V::R8G8B8A8_SINT,
        I::R32i => V::R32_SINT,
        I::Rg32i => V::R32G32_SINT,
        I::Rg16i => V::R16G16_SINT,
        I::Rg8i => V::R8G8_SINT,
        I::R16i => V::R16_SINT,
        I::R8i => V::R8_SINT,
        I::Rgba32ui => V::R32G32B32A32_UINT,
        I::Rgba16ui => V::R16G16B16A16_UINT,
        I::Rgba8ui => V::R8G8B8A8_UINT,
        I::R32ui => V::R32_UINT,
        I::Rgb10a2ui => V::A2B10G10R10_UINT_PACK32,
        I::Rg32ui => V::R32G32_UINT,
        I::Rg16ui => V::R16G16_UINT,
        I::Rg8ui => V::R8G8_UINT,
        I::R16ui => V::R16_UINT,
        I::R8ui => V::R8_UINT,
        I::R64ui => V::R64_UINT,
        I::R64i => V::R64_SINT,
        _ => return None,
    })
}

fn convert_descriptor(d: &DescriptorType) -> DescriptorKind {
    match d {
        DescriptorType::Sampler() => DescriptorKind::Sampler,
        DescriptorType::CombinedImageSampler() => DescriptorKind::CombinedImageSampler,
        DescriptorType::SampledImage() => DescriptorKind::SampledImage,
        DescriptorType::StorageImage(_) => DescriptorKind::StorageImage,
        DescriptorType::UniformTexelBuffer() => DescriptorKind::UniformTexelBuffer,
        DescriptorType::StorageTexelBuffer(_) => DescriptorKind::StorageTexelBuffer,
        DescriptorType::UniformBuffer() => DescriptorKind::UniformBuffer,
        DescriptorType::StorageBuffer(_) => DescriptorKind::StorageBuffer,
        DescriptorType::InputAttachment(_) => DescriptorKind::InputAttachment,
        DescriptorType::AccelStruct() => DescriptorKind::AccelerationStructure,
    }
}

/// The name of the one struct an unnamed block wraps: naga writes an
/// anonymous GLSL block (`uniform Tint { vec4 rgba; };`, no instance name)
/// as an unnamed `Block` struct around the named struct `Tint`, so the
/// block is known by `Tint`, as glslang's modules name it.
fn wrapped_name(s: &spirq::ty::StructType) -> Option<String> {
    match s.members.as_slice() {
        [only] if only.name.is_none() => match &only.ty {
            Type::Struct(inner) => inner.name.clone(),
            _ => None,
        },
        _ => None,
    }
}
