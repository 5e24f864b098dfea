//! Ray-traced lighting in the deferred lighting pass (issue 31), under
//! synchronization validation, on a plane under a sphere.
//! - Ambient occlusion: lit only by a constant ambient light of 1 with an
//!   ambient reflection of 1, each pixel of the shaded image is the
//!   occlusion the pass traced. On the plane it converges to the closed
//!   form: the sphere (radius r, centre c) lies above every point's
//!   horizon, so it hides the cosine-weighted fraction (r / d)² cos θ, d
//!   the distance to its centre and θ its angle from the normal.
//! - Shadows: lit by one directional light, the plane is dark exactly
//!   where a ray toward the light meets the sphere.
//! - Soft shadows: a directional light of an angular radius, 16 rays a
//!   pixel a frame averaged over 32 frames: the plane's light is the
//!   fraction of the light's disc the sphere leaves open, as a CPU
//!   ray-cast of 4,096 rays a point finds it.

use lanterna::glam::{Mat4, Vec3, Vec4};
use lanterna::graph::{GraphRunner, Output, RenderGraph};
use lanterna::{AccelerationInstance, AccelerationStructure, ContextDesc, Feature, Validation};
use lanterna_passes::ambient_occlusion::{AmbientOcclusion, Occluded, OcclusionSettings};
use lanterna_passes::lighting::{
    Ambient, DeferredLighting, ForwardLighting, Instance, Light, Material, SceneUniform, Specular,
    Traced,
};
use lanterna_passes::shadows::{RayTracedShadows, ShadowSettings, Shadowed};
use lanterna_passes::shapes::{plane, uv_sphere};
use lanterna_passes::temporal::Accumulation;
use lanterna_passes::traced_meshes::{TracedMeshes, TracedPart};
use lanterna_tests::{save_for_inspection, try_with_context, try_with_desc};

const SIZE: u32 = 64;
const CENTRE: [f32; 3] = [0.2, 1.2, -0.1];
const RADIUS: f32 = 0.8;

/// Looking straight down at the plane y = 0 over [-2, 2]² (orthographic:
/// x across, z down the image, depth (10 − y) / 20).
fn view_proj() -> Mat4 {
    Mat4::from_cols(
        Vec4::new(0.5, 0.0, 0.0, 0.0),
        Vec4::new(0.0, 0.0, -0.05, 0.0),
        Vec4::new(0.0, 0.5, 0.0, 0.0),
        Vec4::new(0.0, 0.0, 0.5, 1.0),
    )
}

/// The plane point pixel (x, y) sees.
fn plane_point(x: u32, y: u32) -> Vec3 {
    let inv = view_proj().inverse();
    let ndc = |z: f32| {
        Vec4::new(
            (x as f32 + 0.5) / SIZE as f32 * 2.0 - 1.0,
            (y as f32 + 0.5) / SIZE as f32 * 2.0 - 1.0,
            z,
            1.0,
        )
    };
    let (a, b) = (inv * ndc(0.0), inv * ndc(1.0));
    let (a, b) = (a.truncate() / a.w, b.truncate() / b.w);
    a + (b - a) * (a.y / (a.y - b.y))
}

/// Renders the scene (with the sphere, or the plane alone) with
/// occlusion traced by `strata`² rays a pixel averaged over `frames`
/// frames, or without occlusion; the last frame's picture.
fn render(with_sphere: bool, occlusion: Option<(u32, u32)>) -> image::RgbaImage {
    render_lit(with_sphere, occlusion, None)
}

/// A directional light traced for shadows: toward it, its angular radius
/// (radians), the strata of its rays and the frames averaged.
#[derive(Clone, Copy)]
struct Sun {
    toward: Vec3,
    angular_radius: f32,
    strata: u32,
    frames: u32,
}

impl Sun {
    /// A point-like sun: hard shadows, one frame.
    fn hard(toward: Vec3) -> Self {
        Sun {
            toward,
            angular_radius: 0.0,
            strata: 1,
            frames: 1,
        }
    }
}

/// [`render`], lit by `sun` (traced for shadows) instead of the ambient
/// light when given.
fn render_lit(
    with_sphere: bool,
    occlusion: Option<(u32, u32)>,
    sun: Option<Sun>,
) -> image::RgbaImage {
    let light = sun.map(|s| s.toward);
    try_with_context(Validation::Sync, |ctx| {
        let forward = ForwardLighting::new(ctx)?;
        let mut deferred = DeferredLighting::new(ctx)?;
        deferred.set_cull(lanterna::vk::CullModeFlags::NONE);
        let white = Material {
            diffuse: if light.is_some() {
                Vec3::ONE
            } else {
                Vec3::ZERO
            },
            specular: Vec3::ZERO,
            exponent: 1.0,
            ambient: Vec3::ONE,
            emission: Vec3::ZERO,
            model: Specular::Phong,
        };
        let material = forward.material_buffer(ctx, &white)?;
        let uniform = SceneUniform::new(
            view_proj(),
            Vec3::new(0.0, 10.0, 0.0),
            &light
                .map(|toward| {
                    vec![Light::Directional {
                        toward,
                        color: Vec3::ONE,
                    }]
                })
                .unwrap_or_default(),
            &Ambient::Constant(if light.is_some() {
                Vec3::ZERO
            } else {
                Vec3::ONE
            }),
        )?;
        let scene = forward.scene_buffer(ctx, &uniform)?;
        let (pv, pi) = plane(6.0, 0.0);
        let (sv, si) = uv_sphere(RADIUS, 96, 64);
        let floor = [Instance::at(Vec3::ZERO)];
        let ball = [Instance::at(Vec3::from(CENTRE))];
        let mut parts: Vec<TracedPart<'_>> = vec![("plane", &pv, &pi, &floor)];
        if with_sphere {
            parts.push(("sphere", &sv, &si, &ball));
        }
        let traced = TracedMeshes::new(ctx, &parts)?;
        let objects: Vec<_> = traced.meshes().iter().map(|m| (m, &material)).collect();
        let tlas = traced.tlas();
        let ao = AmbientOcclusion::new(ctx)?;
        let shadows = RayTracedShadows::new(ctx)?;
        let accumulation = Accumulation::new(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        let frames = occlusion
            .map_or(1, |(_, frames)| frames)
            .max(sun.map_or(1, |s| s.frames));
        let mut last = None;
        for frame in 0..frames {
            let mut g = RenderGraph::new();
            let handle = g.import_acceleration_structure("scene", tlas);
            let traced = Traced {
                occlusion: occlusion.map(|(strata, frames)| Occluded {
                    pass: &ao,
                    tlas: (tlas, handle),
                    settings: OcclusionSettings {
                        strata,
                        radius: f32::INFINITY,
                        offset: [0.0, 0.0],
                    },
                    accumulate: (frames > 1).then_some((&accumulation, frame)),
                }),
                shadows: sun.map(|s| Shadowed {
                    pass: &shadows,
                    tlas: (tlas, handle),
                    settings: ShadowSettings {
                        radii: [s.angular_radius, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                        strata: s.strata,
                        offset: [0.0, 0.0],
                    },
                    accumulate: (s.frames > 1).then_some((&accumulation, frame)),
                }),
            };
            let lit = if occlusion.is_some() || light.is_some() {
                deferred
                    .declare_traced(&mut g, (SIZE, SIZE), (&scene, None), &objects, traced)?
                    .lit
            } else {
                deferred.declare(&mut g, (SIZE, SIZE), &scene, &objects, None)
            };
            let read = frame + 1 == frames;
            g.output(
                lit,
                if read {
                    Output::Readback
                } else {
                    Output::Export(None)
                },
            );
            let out = runner.run(g)?;
            if read {
                last = Some(out.rgba8(lit)?);
            }
        }
        Ok(last.expect("one frame at least"))
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

/// The mean and worst difference of the plane's pixels from the closed
/// form, and how many pixels were compared.
fn against_closed_form(image: &image::RgbaImage) -> (f32, f32, usize) {
    let c = Vec3::from(CENTRE);
    let (mut error, mut n, mut worst) = (0.0f32, 0, 0.0f32);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let p = plane_point(x, y);
            // Where the sphere covers the plane (and a pixel around its
            // silhouette), the pixel is the sphere's.
            let across = Vec3::new(p.x - c.x, 0.0, p.z - c.z).length();
            if across < RADIUS + 4.0 * 4.0 / SIZE as f32 {
                continue;
            }
            let d = c.distance(p);
            let exact = 1.0 - (RADIUS / d).powi(2) * (c.y - p.y) / d;
            let gpu = f32::from(image.get_pixel(x, y).0[0]) / 255.0;
            let e = (gpu - exact).abs();
            error += e;
            worst = worst.max(e);
            n += 1;
        }
    }
    (error / n as f32, worst, n)
}

#[test]
fn occlusion_on_the_plane_under_a_sphere_is_the_closed_form() {
    let image = render(true, Some((16, 1)));
    save_for_inspection("ambient-occlusion-deferred", &image);
    let (mean, worst, n) = against_closed_form(&image);
    eprintln!("256 rays a pixel, {n} plane pixels: mean error {mean:.4}, worst {worst:.4}");
    assert!(n > 2000, "{n}");
    assert!(mean <= 0.01, "mean error {mean}");
    assert!(worst <= 0.05, "worst error {worst}");
}

#[test]
fn four_rays_a_frame_accumulated_over_64_frames_converge_to_the_closed_form() {
    let one = render(true, Some((2, 1)));
    let image = render(true, Some((2, 64)));
    save_for_inspection("ambient-occlusion-accumulated", &image);
    let (first, _, _) = against_closed_form(&one);
    let (mean, worst, n) = against_closed_form(&image);
    eprintln!(
        "4 rays a frame: one frame {first:.4}; 64 frames accumulated: mean error {mean:.4}, \
         worst {worst:.4} on {n} pixels"
    );
    assert!(mean <= 0.01, "mean error {mean} after 64 frames");
    assert!(
        mean < first / 2.0,
        "accumulating did not converge: {first} -> {mean}"
    );
}

#[test]
fn with_nothing_to_occlude_the_picture_is_the_unoccluded_one() {
    let occluded = render(false, Some((4, 1)));
    let plain = render(false, None);
    assert!(occluded == plain, "occlusion changed an unoccluded picture");
    // The plane under a constant ambient light of 1: white.
    assert_eq!(plain.get_pixel(SIZE / 2, SIZE / 2).0, [255, 255, 255, 255]);
}

#[test]
fn without_ray_queries_the_pass_is_a_typed_error() {
    let desc = ContextDesc::default()
        .validation(Validation::Sync)
        .act_as_if_absent(Feature::RayQuery);
    try_with_desc(desc, |ctx| {
        match AmbientOcclusion::new(ctx) {
            Err(lanterna::Error::MissingFeatures { missing, .. }) => {
                assert!(missing.contains(Feature::RayQuery));
            }
            other => panic!("{other:?}"),
        }
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
}

/// A graph with an 8 × 8 G-buffer's two images and `tlas` imported.
fn gbuffer_graph(
    tlas: &AccelerationStructure,
) -> (
    RenderGraph<'_>,
    (lanterna::graph::ImageHandle, lanterna::graph::ImageHandle),
    lanterna::graph::BufferHandle,
) {
    let mut g = RenderGraph::new();
    let info = lanterna::graph::ImageInfo::new_2d(lanterna::vk::Format::R16G16B16A16_SFLOAT, 8, 8);
    let (p, n) = (g.image("p", info), g.image("n", info));
    let handle = g.import_acceleration_structure("scene", tlas);
    (g, (p, n), handle)
}

#[test]
fn settings_out_of_range_are_refused() {
    try_with_context(Validation::Sync, |ctx| {
        let ao = AmbientOcclusion::new(ctx)?;
        let (pv, pi) = plane(1.0, 0.0);
        let positions: Vec<[f32; 3]> = pv.iter().map(|v| v.position.to_array()).collect();
        let blas = AccelerationStructure::bottom_level(ctx, "plane", &positions, &pi, true)?;
        let tlas = AccelerationStructure::top_level(
            ctx,
            "scene",
            &[AccelerationInstance::new(&blas, Mat4::IDENTITY)],
        )?;
        for settings in [
            OcclusionSettings {
                strata: 0,
                ..Default::default()
            },
            OcclusionSettings {
                strata: 65,
                ..Default::default()
            },
            OcclusionSettings {
                radius: f32::NAN,
                ..Default::default()
            },
            OcclusionSettings {
                radius: -1.0,
                ..Default::default()
            },
        ] {
            let (mut g, gbuffer, handle) = gbuffer_graph(&tlas);
            let e = ao
                .declare(&mut g, gbuffer, (&tlas, handle), settings)
                .unwrap_err();
            assert!(e.to_string().contains("strata"), "{e}");
        }
        // Shadows: a NaN or negative radius, no strata or too many, an
        // offset of 1.
        let shadows = RayTracedShadows::new(ctx)?;
        let scene = ForwardLighting::new(ctx)?.scene_buffer(
            ctx,
            &SceneUniform::new(view_proj(), Vec3::Y, &[], &Ambient::Constant(Vec3::ONE))?,
        )?;
        let mut nan = ShadowSettings::default();
        nan.radii[3] = f32::NAN;
        let mut negative = ShadowSettings::default();
        negative.radii[0] = -0.1;
        for settings in [
            nan,
            negative,
            ShadowSettings {
                strata: 0,
                ..Default::default()
            },
            ShadowSettings {
                strata: 17,
                ..Default::default()
            },
            ShadowSettings {
                offset: [1.0, 0.0],
                ..Default::default()
            },
        ] {
            let (mut g, gbuffer, handle) = gbuffer_graph(&tlas);
            let e = shadows
                .declare(&mut g, gbuffer, (&tlas, handle), &scene, settings)
                .unwrap_err();
            assert!(e.to_string().contains("shadow settings"), "{e}");
        }
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn the_plane_is_dark_exactly_where_the_sphere_blocks_the_light() {
    let toward = Vec3::new(1.0, 0.8, 0.5).normalize();
    let lit = render_lit(true, None, Some(Sun::hard(toward)));
    let unshadowed = render_lit(false, None, Some(Sun::hard(toward)));
    save_for_inspection("ray-traced-shadow-deferred", &lit);
    let c = Vec3::from(CENTRE);
    let bright = (toward.y * 255.0).round() as u8;
    let (mut shadowed, mut checked) = (0, 0);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let p = plane_point(x, y);
            let across = Vec3::new(p.x - c.x, 0.0, p.z - c.z).length();
            if across < RADIUS + 4.0 * 4.0 / SIZE as f32 {
                continue; // the sphere's own pixels
            }
            // The ray toward the light passes the centre at this distance.
            let to_centre = c - p;
            let along = to_centre.dot(toward);
            let miss = (to_centre - toward * along).length();
            if along < 0.0 || (miss - RADIUS).abs() < 0.05 {
                continue; // behind, or grazing the silhouette
            }
            let dark = miss < RADIUS;
            let pixel = lit.get_pixel(x, y).0[0];
            assert_eq!(
                pixel,
                if dark { 0 } else { bright },
                "pixel ({x}, {y}) at {p}: {}",
                if dark { "in shadow" } else { "lit" }
            );
            shadowed += usize::from(dark);
            checked += 1;
        }
    }
    eprintln!("shadows: {shadowed} of {checked} plane pixels in the sphere's shadow");
    assert!(shadowed > 200 && checked > 2000, "{shadowed} of {checked}");
    // Without the sphere nothing is shadowed: the plane is lit evenly.
    assert_eq!(unshadowed.get_pixel(5, 5).0[0], bright);
}

#[test]
fn without_ray_queries_the_shadow_pass_is_a_typed_error() {
    let desc = ContextDesc::default()
        .validation(Validation::Sync)
        .act_as_if_absent(Feature::RayQuery);
    try_with_desc(desc, |ctx| {
        assert!(matches!(
            RayTracedShadows::new(ctx),
            Err(lanterna::Error::MissingFeatures { .. })
        ));
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
}

/// The fraction of the disc of directions the shadow pass samples (radius
/// tan `angle` across `toward` at distance 1, uniform by area) whose rays
/// from `p` miss the sphere: 64 × 64 stratified rays.
fn open_fraction(p: Vec3, toward: Vec3, angle: f32) -> f32 {
    let c = Vec3::from(CENTRE);
    let a = if toward.x.abs() > 0.5 {
        Vec3::Y
    } else {
        Vec3::X
    };
    let t = a.cross(toward).normalize();
    let b = toward.cross(t);
    let spread = angle.tan();
    let origin = p + Vec3::Y * 0.01;
    let n = 64;
    let mut open = 0;
    for i in 0..n {
        for j in 0..n {
            let (u, v) = ((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
            let (r, phi) = (u.sqrt() * spread, std::f32::consts::TAU * v);
            let d = (toward + t * (r * phi.cos()) + b * (r * phi.sin())).normalize();
            let oc = origin - c;
            let along = oc.dot(d);
            let hits = along < 0.0 && oc.length_squared() - along * along < RADIUS * RADIUS;
            open += usize::from(!hits);
        }
    }
    open as f32 / (n * n) as f32
}

#[test]
fn a_soft_shadow_averaged_over_frames_is_the_open_fraction_of_the_light() {
    let sun = Sun {
        toward: Vec3::new(1.0, 0.8, 0.5).normalize(),
        angular_radius: 0.15,
        strata: 4,
        frames: 32,
    };
    let lit = render_lit(true, None, Some(sun));
    save_for_inspection("ray-traced-soft-shadow-deferred", &lit);
    let c = Vec3::from(CENTRE);
    let (mut sum, mut n, mut worst, mut penumbra) = (0.0f32, 0, 0.0f32, 0);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let p = plane_point(x, y);
            let across = Vec3::new(p.x - c.x, 0.0, p.z - c.z).length();
            if across < RADIUS + 4.0 * 4.0 / SIZE as f32 {
                continue; // the sphere's own pixels
            }
            let open = open_fraction(p, sun.toward, sun.angular_radius);
            let gpu = f32::from(lit.get_pixel(x, y).0[0]) / 255.0 / sun.toward.y;
            let e = (gpu - open).abs();
            sum += e;
            worst = worst.max(e);
            n += 1;
            penumbra += usize::from(open > 0.05 && open < 0.95);
        }
    }
    let mean = sum / n as f32;
    eprintln!(
        "soft shadow, 16 rays x 32 frames: mean error {mean:.4}, worst {worst:.4} over {n} \
         plane pixels ({penumbra} in the penumbra)"
    );
    assert!(
        penumbra > 100,
        "{penumbra} penumbra pixels: the shadow is not soft"
    );
    assert!(mean <= 0.01, "mean error {mean}");
    assert!(worst <= 0.1, "worst error {worst}");
}
