//! Faults injected into the submit and allocation paths come back as typed
//! errors from the call that met them, and everything still tears down
//! cleanly afterwards: the harness fails a test on any validation message
//! (teardown included), on a live allocation and on a handle that outlives
//! it. (Swapchain faults are tested with a real window in
//! samples/tests/window.rs.)

use lanterna::fault::FaultPoint;
use lanterna::graph::{GraphRunner, ImageInfo, Output, RenderGraph};
use lanterna::{vk, Buffer, BufferDesc, Error, MemoryLocation, Validation};
use lanterna_passes::Deferred;
use lanterna_tests::try_with_context;

fn sync<T>(body: impl FnOnce(&lanterna::Context) -> lanterna::Result<T>) -> T {
    try_with_context(Validation::Sync, body).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_device_lost_at_a_frame_submission_is_reported_and_teardown_is_clean() {
    let (first, lost, after) = sync(|ctx| {
        let deferred = Deferred::new(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        ctx.inject_fault(FaultPoint::Submit, 2, vk::Result::ERROR_DEVICE_LOST);
        let (g, ldr) = deferred.frame(ctx, 32, 32);
        let first = runner.run(g)?.rgba8(ldr)?;
        let (g, _) = deferred.frame(ctx, 32, 32);
        let lost = runner.run(g).map(|_| ()).unwrap_err();
        // The application drops everything; the device tears down clean.
        let (g, ldr) = deferred.frame(ctx, 32, 32);
        let after = runner.run(g)?.rgba8(ldr)?;
        Ok((first, lost, after))
    });
    assert!(
        matches!(
            lost,
            Error::DeviceLost {
                call: "vkQueueSubmit2"
            }
        ),
        "{lost:?}"
    );
    assert!(lost.to_string().contains("create a new one"), "{lost}");
    assert!(first == after, "the injected fault left no trace");
}

#[test]
fn a_device_lost_at_a_one_shot_submission_frees_its_staging() {
    sync(|ctx| {
        let before = ctx.live_allocations();
        ctx.inject_fault(FaultPoint::Submit, 1, vk::Result::ERROR_DEVICE_LOST);
        let texels = image::RgbaImage::new(8, 8);
        let e = ctx.upload_rgba8("texture", &texels).unwrap_err();
        assert!(matches!(e, Error::DeviceLost { .. }), "{e:?}");
        assert_eq!(ctx.live_allocations(), before, "image and staging freed");
        Ok(())
    });
}

#[test]
fn out_of_memory_names_the_resource_and_the_sizes() {
    sync(|ctx| {
        ctx.inject_fault(
            FaultPoint::Allocate,
            1,
            vk::Result::ERROR_OUT_OF_DEVICE_MEMORY,
        );
        let e = Buffer::new(
            ctx,
            &BufferDesc {
                name: "big vertices",
                size: 1 << 20,
                usage: vk::BufferUsageFlags::VERTEX_BUFFER,
                location: MemoryLocation::CpuToGpu,
            },
        )
        .unwrap_err();
        let Error::OutOfMemory {
            what,
            size,
            available,
        } = &e
        else {
            panic!("{e:?}")
        };
        assert_eq!(what, "big vertices");
        assert_eq!(*size, 1 << 20);
        assert!(*available > 0, "{e}");
        let text = e.to_string();
        assert!(
            text.contains("1048576 bytes asked for 'big vertices'"),
            "{text}"
        );
        assert_eq!(ctx.live_allocations(), 0);
        Ok(())
    });
}

#[test]
fn out_of_memory_for_a_frame_transient_fails_the_frame_not_the_runner() {
    sync(|ctx| {
        let deferred = Deferred::new(ctx)?;
        let mut runner = GraphRunner::new(ctx)?;
        ctx.inject_fault(
            FaultPoint::Allocate,
            1,
            vk::Result::ERROR_OUT_OF_DEVICE_MEMORY,
        );
        let (g, _) = deferred.frame(ctx, 32, 32);
        let e = runner.run(g).map(|_| ()).unwrap_err();
        assert!(matches!(e, Error::OutOfMemory { .. }), "{e:?}");
        // The next frame allocates and runs.
        let mut g = RenderGraph::new();
        let img = g.image("img", ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 4, 4));
        g.add_transfer_pass("clear")
            .copy_dst(img)
            .record(move |cx| {
                let i = cx.image(img)?;
                cx.commands()?.clear_color_image(i, [1.0; 4]);
                Ok(())
            });
        g.output(img, Output::Readback);
        let out = runner.run(g)?.rgba8(img)?;
        assert_eq!(out.get_pixel(0, 0).0, [255; 4]);
        Ok(())
    });
}
