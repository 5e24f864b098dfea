//! The first vertical slice: the debug triangle rendered on the device, read
//! back, and compared with its golden image and with a CPU evaluation of
//! the barycentric interpolation.

use lanterna::RenderTarget;
use lanterna_passes::{TrianglePass, TRIANGLE_VERTICES};
use lanterna_tests::raster::{classify, unorm};
use lanterna_tests::{assert_golden, assert_pixels, with_context, with_context_sync, Tolerance};

const CLEAR: [f32; 4] = [0.05, 0.05, 0.05, 1.0];

fn render(width: u32, height: u32, sync: bool) -> image::RgbaImage {
    let body = |ctx: &lanterna::Context| {
        let triangle = TrianglePass::new(ctx)?;
        let mut target = RenderTarget::new(ctx, width, height)?;
        target.render(ctx, CLEAR, |r| triangle.draw(r))?;
        target.read_color(ctx)
    };
    if sync {
        with_context_sync(body)
    } else {
        with_context(body)
    }
}

/// The expected color at pixel (x, y): the clear color outside, the
/// barycentric blend of the vertex colors inside, `None` within 1.5 px of an
/// edge, where coverage decides.
fn expected(x: u32, y: u32, w: u32, h: u32) -> Option<[u8; 4]> {
    let tri = TRIANGLE_VERTICES.map(|v| v.position);
    classify(tri, w, h, x, y, 1.5).map(|inside| match inside {
        None => [unorm(CLEAR[0]), unorm(CLEAR[1]), unorm(CLEAR[2]), 255],
        Some(bary) => {
            let mut rgb = [0.0f32; 3];
            for (b, vertex) in bary.iter().zip(&TRIANGLE_VERTICES) {
                for (out, c) in rgb.iter_mut().zip(vertex.color) {
                    *out += b * c;
                }
            }
            [unorm(rgb[0]), unorm(rgb[1]), unorm(rgb[2]), 255]
        }
    })
}

#[test]
fn triangle_matches_its_golden_image() {
    let image = render(512, 512, false);
    assert_golden(
        "triangle",
        &image,
        Tolerance::PerChannel {
            max_diff: 2,
            fraction: 0.001,
        },
    );
}

#[test]
fn triangle_matches_its_golden_image_perceptually() {
    // The same image judged by FLIP, as a real GPU's slightly different
    // rasterization would be.
    let image = render(512, 512, false);
    assert_golden(
        "triangle",
        &image,
        Tolerance::Flip {
            mean: 0.005,
            percentile: 0.99,
            at_percentile: 0.05,
        },
    );
}

#[test]
fn every_interior_pixel_is_the_barycentric_blend() {
    let (w, h) = (256, 192);
    let image = render(w, h, false);
    let checked = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|&(x, y)| expected(x, y, w, h).is_some())
        .count();
    assert!(
        checked > (w * h) as usize * 9 / 10,
        "only {checked} pixels checked"
    );
    assert_pixels(&image, |x, y| expected(x, y, w, h), Tolerance::channel(1));
}

#[test]
fn y_points_down_as_in_vulkan_clip_space() {
    // naga's default would flip Y; with it removed, the red vertex at
    // clip-space y = -0.8 lands near the top of the image.
    let image = render(64, 64, false);
    let top = image.get_pixel(32, 10).0;
    let bottom = image.get_pixel(32, 54).0;
    assert!(top[0] > 200 && top[1] < 60 && top[2] < 60, "top {top:?}");
    assert!(bottom[0] < 60, "bottom {bottom:?}");
}

#[test]
fn the_frame_is_clean_under_synchronization_validation() {
    let image = render(128, 128, true);
    assert_eq!(image.get_pixel(0, 0).0, [13, 13, 13, 255]);
}

/// The pass in the passes' one shape, declared into a graph, draws the very
/// image the rendering-scope lesson draws.
#[test]
fn the_declared_pass_draws_the_same_triangle() {
    use lanterna::graph::{GraphRunner, ImageInfo, Output, RenderGraph};
    let (w, h) = (64, 48);
    let declared = with_context_sync(|ctx| {
        let triangle = TrianglePass::new(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        let mut g = RenderGraph::new();
        let color = g.image("color", ImageInfo::new_2d(lanterna::COLOR_FORMAT, w, h));
        let lit = triangle.declare(&mut g, color, CLEAR);
        g.output(lit, Output::Readback);
        runner.run(g)?.rgba8(lit)
    });
    let scoped = render(w, h, false);
    assert!(
        declared == scoped,
        "the graph's triangle differs from the lesson's"
    );
}
