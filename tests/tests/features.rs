//! The device's optional features: what `Context::features()` reports on
//! the driver the tests run on (every feature on Mesa 25's lavapipe, what
//! Debian 12's stock lavapipe has on 22.3), `ContextDesc::require` failing
//! with a typed error naming what is missing, the testing switch that makes
//! a context act as if a feature were absent, and shader modules whose
//! capabilities need a feature the context lacks.

use lanterna::{ContextDesc, Error, Feature, Features, ShaderModule, Validation};
use lanterna_tests::{glslc, try_with_desc, with_context};

fn desc() -> ContextDesc {
    ContextDesc::default().validation(Validation::On)
}

/// What lavapipe offers of Lanterna's features, by Mesa series; `None` for
/// another device or driver.
fn lavapipe_features(driver_name: &str, driver_info: &str) -> Option<Features> {
    if driver_name != "llvmpipe" {
        return None;
    }
    if driver_info.starts_with("Mesa 25.") {
        return Some(Features::all());
    }
    if driver_info.starts_with("Mesa 22.") {
        // Measured with vulkaninfo on Mesa 22.3.6: no descriptor indexing,
        // mesh shaders, descriptor buffers or ray tracing.
        return Some(Features::from_iter([
            Feature::BufferDeviceAddress,
            Feature::MultiDrawIndirect,
            Feature::DrawIndirectCount,
            Feature::TimelineSemaphore,
            Feature::HostQueryReset,
            Feature::SamplerAnisotropy,
            Feature::ListRestart,
            Feature::DrawParameters,
            // shaderInt64: llvmpipe has had it since Mesa 20 (added to
            // this list later, not measured again on 22.3.6).
            Feature::Int64,
        ]));
    }
    None
}

#[test]
fn the_context_enables_what_the_driver_offers() {
    let (features, name, info) = with_context(|ctx| {
        let d = ctx.device_info();
        Ok((ctx.features(), d.driver_name.clone(), d.driver_info.clone()))
    });
    eprintln!("driver {name} ({info}): {features}");
    // Whatever the device, a reported feature has what it builds on.
    assert_eq!(features.usable(), features);
    assert!(features.contains(Feature::TimelineSemaphore));
    match lavapipe_features(&name, &info) {
        Some(expected) => assert_eq!(features, expected, "{name} {info}"),
        None => eprintln!("not lavapipe 22 or 25: only consistency checked"),
    }
}

#[test]
fn a_feature_switched_off_is_neither_enabled_nor_reported() {
    let offered = with_context(|ctx| Ok(ctx.features()));
    for feature in offered.iter().filter(|f| *f != Feature::TimelineSemaphore) {
        let got = try_with_desc(desc().act_as_if_absent(feature), |ctx| {
            // The device works without it: a buffer round trip.
            let mut b = lanterna::Buffer::new(
                ctx,
                &lanterna::BufferDesc {
                    name: "feature probe",
                    size: 16,
                    usage: lanterna::vk::BufferUsageFlags::TRANSFER_SRC,
                    location: lanterna::MemoryLocation::CpuToGpu,
                },
            )?;
            b.write(0, &[7; 16])?;
            assert_eq!(b.read()?[..16], [7; 16]);
            Ok(ctx.features())
        })
        .unwrap_or_else(|e| panic!("without {feature}: {e}"));
        assert!(!got.contains(feature), "{feature} still reported");
        // Exactly what builds on it goes with it.
        let expected = offered.without(feature).usable();
        assert_eq!(got, expected, "without {feature}");
    }
    // Without device addresses, ray tracing and descriptor buffers go too.
    if offered.contains(Feature::RayQuery) {
        let got = try_with_desc(
            desc().act_as_if_absent(Feature::BufferDeviceAddress),
            |ctx| Ok(ctx.features()),
        )
        .unwrap();
        for f in [
            Feature::AccelerationStructure,
            Feature::RayQuery,
            Feature::RayTracingPipeline,
            Feature::DescriptorBuffer,
        ] {
            assert!(!got.contains(f), "{f} without buffer-device-address");
        }
    }
}

#[test]
fn a_required_feature_the_device_lacks_is_a_typed_error() {
    init();
    // Offered and required: the context starts and has it.
    let offered = with_context(|ctx| Ok(ctx.features()));
    let first = offered.iter().find(|f| *f != Feature::TimelineSemaphore);
    if let Some(f) = first {
        let got = try_with_desc(desc().require(f), |ctx| Ok(ctx.features())).unwrap();
        assert!(got.contains(f));
    }
    // Absent and required: a typed error naming it, by both names.
    let wanted = Features::from_iter([Feature::RayQuery, Feature::MeshShader]);
    let err = lanterna::Context::with_desc(desc().act_as_if_absent(wanted).require(wanted))
        .expect_err("a context without ray queries started although they were required");
    match &err {
        Error::MissingFeatures { device, missing } => {
            assert!(!device.is_empty());
            assert_eq!(*missing, wanted);
        }
        other => panic!("not MissingFeatures: {other}"),
    }
    let text = err.to_string();
    for part in [
        "mesh-shader, ray-query",
        "VK_KHR_ray_query",
        "VK_EXT_mesh_shader",
    ] {
        assert!(text.contains(part), "{text}");
    }
    // Lanterna needs timeline semaphores: a device without them is refused
    // the same way, unasked.
    let err = lanterna::Context::with_desc(desc().act_as_if_absent(Feature::TimelineSemaphore))
        .expect_err("started without timeline semaphores");
    assert!(
        matches!(&err, Error::MissingFeatures { missing, .. }
            if *missing == Features::from(Feature::TimelineSemaphore)),
        "{err}"
    );
}

fn init() {
    lanterna_tests::harness::init_logging();
}

/// A compute shader indexing a runtime array of storage buffers
/// non-uniformly (bindless), and one tracing a ray query: modules whose
/// capabilities need descriptor indexing and ray queries.
const BINDLESS: &str = "#version 460
#extension GL_EXT_nonuniform_qualifier : require
layout(local_size_x = 1) in;
layout(set = 0, binding = 0) buffer Rows { uint v[]; } rows[];
void main() {
    uint i = gl_GlobalInvocationID.x;
    rows[nonuniformEXT(i)].v[0] = i;
}";

const RAY_QUERY: &str = "#version 460
#extension GL_EXT_ray_query : require
layout(local_size_x = 1) in;
layout(set = 0, binding = 0) uniform accelerationStructureEXT scene;
layout(set = 0, binding = 1) buffer Hits { uint hit; };
void main() {
    rayQueryEXT q;
    rayQueryInitializeEXT(q, scene, gl_RayFlagsOpaqueEXT, 0xff, vec3(0), 0.0, vec3(0, 0, 1), 10.0);
    while (rayQueryProceedEXT(q)) {}
    hit = rayQueryGetIntersectionTypeEXT(q, true) == gl_RayQueryCommittedIntersectionNoneEXT ? 0u : 1u;
}";

#[test]
fn a_shader_needing_an_absent_feature_is_refused_before_the_driver_sees_it() {
    let cases = [
        (
            "bindless.comp",
            BINDLESS,
            "RuntimeDescriptorArray",
            Feature::DescriptorIndexing,
        ),
        (
            "ray-query.comp",
            RAY_QUERY,
            "RayQueryKHR",
            Feature::RayQuery,
        ),
    ];
    let offered = with_context(|ctx| Ok(ctx.features()));
    for (name, source, capability, feature) in cases {
        let words = glslc::glslc(source, "comp");
        // The capability is declared, and the feature found from it (from
        // the first capability that needs it, whichever glslc writes first).
        let declared: Vec<&str> = lanterna::reflect::capabilities(&words)
            .into_iter()
            .filter_map(Feature::of_capability)
            .map(|(c, _)| c)
            .collect();
        assert!(declared.contains(&capability), "{name}: {declared:?}");
        let needed = lanterna::reflect::needed_features(&words);
        let (first, _) = *needed
            .iter()
            .find(|(_, f)| *f == feature)
            .unwrap_or_else(|| panic!("{name}: {needed:?} lacks {feature}"));
        // Where the device has it: the module is made, validation-clean.
        if offered.contains(feature) {
            with_context(|ctx| ShaderModule::new(ctx, name, &words).map(drop));
        }
        // Where it does not (switched off here): a typed error naming the
        // module, the capability and the feature, and no validation message.
        let err = try_with_desc(desc().act_as_if_absent(feature), |ctx| {
            Ok(ShaderModule::new(ctx, name, &words).expect_err("made without the feature"))
        })
        .unwrap();
        match &err {
            Error::ShaderNeedsFeature {
                module,
                capability: c,
                feature: f,
                ..
            } => {
                assert_eq!((module.as_str(), *c, *f), (name, first, feature));
            }
            other => panic!("{name}: not ShaderNeedsFeature: {other}"),
        }
        assert!(err.to_string().contains(feature.name()), "{err}");
    }
}
