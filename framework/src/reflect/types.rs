//! The plain values reflection produces: shader types, interface variables,
//! descriptors, push constants and specialization constants.

use ash::vk;

pub use crate::stage::Stage;

/// The numeric kind of a scalar.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ScalarKind {
    /// IEEE float.
    Float,
    /// Two's complement signed integer.
    SInt,
    /// Unsigned integer.
    UInt,
    /// Boolean (never in an interface a host can see).
    Bool,
}

/// A scalar type: kind and width.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Scalar {
    /// Float, signed, unsigned or bool.
    pub kind: ScalarKind,
    /// Width in bits (8, 16, 32 or 64).
    pub bits: u32,
}

impl Scalar {
    /// A 32-bit float.
    pub const F32: Scalar = Scalar {
        kind: ScalarKind::Float,
        bits: 32,
    };

    /// The GLSL name: `float`, `double`, `int`, `uint`, `bool`, and
    /// `float16_t`, `int64_t`-style names for other widths.
    pub fn glsl_name(self) -> String {
        match (self.kind, self.bits) {
            (ScalarKind::Float, 32) => "float".into(),
            (ScalarKind::Float, 64) => "double".into(),
            (ScalarKind::SInt, 32) => "int".into(),
            (ScalarKind::UInt, 32) => "uint".into(),
            (ScalarKind::Bool, _) => "bool".into(),
            (ScalarKind::Float, b) => format!("float{b}_t"),
            (ScalarKind::SInt, b) => format!("int{b}_t"),
            (ScalarKind::UInt, b) => format!("uint{b}_t"),
        }
    }

    /// The GLSL vector prefix: `` for float, `d` double, `i` int, `u` uint,
    /// `b` bool; `None` for other widths.
    fn vector_prefix(self) -> Option<&'static str> {
        Some(match (self.kind, self.bits) {
            (ScalarKind::Float, 32) => "",
            (ScalarKind::Float, 64) => "d",
            (ScalarKind::SInt, 32) => "i",
            (ScalarKind::UInt, 32) => "u",
            (ScalarKind::Bool, _) => "b",
            _ => return None,
        })
    }

    /// Size in bytes.
    pub fn bytes(self) -> u32 {
        self.bits / 8
    }
}

/// A member of a block or struct.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Member {
    /// Its name, when the module kept names.
    pub name: Option<String>,
    /// Byte offset in the block (`None` in interface structs without layout).
    pub offset: Option<u32>,
    /// Its type.
    pub ty: ShaderType,
}

/// A type as reflection sees it.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum ShaderType {
    /// A scalar.
    Scalar(Scalar),
    /// A vector of `count` scalars.
    Vector {
        /// Component type.
        scalar: Scalar,
        /// 2, 3 or 4 (or more with extensions).
        count: u32,
    },
    /// A matrix of `columns` column vectors of `rows` scalars.
    Matrix {
        /// Component type.
        scalar: Scalar,
        /// Column count.
        columns: u32,
        /// Row count (components per column).
        rows: u32,
        /// Bytes between columns in a block, when laid out.
        stride: Option<u32>,
    },
    /// An array; `count` is `None` for a runtime-sized array.
    Array {
        /// Element type.
        element: Box<ShaderType>,
        /// Element count.
        count: Option<u32>,
        /// Bytes between elements in a block, when laid out.
        stride: Option<u32>,
    },
    /// A struct or block.
    Struct {
        /// Type name, when kept.
        name: Option<String>,
        /// Members in declaration order.
        members: Vec<Member>,
    },
    /// An opaque type (image, sampler, acceleration structure, pointer),
    /// described in words.
    Opaque(String),
}

impl ShaderType {
    /// The GLSL spelling: `float`, `vec3`, `ivec2`, `uvec4`, `dvec3`,
    /// `mat4`, `mat2x3`, `float[3]`, or the struct name.
    pub fn glsl_name(&self) -> String {
        match self {
            ShaderType::Scalar(s) => s.glsl_name(),
            ShaderType::Vector { scalar, count } => match scalar.vector_prefix() {
                Some(p) => format!("{p}vec{count}"),
                None => format!("{}vec{count}", scalar.glsl_name().trim_end_matches("_t")),
            },
            ShaderType::Matrix {
                scalar,
                columns,
                rows,
                ..
            } => {
                let p = if scalar.bits == 64 { "d" } else { "" };
                if columns == rows {
                    format!("{p}mat{columns}")
                } else {
                    format!("{p}mat{columns}x{rows}")
                }
            }
            ShaderType::Array { element, count, .. } => {
                // Arrays of arrays read outer-first in GLSL: float[2][3].
                let mut dims = String::new();
                let mut inner: &ShaderType = self;
                while let ShaderType::Array { element, count, .. } = inner {
                    match count {
                        Some(n) => dims.push_str(&format!("[{n}]")),
                        None => dims.push_str("[]"),
                    }
                    inner = element;
                }
                let _ = (element, count);
                format!("{}{dims}", inner.glsl_name())
            }
            ShaderType::Struct { name, .. } => name.clone().unwrap_or_else(|| "struct".into()),
            ShaderType::Opaque(what) => what.clone(),
        }
    }

    /// The scalar at the bottom of a scalar, vector, matrix or array type.
    pub fn scalar(&self) -> Option<Scalar> {
        match self {
            ShaderType::Scalar(s) => Some(*s),
            ShaderType::Vector { scalar, .. } | ShaderType::Matrix { scalar, .. } => Some(*scalar),
            ShaderType::Array { element, .. } => element.scalar(),
            _ => None,
        }
    }

    /// The per-location slots of this type as a vertex input: one entry per
    /// location it occupies, each the format and byte size of that slot.
    /// `dvec3` and `dvec4` take two locations (the second slot of a pair has
    /// size 0 and no format of its own); a `matCxR` takes C locations; an
    /// array of N takes N times its element's. `None` for types that cannot
    /// be vertex inputs.
    pub fn vertex_slots(&self) -> Option<Vec<Option<(vk::Format, u32)>>> {
        match self {
            ShaderType::Scalar(s) => slot(*s, 1),
            ShaderType::Vector { scalar, count } => slot(*scalar, *count),
            ShaderType::Matrix {
                scalar,
                columns,
                rows,
                ..
            } => {
                let column = slot(*scalar, *rows)?;
                Some((0..*columns).flat_map(|_| column.clone()).collect())
            }
            ShaderType::Array { element, count, .. } => {
                let one = element.vertex_slots()?;
                let n = (*count)?;
                // No device has this many vertex attributes: refused (None)
                // rather than collected (`vec4 a[0xFFFFFFFF]` took all memory).
                if (n as u64).saturating_mul(one.len() as u64) > MAX_INTERFACE_SLOTS as u64 {
                    return None;
                }
                Some((0..n).flat_map(|_| one.clone()).collect())
            }
            _ => None,
        }
    }

    /// How many interface locations the type occupies (see
    /// [`ShaderType::vertex_slots`]); 1 for structs' members summed.
    pub fn locations(&self) -> u32 {
        match self {
            ShaderType::Struct { members, .. } => members
                .iter()
                .fold(0u32, |n, m| n.saturating_add(m.ty.locations())),
            ShaderType::Array {
                element,
                count: Some(n),
                ..
            } => element.locations().saturating_mul(*n),
            other => other.vertex_slots().map(|s| s.len() as u32).unwrap_or(1),
        }
    }
}

/// One vector (or scalar) slot: its format and size, plus a padding entry
/// when it spills into a second location.
fn slot(scalar: Scalar, count: u32) -> Option<Vec<Option<(vk::Format, u32)>>> {
    let format = vertex_format(scalar, count)?;
    let size = scalar.bytes() * count;
    if size > 16 {
        Some(vec![Some((format, size)), None])
    } else {
        Some(vec![Some((format, size))])
    }
}

/// The most interface slots (locations) one shader input may take: far
/// more than any device's vertex attributes (Vulkan guarantees 16; most
/// give 32 or 64).
pub const MAX_INTERFACE_SLOTS: u32 = 1024;

/// The Vulkan format of a vertex attribute of `count` components of
/// `scalar`, as docs/lighting.md gives them.
pub fn vertex_format(scalar: Scalar, count: u32) -> Option<vk::Format> {
    use vk::Format as F;
    use ScalarKind::*;
    let table: [F; 4] = match (scalar.kind, scalar.bits) {
        (Float, 32) => [
            F::R32_SFLOAT,
            F::R32G32_SFLOAT,
            F::R32G32B32_SFLOAT,
            F::R32G32B32A32_SFLOAT,
        ],
        (SInt, 32) => [
            F::R32_SINT,
            F::R32G32_SINT,
            F::R32G32B32_SINT,
            F::R32G32B32A32_SINT,
        ],
        (UInt, 32) => [
            F::R32_UINT,
            F::R32G32_UINT,
            F::R32G32B32_UINT,
            F::R32G32B32A32_UINT,
        ],
        (Float, 64) => [
            F::R64_SFLOAT,
            F::R64G64_SFLOAT,
            F::R64G64B64_SFLOAT,
            F::R64G64B64A64_SFLOAT,
        ],
        (SInt, 64) => [
            F::R64_SINT,
            F::R64G64_SINT,
            F::R64G64B64_SINT,
            F::R64G64B64A64_SINT,
        ],
        (UInt, 64) => [
            F::R64_UINT,
            F::R64G64_UINT,
            F::R64G64B64_UINT,
            F::R64G64B64A64_UINT,
        ],
        (Float, 16) => [
            F::R16_SFLOAT,
            F::R16G16_SFLOAT,
            F::R16G16B16_SFLOAT,
            F::R16G16B16A16_SFLOAT,
        ],
        (SInt, 16) => [
            F::R16_SINT,
            F::R16G16_SINT,
            F::R16G16B16_SINT,
            F::R16G16B16A16_SINT,
        ],
        (UInt, 16) => [
            F::R16_UINT,
            F::R16G16_UINT,
            F::R16G16B16_UINT,
            F::R16G16B16A16_UINT,
        ],
        (SInt, 8) => [F::R8_SINT, F::R8G8_SINT, F::R8G8B8_SINT, F::R8G8B8A8_SINT],
        (UInt, 8) => [F::R8_UINT, F::R8G8_UINT, F::R8G8B8_UINT, F::R8G8B8A8_UINT],
        _ => return None,
    };
    table.get(count.checked_sub(1)? as usize).copied()
}

/// A shader input or output with a location.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct InterfaceVar {
    /// `layout(location = N)`.
    pub location: u32,
    /// `layout(component = N)`, 0 when not given.
    pub component: u32,
    /// The variable's name, when the module kept names.
    pub name: Option<String>,
    /// Its type.
    pub ty: ShaderType,
}

/// What kind of descriptor a binding is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DescriptorKind {
    /// A uniform buffer (`uniform Block { ... }`).
    UniformBuffer,
    /// A storage buffer (`buffer Block { ... }`).
    StorageBuffer,
    /// A combined image and sampler (`sampler2D`).
    CombinedImageSampler,
    /// A sampled image (`texture2D`).
    SampledImage,
    /// A storage image (`image2D`).
    StorageImage,
    /// A sampler (`sampler`).
    Sampler,
    /// A uniform texel buffer.
    UniformTexelBuffer,
    /// A storage texel buffer.
    StorageTexelBuffer,
    /// An input attachment (`subpassInput`).
    InputAttachment,
    /// A ray-tracing acceleration structure.
    AccelerationStructure,
    /// A uniform buffer bound with a dynamic offset. Reflection never
    /// reports it (SPIR-V cannot tell); a pipeline layout makes a uniform
    /// block dynamic when asked to
    /// ([`GraphicsPipelineDesc::dynamic_uniform`](crate::pipeline::GraphicsPipelineDesc::dynamic_uniform)).
    UniformBufferDynamic,
}

impl DescriptorKind {
    /// The Vulkan descriptor type.
    pub fn to_vk(self) -> vk::DescriptorType {
        use vk::DescriptorType as D;
        match self {
            DescriptorKind::UniformBuffer => D::UNIFORM_BUFFER,
            DescriptorKind::StorageBuffer => D::STORAGE_BUFFER,
            DescriptorKind::CombinedImageSampler => D::COMBINED_IMAGE_SAMPLER,
            DescriptorKind::SampledImage => D::SAMPLED_IMAGE,
            DescriptorKind::StorageImage => D::STORAGE_IMAGE,
            DescriptorKind::Sampler => D::SAMPLER,
            DescriptorKind::UniformTexelBuffer => D::UNIFORM_TEXEL_BUFFER,
            DescriptorKind::StorageTexelBuffer => D::STORAGE_TEXEL_BUFFER,
            DescriptorKind::InputAttachment => D::INPUT_ATTACHMENT,
            DescriptorKind::AccelerationStructure => D::ACCELERATION_STRUCTURE_KHR,
            DescriptorKind::UniformBufferDynamic => D::UNIFORM_BUFFER_DYNAMIC,
        }
    }

    /// The snake-case name used in messages and JSON.
    pub fn name(self) -> &'static str {
        match self {
            DescriptorKind::UniformBuffer => "uniform_buffer",
            DescriptorKind::StorageBuffer => "storage_buffer",
            DescriptorKind::CombinedImageSampler => "combined_image_sampler",
            DescriptorKind::SampledImage => "sampled_image",
            DescriptorKind::StorageImage => "storage_image",
            DescriptorKind::Sampler => "sampler",
            DescriptorKind::UniformTexelBuffer => "uniform_texel_buffer",
            DescriptorKind::StorageTexelBuffer => "storage_texel_buffer",
            DescriptorKind::InputAttachment => "input_attachment",
            DescriptorKind::AccelerationStructure => "acceleration_structure",
            DescriptorKind::UniformBufferDynamic => "uniform_buffer_dynamic",
        }
    }
}

/// A descriptor binding a shader declares.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Descriptor {
    /// `layout(set = N)`.
    pub set: u32,
    /// `layout(binding = N)`.
    pub binding: u32,
    /// The variable's name, or the block's type name when the variable has
    /// none (`uniform UBO { ... };` is found as `UBO`).
    pub name: Option<String>,
    /// Descriptor type.
    pub kind: DescriptorKind,
    /// Array count; 0 for a runtime-sized (bindless) array.
    pub count: u32,
    /// Block size in bytes, for buffers whose size is known.
    pub block_size: Option<u32>,
    /// Block members with their offsets, for buffers.
    pub members: Vec<Member>,
    /// Whether the shader indexes the array non-uniformly
    /// (`nonuniformEXT`): each invocation may pick another element.
    pub non_uniform: bool,
    /// A storage image's declared format (`layout(rgba8)`), if it declares
    /// one (`None`: written without a format).
    pub format: Option<ash::vk::Format>,
}

/// A push-constant block.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct PushConstants {
    /// The block's name.
    pub name: Option<String>,
    /// Offset of its first member.
    pub offset: u32,
    /// Bytes from `offset` to the end of its last member.
    pub size: u32,
    /// Its members.
    pub members: Vec<Member>,
}

/// A specialization constant.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct SpecConstant {
    /// `layout(constant_id = N)`.
    pub id: u32,
    /// Its name, when kept.
    pub name: Option<String>,
    /// Its type.
    pub ty: ShaderType,
    /// The value the module gives it (used when a pipeline sets none).
    pub default: Option<SpecValue>,
}

/// The value of a specialization constant: a scalar of one of the types
/// SPIR-V allows (`bool`, 32- and 64-bit integers and floats).
#[derive(Debug, Clone, Copy)]
pub enum SpecValue {
    /// `bool` (a `VkBool32` in the specialization data).
    Bool(bool),
    /// `int`.
    I32(i32),
    /// `uint`.
    U32(u32),
    /// `float`.
    F32(f32),
    /// `int64_t`.
    I64(i64),
    /// `uint64_t`.
    U64(u64),
    /// `double`.
    F64(f64),
}

impl SpecValue {
    /// The scalar type this value has.
    pub fn scalar(self) -> Scalar {
        let (kind, bits) = match self {
            SpecValue::Bool(_) => (ScalarKind::Bool, 32),
            SpecValue::I32(_) => (ScalarKind::SInt, 32),
            SpecValue::U32(_) => (ScalarKind::UInt, 32),
            SpecValue::F32(_) => (ScalarKind::Float, 32),
            SpecValue::I64(_) => (ScalarKind::SInt, 64),
            SpecValue::U64(_) => (ScalarKind::UInt, 64),
            SpecValue::F64(_) => (ScalarKind::Float, 64),
        };
        Scalar { kind, bits }
    }

    /// Its GLSL type name (`bool`, `int`, `uint`, `float`, `int64_t`,
    /// `uint64_t`, `double`).
    pub fn type_name(self) -> String {
        self.scalar().glsl_name()
    }

    /// The bytes the specialization data holds for it (4 or 8, little
    /// endian as the host; a bool is a `VkBool32`).
    pub fn to_bytes(self) -> Vec<u8> {
        match self {
            SpecValue::Bool(b) => (b as u32).to_ne_bytes().to_vec(),
            SpecValue::I32(v) => v.to_ne_bytes().to_vec(),
            SpecValue::U32(v) => v.to_ne_bytes().to_vec(),
            SpecValue::F32(v) => v.to_ne_bytes().to_vec(),
            SpecValue::I64(v) => v.to_ne_bytes().to_vec(),
            SpecValue::U64(v) => v.to_ne_bytes().to_vec(),
            SpecValue::F64(v) => v.to_ne_bytes().to_vec(),
        }
    }

    /// The value's bits, zero-extended (what equality and hashing compare).
    pub fn bits(self) -> u64 {
        match self {
            SpecValue::Bool(b) => b as u64,
            SpecValue::I32(v) => v as u32 as u64,
            SpecValue::U32(v) => v as u64,
            SpecValue::F32(v) => v.to_bits() as u64,
            SpecValue::I64(v) => v as u64,
            SpecValue::U64(v) => v,
            SpecValue::F64(v) => v.to_bits(),
        }
    }
}

impl PartialEq for SpecValue {
    fn eq(&self, other: &Self) -> bool {
        self.scalar() == other.scalar() && self.bits() == other.bits()
    }
}

impl Eq for SpecValue {}

impl std::hash::Hash for SpecValue {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.scalar().hash(state);
        self.bits().hash(state);
    }
}

impl std::fmt::Display for SpecValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SpecValue::Bool(v) => write!(f, "{v}"),
            SpecValue::I32(v) => write!(f, "{v}"),
            SpecValue::U32(v) => write!(f, "{v}u"),
            SpecValue::F32(v) => write!(f, "{v:?}"),
            SpecValue::I64(v) => write!(f, "{v}l"),
            SpecValue::U64(v) => write!(f, "{v}ul"),
            SpecValue::F64(v) => write!(f, "{v:?}lf"),
        }
    }
}

macro_rules! spec_from {
    ($($t:ty => $v:ident),*) => {$(
        impl From<$t> for SpecValue {
            fn from(v: $t) -> Self {
                SpecValue::$v(v)
            }
        }
    )*};
}
spec_from!(bool => Bool, i32 => I32, u32 => U32, f32 => F32, i64 => I64, u64 => U64, f64 => F64);

/// Everything reflection learns about one entry point of a module.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Reflection {
    /// The module's name as given to reflection (its file, usually).
    pub module: String,
    /// The entry point's stage.
    pub stage: Stage,
    /// The entry point's name (usually `main`).
    pub entry_point: String,
    /// Input variables with locations (built-ins excluded), by location.
    pub inputs: Vec<InterfaceVar>,
    /// Output variables with locations (built-ins excluded), by location;
    /// for a fragment shader, its color outputs.
    pub outputs: Vec<InterfaceVar>,
    /// Descriptor bindings, by set and binding.
    pub descriptors: Vec<Descriptor>,
    /// Push-constant blocks.
    pub push_constants: Vec<PushConstants>,
    /// Specialization constants, by id.
    pub spec_constants: Vec<SpecConstant>,
    /// A compute entry point's workgroup size (`None` for other stages).
    pub workgroup_size: Option<super::WorkgroupSize>,
}

impl Reflection {
    /// The descriptor named `name` (variable name, or block type name).
    pub fn descriptor(&self, name: &str) -> Option<&Descriptor> {
        self.descriptors
            .iter()
            .find(|d| d.name.as_deref() == Some(name))
    }
}
