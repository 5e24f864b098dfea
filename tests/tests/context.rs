//! The context and memory on the device: round trips, and bad input that
//! comes back as an error (validation-clean, nothing leaked).

use lanterna::vk;
use lanterna::{
    Buffer, BufferDesc, Error, Image, ImageDesc, MemoryLocation, RenderTarget, ResourceState,
    ShaderModule,
};
use lanterna_tests::with_context;

fn host_buffer(
    ctx: &lanterna::Context,
    size: u64,
    location: MemoryLocation,
) -> lanterna::Result<Buffer> {
    Buffer::new(
        ctx,
        &BufferDesc {
            name: "test buffer",
            size,
            usage: vk::BufferUsageFlags::TRANSFER_SRC,
            location,
        },
    )
}

#[test]
fn the_device_has_vulkan_1_3() {
    let (name, version) = with_context(|ctx| {
        Ok((
            ctx.device_info().name.clone(),
            ctx.device_info().api_version,
        ))
    });
    assert!(version >= vk::API_VERSION_1_3, "{name}: {version:#x}");
    assert!(!name.is_empty());
}

#[test]
fn host_buffers_round_trip_and_reject_out_of_range_writes() {
    with_context(|ctx| {
        let mut b = host_buffer(ctx, 16, MemoryLocation::CpuToGpu)?;
        b.write(4, &[1, 2, 3, 4])?;
        assert_eq!(&b.read()?[4..8], &[1, 2, 3, 4]);
        let err = b.write(14, &[0; 4]).unwrap_err();
        assert!(
            matches!(
                err,
                Error::SizeMismatch {
                    given: 4,
                    expected: 2,
                    ..
                }
            ),
            "{err}"
        );
        Ok(())
    });
}

#[test]
fn bad_sizes_are_errors_not_vulkan_calls() {
    with_context(|ctx| {
        let err = host_buffer(ctx, 0, MemoryLocation::GpuOnly).unwrap_err();
        assert!(err.to_string().contains("size is 0"), "{err}");
        let gpu = host_buffer(ctx, 8, MemoryLocation::GpuOnly)?;
        assert!(gpu
            .read()
            .unwrap_err()
            .to_string()
            .contains("not host-visible"));
        let err = Image::new(
            ctx,
            &ImageDesc::new_2d(
                "empty",
                vk::Format::R8G8B8A8_UNORM,
                0,
                4,
                vk::ImageUsageFlags::SAMPLED,
            ),
        )
        .unwrap_err();
        assert!(err.to_string().contains("width and height"), "{err}");
        let mut mips = ImageDesc::new_2d(
            "mips",
            vk::Format::R8G8B8A8_UNORM,
            8,
            8,
            vk::ImageUsageFlags::SAMPLED,
        );
        mips.mip_levels = 5;
        assert!(Image::new(ctx, &mips)
            .unwrap_err()
            .to_string()
            .contains("1 to 4 levels"));
        assert_eq!(ctx.live_allocations(), 1, "only `gpu` is live");
        Ok(())
    });
}

#[test]
fn malformed_spirv_is_an_error() {
    with_context(|ctx| {
        for words in [&[][..], &[0xdead_beef, 0, 0, 0, 0][..], &[0x0723_0203][..]] {
            let err = ShaderModule::new(ctx, "broken.spv", words).unwrap_err();
            assert!(err.to_string().contains("broken.spv"), "{err}");
            assert!(
                err.to_string().contains("header") || err.to_string().contains("magic number"),
                "{err}"
            );
        }
        Ok(())
    });
}

#[test]
fn uploads_arrive_on_the_device() {
    // A vertex buffer uploaded through staging and drawn: the triangle test
    // covers the image; here the staging path is exercised at a size that
    // spans several pages.
    with_context(|ctx| {
        let data: Vec<u8> = (0..100_000u32).map(|i| (i * 7) as u8).collect();
        let buffer = ctx.upload_buffer("big", &data, vk::BufferUsageFlags::VERTEX_BUFFER)?;
        assert_eq!(buffer.size(), data.len() as u64);
        Ok(())
    });
}

#[test]
fn readback_of_undefined_or_unsupported_images_is_an_error() {
    with_context(|ctx| {
        let image = Image::new(
            ctx,
            &ImageDesc::new_2d(
                "fresh",
                vk::Format::R8G8B8A8_UNORM,
                4,
                4,
                vk::ImageUsageFlags::TRANSFER_SRC,
            ),
        )?;
        let err = ctx
            .read_rgba8(&image, ResourceState::UNDEFINED)
            .unwrap_err();
        assert!(err.to_string().contains("undefined"), "{err}");
        let bc = Image::new(
            ctx,
            &ImageDesc::new_2d(
                "float",
                vk::Format::R32G32B32A32_SFLOAT,
                4,
                4,
                vk::ImageUsageFlags::TRANSFER_SRC,
            ),
        )?;
        let err = ctx
            .read_rgba8(&bc, ResourceState::TRANSFER_SRC)
            .unwrap_err();
        assert!(err.to_string().contains("read_image_bytes"), "{err}");
        Ok(())
    });
}

#[test]
fn a_draw_without_a_pipeline_is_an_error() {
    with_context(|ctx| {
        let mut target = RenderTarget::new(ctx, 8, 8)?;
        let err = target.render(ctx, [0.0; 4], |r| r.draw(3, 1)).unwrap_err();
        assert!(err.to_string().contains("bind_pipeline"), "{err}");
        // The target is still usable after the failed frame.
        target.render(ctx, [1.0, 0.0, 0.0, 1.0], |_| Ok(()))?;
        assert_eq!(target.read_color(ctx)?.get_pixel(3, 3).0, [255, 0, 0, 255]);
        Ok(())
    });
}

#[test]
fn readback_leaves_the_image_where_it_was() {
    with_context(|ctx| {
        let mut target = RenderTarget::new(ctx, 8, 8)?;
        target.render(ctx, [0.0, 0.0, 1.0, 1.0], |_| Ok(()))?;
        let first = target.read_color(ctx)?;
        let second = target.read_color(ctx)?;
        assert_eq!(first, second);
        assert_eq!(first.get_pixel(7, 7).0, [0, 0, 255, 255]);
        Ok(())
    });
}
