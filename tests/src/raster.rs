//! A CPU rasterizer's questions, for expectations: is a pixel centre inside
//! a triangle (clearly, not near an edge), and with which barycentrics.

/// Clip-space x, y of a vertex to framebuffer pixels (Vulkan: y down).
pub fn to_pixels(ndc: [f32; 2], width: u32, height: u32) -> [f32; 2] {
    [
        (ndc[0] + 1.0) * 0.5 * width as f32,
        (ndc[1] + 1.0) * 0.5 * height as f32,
    ]
}

/// Where pixel (x, y)'s centre lies against the triangle `tri` (clip-space
/// x, y): `Some(barycentrics)` when inside by more than `margin` pixels,
/// `Some(None)` when outside by more than `margin`, `None` in between.
pub fn classify(
    tri: [[f32; 2]; 3],
    width: u32,
    height: u32,
    x: u32,
    y: u32,
    margin: f32,
) -> Option<Option<[f32; 3]>> {
    let p = [x as f32 + 0.5, y as f32 + 0.5];
    let v = tri.map(|t| to_pixels(t, width, height));
    let mut bary = [0.0f32; 3];
    let mut min_dist = f32::MAX;
    for i in 0..3 {
        let (a, b, c) = (v[(i + 1) % 3], v[(i + 2) % 3], v[i]);
        let edge = [b[0] - a[0], b[1] - a[1]];
        let len = (edge[0] * edge[0] + edge[1] * edge[1]).sqrt();
        let side = |q: [f32; 2]| (edge[0] * (q[1] - a[1]) - edge[1] * (q[0] - a[0])) / len;
        let (dp, dc) = (side(p), side(c));
        bary[i] = dp / dc;
        min_dist = min_dist.min(dp * dc.signum());
    }
    if min_dist.abs() < margin {
        None
    } else if min_dist < 0.0 {
        Some(None)
    } else {
        Some(Some(bary))
    }
}

/// A float in 0..1 as UNORM8, rounded to nearest.
pub fn unorm(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// A linear value in 0..1 encoded with the exact sRGB curve as 8 bits,
/// rounded to nearest: what an `_SRGB` target stores.
pub fn srgb8(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let e = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (e * 255.0).round() as u8
}
