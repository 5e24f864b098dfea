//! Vertex input state derived from reflection, compared field by field with
//! the exact Vulkan descriptions; and every error the derivation reports.
//! No device: shaders are compiled by naga and reflected on the CPU.

use lanterna::reflect::{reflect_entry, InterfaceVar, Reflection, Scalar, ScalarKind, ShaderType};
use lanterna::vertex::{Vertex, VertexBinding, VertexLayout};
use lanterna::{vk, Stage};
use lanterna::{Misfit, VertexLayoutError};
use lanterna_shaders::{compile_glsl, ShaderStage};

fn vertex_shader(inputs: &str) -> Reflection {
    let source = format!("#version 450\n{inputs}\nvoid main() {{ gl_Position = vec4(0.0); }}\n");
    let words = compile_glsl(&source, ShaderStage::Vertex, "test.vert").unwrap();
    reflect_entry(&words, "test.vert").unwrap()
}

fn attr(
    location: u32,
    binding: u32,
    format: vk::Format,
    offset: u32,
) -> (u32, u32, vk::Format, u32) {
    (location, binding, format, offset)
}

fn attrs(layout: &VertexLayout) -> Vec<(u32, u32, vk::Format, u32)> {
    layout
        .attributes
        .iter()
        .map(|a| (a.location, a.binding, a.format, a.offset))
        .collect()
}

fn bindings(layout: &VertexLayout) -> Vec<(u32, u32, vk::VertexInputRate)> {
    layout
        .bindings
        .iter()
        .map(|b| (b.binding, b.stride, b.input_rate))
        .collect()
}

const PNTU: &str = "layout(location = 0) in vec3 inPosition;\nlayout(location = 1) in vec3 inNormal;\nlayout(location = 2) in vec4 inTangent;\nlayout(location = 3) in vec2 inUV;";

/// The SPEC's example: with glam, this struct is 64 bytes with `tangent` at
/// offset 32 (glam's Vec4 is 16-byte aligned).
#[derive(Clone, Copy, Vertex)]
#[repr(C)]
struct GlamVertex {
    position: lanterna::glam::Vec3,
    normal: lanterna::glam::Vec3,
    tangent: lanterna::glam::Vec4,
    uv: lanterna::glam::Vec2,
}

#[test]
fn the_specs_glam_vertex_is_64_bytes_with_tangent_at_32() {
    assert_eq!(std::mem::size_of::<GlamVertex>(), 64);
    let layout = VertexLayout::derive(
        &vertex_shader(PNTU),
        &[VertexBinding::per_vertex::<GlamVertex>(0)],
    )
    .unwrap();
    assert_eq!(
        bindings(&layout),
        vec![(0, 64, vk::VertexInputRate::VERTEX)]
    );
    assert_eq!(
        attrs(&layout),
        vec![
            attr(0, 0, vk::Format::R32G32B32_SFLOAT, 0),
            attr(1, 0, vk::Format::R32G32B32_SFLOAT, 12),
            attr(2, 0, vk::Format::R32G32B32A32_SFLOAT, 32),
            attr(3, 0, vk::Format::R32G32_SFLOAT, 48),
        ]
    );
}

#[test]
fn without_a_rust_type_inputs_are_packed_in_location_order() {
    // The C++ course's 48-byte layout: tangent at 24.
    let layout = VertexLayout::packed(&vertex_shader(PNTU)).unwrap();
    assert_eq!(
        bindings(&layout),
        vec![(0, 48, vk::VertexInputRate::VERTEX)]
    );
    assert_eq!(
        attrs(&layout),
        vec![
            attr(0, 0, vk::Format::R32G32B32_SFLOAT, 0),
            attr(1, 0, vk::Format::R32G32B32_SFLOAT, 12),
            attr(2, 0, vk::Format::R32G32B32A32_SFLOAT, 24),
            attr(3, 0, vk::Format::R32G32_SFLOAT, 40),
        ]
    );
}

#[test]
fn integer_inputs_get_integer_formats() {
    let r = vertex_shader(
        "layout(location = 0) in float a;\nlayout(location = 1) in ivec2 b;\nlayout(location = 2) in uvec4 c;\nlayout(location = 3) in int d;\nlayout(location = 4) in uint e;",
    );
    let layout = VertexLayout::packed(&r).unwrap();
    assert_eq!(
        attrs(&layout),
        vec![
            attr(0, 0, vk::Format::R32_SFLOAT, 0),
            attr(1, 0, vk::Format::R32G32_SINT, 4),
            attr(2, 0, vk::Format::R32G32B32A32_UINT, 12),
            attr(3, 0, vk::Format::R32_SINT, 28),
            attr(4, 0, vk::Format::R32_UINT, 32),
        ]
    );
    assert_eq!(layout.bindings[0].stride, 36);
}

fn var(location: u32, ty: ShaderType) -> InterfaceVar {
    InterfaceVar {
        location,
        component: 0,
        name: None,
        ty,
    }
}

const F64: Scalar = Scalar {
    kind: ScalarKind::Float,
    bits: 64,
};

/// Types naga's GLSL front end cannot declare as inputs (`in mat4`,
/// `in dvec3`), reflected as glslang would emit them.
#[test]
fn doubles_matrices_and_arrays_span_locations() {
    let r = Reflection {
        module: "handmade.vert".into(),
        stage: Stage::Vertex,
        entry_point: "main".into(),
        inputs: vec![
            var(
                0,
                ShaderType::Vector {
                    scalar: F64,
                    count: 3,
                },
            ),
            var(
                2,
                ShaderType::Vector {
                    scalar: F64,
                    count: 2,
                },
            ),
            var(
                3,
                ShaderType::Matrix {
                    scalar: Scalar::F32,
                    columns: 4,
                    rows: 4,
                    stride: None,
                },
            ),
            var(
                7,
                ShaderType::Array {
                    element: Box::new(ShaderType::Scalar(Scalar::F32)),
                    count: Some(3),
                    stride: None,
                },
            ),
        ],
        outputs: vec![],
        descriptors: vec![],
        push_constants: vec![],
        spec_constants: vec![],
        workgroup_size: None,
    };
    assert_eq!(r.inputs[0].ty.glsl_name(), "dvec3");
    assert_eq!(r.inputs[2].ty.glsl_name(), "mat4");
    assert_eq!(r.inputs[3].ty.glsl_name(), "float[3]");
    let layout = VertexLayout::packed(&r).unwrap();
    assert_eq!(
        attrs(&layout),
        vec![
            attr(0, 0, vk::Format::R64G64B64_SFLOAT, 0), // dvec3: locations 0 and 1
            attr(2, 0, vk::Format::R64G64_SFLOAT, 24),
            attr(3, 0, vk::Format::R32G32B32A32_SFLOAT, 40), // mat4: 3..=6
            attr(4, 0, vk::Format::R32G32B32A32_SFLOAT, 56),
            attr(5, 0, vk::Format::R32G32B32A32_SFLOAT, 72),
            attr(6, 0, vk::Format::R32G32B32A32_SFLOAT, 88),
            attr(7, 0, vk::Format::R32_SFLOAT, 104), // float[3]: 7..=9
            attr(8, 0, vk::Format::R32_SFLOAT, 108),
            attr(9, 0, vk::Format::R32_SFLOAT, 112),
        ]
    );
    assert_eq!(layout.bindings[0].stride, 116);

    #[derive(Clone, Copy, Vertex)]
    #[repr(C)]
    struct Wide {
        #[vertex(location = 0)]
        a: lanterna::glam::DVec3,
        #[vertex(location = 2)]
        b: [f64; 2],
        #[vertex(location = 3)]
        m: lanterna::glam::Mat4,
    }
    let r2 = Reflection {
        inputs: r.inputs[..3].to_vec(),
        ..r
    };
    let derived = VertexLayout::derive(&r2, &[VertexBinding::per_vertex::<Wide>(0)]).unwrap();
    let m = std::mem::offset_of!(Wide, m) as u32;
    assert_eq!(
        attrs(&derived),
        vec![
            attr(
                0,
                0,
                vk::Format::R64G64B64_SFLOAT,
                std::mem::offset_of!(Wide, a) as u32
            ),
            attr(
                2,
                0,
                vk::Format::R64G64_SFLOAT,
                std::mem::offset_of!(Wide, b) as u32
            ),
            attr(3, 0, vk::Format::R32G32B32A32_SFLOAT, m),
            attr(4, 0, vk::Format::R32G32B32A32_SFLOAT, m + 16),
            attr(5, 0, vk::Format::R32G32B32A32_SFLOAT, m + 32),
            attr(6, 0, vk::Format::R32G32B32A32_SFLOAT, m + 48),
        ]
    );
}

#[derive(Clone, Copy, Vertex)]
#[repr(C)]
struct Positions {
    position: [f32; 3],
}

#[derive(Clone, Copy, Vertex)]
#[repr(C)]
struct Colors {
    color: [f32; 3],
}

#[derive(Clone, Copy, Vertex)]
#[repr(C)]
struct Instance {
    offset: [f32; 2],
    tint: [f32; 4],
}

#[test]
fn split_arrays_and_per_instance_bindings() {
    let r = vertex_shader(
        "layout(location = 0) in vec3 inPosition;\nlayout(location = 1) in vec3 inColor;\nlayout(location = 2) in vec2 inOffset;\nlayout(location = 3) in vec4 inTint;",
    );
    let layout = VertexLayout::derive(
        &r,
        &[
            VertexBinding::per_vertex::<Positions>(0),
            VertexBinding::per_vertex::<Colors>(1),
            VertexBinding::per_instance::<Instance>(2),
        ],
    )
    .unwrap();
    assert_eq!(
        bindings(&layout),
        vec![
            (0, 12, vk::VertexInputRate::VERTEX),
            (1, 12, vk::VertexInputRate::VERTEX),
            (2, 24, vk::VertexInputRate::INSTANCE),
        ]
    );
    assert_eq!(
        attrs(&layout),
        vec![
            attr(0, 0, vk::Format::R32G32B32_SFLOAT, 0),
            attr(1, 1, vk::Format::R32G32B32_SFLOAT, 0),
            attr(2, 2, vk::Format::R32G32_SFLOAT, 0),
            attr(3, 2, vk::Format::R32G32B32A32_SFLOAT, 8),
        ]
    );
}

fn derive_err<T: Vertex>(inputs: &str) -> VertexLayoutError {
    let e = VertexLayout::derive(&vertex_shader(inputs), &[VertexBinding::per_vertex::<T>(0)])
        .unwrap_err();
    e.vertex_layout_error()
        .unwrap_or_else(|| panic!("not a vertex-layout error: {e}"))
        .clone()
}

/// The misfit of a `VertexLayoutError::Misfit`.
fn misfit(e: &VertexLayoutError) -> &Misfit {
    match e {
        VertexLayoutError::Misfit { misfit, .. } => misfit,
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_input_no_field_provides_is_named() {
    let err = derive_err::<Positions>(
        "layout(location = 0) in vec3 inPosition;\nlayout(location = 1) in vec3 inNormal;",
    );
    assert_eq!(
        err,
        VertexLayoutError::NoField {
            shader: "test.vert".into(),
            input: "input 'inNormal' (location 1, vec3)".into(),
            location: 1,
            types: vec!["Positions".into()],
        }
    );
    let err = err.to_string();
    assert!(
        err.contains("'inNormal' (location 1, vec3) is provided by no field of Positions"),
        "{err}"
    );
    assert!(err.contains("#[vertex(location = 1)]"), "{err}");
}

#[test]
fn float_against_int_is_an_error() {
    let err = derive_err::<Positions>("layout(location = 0) in ivec3 inPosition;");
    assert_eq!(
        misfit(&err),
        &Misfit::Kind {
            field: "floating-point",
            input: "signed integer"
        }
    );
    let err = err.to_string();
    assert!(
        err.contains("field 'position' of Positions (vec3)"),
        "{err}"
    );
}

#[test]
fn thirty_two_against_sixty_four_bits_is_an_error() {
    #[derive(Clone, Copy, Vertex)]
    #[repr(C)]
    struct Doubles {
        position: [f64; 3],
    }
    let err = derive_err::<Doubles>("layout(location = 0) in vec3 inPosition;");
    assert_eq!(
        misfit(&err),
        &Misfit::Bits {
            field: 64,
            input: 32
        }
    );
    assert!(
        err.to_string().contains("64-bit components against 32-bit"),
        "{err}"
    );
}

#[test]
fn too_few_components_is_an_error() {
    #[derive(Clone, Copy, Vertex)]
    #[repr(C)]
    struct Flat {
        position: [f32; 2],
    }
    let err = derive_err::<Flat>("layout(location = 0) in vec3 inPosition;");
    assert_eq!(misfit(&err), &Misfit::Components { field: 2, input: 3 });
    assert!(
        err.to_string().contains("too few components, 2 against 3"),
        "{err}"
    );
    // More components than the shader reads is fine (Vulkan drops the rest).
    let ok = VertexLayout::derive(
        &vertex_shader("layout(location = 0) in vec2 inPosition;"),
        &[VertexBinding::per_vertex::<Positions>(0)],
    );
    assert!(ok.is_ok());
}

#[test]
fn an_offset_past_the_stride_is_an_error() {
    let mut binding = VertexBinding::per_vertex::<Instance>(0);
    binding.stride = 16; // `tint` spans 8..24
    let r = vertex_shader("layout(location = 0) in vec2 inOffset;");
    let err = VertexLayout::derive(&r, &[binding]).unwrap_err();
    assert!(
        matches!(err.vertex_layout_error(), Some(VertexLayoutError::PastStride { field, end: 24, stride: 16, .. }) if field == "tint"),
        "{err}"
    );
    let twice = VertexLayout::derive(
        &r,
        &[
            VertexBinding::per_vertex::<Instance>(0),
            VertexBinding::per_vertex::<Colors>(0),
        ],
    )
    .unwrap_err();
    assert!(
        matches!(
            twice.vertex_layout_error(),
            Some(VertexLayoutError::BindingTwice { binding: 0, .. })
        ),
        "{twice}"
    );
}

#[test]
fn explicit_locations_beat_names() {
    #[derive(Clone, Copy, Vertex)]
    #[repr(C)]
    struct Renamed {
        #[vertex(location = 1)]
        first: [f32; 3],
        #[vertex(location = 0)]
        second: [f32; 2],
    }
    let r = vertex_shader("layout(location = 0) in vec2 inA;\nlayout(location = 1) in vec3 inB;");
    let layout = VertexLayout::derive(&r, &[VertexBinding::per_vertex::<Renamed>(0)]).unwrap();
    assert_eq!(
        attrs(&layout),
        vec![
            attr(0, 0, vk::Format::R32G32_SFLOAT, 12),
            attr(1, 0, vk::Format::R32G32B32_SFLOAT, 0)
        ]
    );
}

/// Issue 19: a vertex input `vec4 a[0xFFFFFFFF]` (or at a location near
/// u32::MAX) is refused at once instead of collecting four billion slots
/// or wrapping its locations to 0.
#[test]
fn huge_input_arrays_and_locations_that_wrap_are_refused() {
    let mut r = vertex_shader("layout(location = 0) in vec4 a;");
    let vec4 = r.inputs[0].ty.clone();
    r.inputs[0].ty = ShaderType::Array {
        element: Box::new(vec4.clone()),
        count: Some(u32::MAX),
        stride: None,
    };
    let t = std::time::Instant::now();
    assert!(VertexLayout::packed(&r).is_err());
    assert_eq!(r.inputs[0].ty.locations(), u32::MAX);
    assert!(t.elapsed() < std::time::Duration::from_secs(1));
    r.inputs[0].ty = ShaderType::Array {
        element: Box::new(vec4),
        count: Some(4),
        stride: None,
    };
    r.inputs[0].location = u32::MAX - 1;
    let e = VertexLayout::packed(&r).unwrap_err();
    assert!(
        e.to_string().contains("run past the largest location"),
        "{e}"
    );
}
