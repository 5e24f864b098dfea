//! Small textures a test uploads.

/// One 2×2 RGBA8 texture of each of `colors`, uploaded (named
/// "texture 0", "texture 1", ...).
pub fn solid_textures(
    ctx: &lanterna::Context,
    colors: &[[u8; 4]],
) -> lanterna::Result<Vec<lanterna::Image>> {
    colors
        .iter()
        .enumerate()
        .map(|(k, c)| {
            ctx.upload_rgba8(
                &format!("texture {k}"),
                &image::RgbaImage::from_pixel(2, 2, image::Rgba(*c)),
            )
        })
        .collect()
}
