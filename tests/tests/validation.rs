//! The validation check itself: it passes a clean run and fails, with the
//! layer's messages, when the layer reports anything or objects leak.

use lanterna::testing::{provoke_sync_hazard, provoke_validation_error, PROVOKED_VUID};
use lanterna::{Buffer, BufferDesc, MemoryLocation, Validation};
use lanterna_tests::{try_with_context, HarnessFailure};

#[test]
fn a_clean_run_passes() {
    try_with_context(Validation::On, |ctx| {
        let mut target = lanterna::RenderTarget::new(ctx, 16, 16)?;
        target.render(ctx, [0.0; 4], |_| Ok(()))
    })
    .unwrap();
}

#[test]
fn a_validation_error_is_caught_and_named() {
    let err = try_with_context(Validation::On, |ctx| {
        provoke_validation_error(ctx);
        Ok(())
    })
    .unwrap_err();
    let HarnessFailure::Validation(failure) = &err else {
        panic!("expected a validation failure, got {err}");
    };
    assert!(
        failure
            .messages
            .iter()
            .any(|m| m.id.contains(PROVOKED_VUID)),
        "{err}"
    );
    assert!(err.to_string().contains(PROVOKED_VUID));
}

#[test]
fn a_synchronization_hazard_is_caught_with_sync_validation() {
    let err = try_with_context(Validation::Sync, provoke_sync_hazard).unwrap_err();
    assert!(
        err.to_string().contains("SYNC-HAZARD-WRITE-AFTER-WRITE"),
        "{err}"
    );
}

#[test]
fn the_hazard_is_invisible_without_sync_validation() {
    // The same commands are valid API usage: only sync validation sees them.
    try_with_context(Validation::On, provoke_sync_hazard).unwrap();
}

#[test]
fn an_object_that_outlives_the_test_is_a_leak() {
    let err = try_with_context(Validation::On, |ctx| {
        Buffer::new(
            ctx,
            &BufferDesc {
                name: "escapes",
                size: 64,
                usage: lanterna::vk::BufferUsageFlags::VERTEX_BUFFER,
                location: MemoryLocation::GpuOnly,
            },
        )
    })
    .unwrap_err();
    assert!(
        matches!(
            err,
            HarnessFailure::Leaked {
                handles: 1,
                allocations: 1
            }
        ),
        "{err}"
    );
}

#[test]
fn a_vulkan_object_left_at_device_destruction_is_caught() {
    // Reported by the layer's object tracker while the device is destroyed,
    // after the test body: the harness keeps listening until then.
    let err = try_with_context(Validation::On, lanterna::testing::leak_a_buffer).unwrap_err();
    assert!(
        err.to_string().contains(lanterna::testing::LEAK_VUID),
        "{err}"
    );
}

/// Records a transition that claims the image is in
/// `SHADER_READ_ONLY_OPTIMAL` when it is still `UNDEFINED`: the layer
/// reports the wrong old layout when the work is submitted.
fn wrong_old_layout(ctx: &lanterna::Context, image: &lanterna::Image) -> lanterna::Result<()> {
    ctx.submit(|rec| {
        rec.transition(
            image,
            lanterna::ResourceState::SHADER_READ,
            lanterna::ResourceState::TRANSFER_SRC,
        );
        Ok(())
    })
}

fn image(ctx: &lanterna::Context) -> lanterna::Result<lanterna::Image> {
    lanterna::Image::new(
        ctx,
        &lanterna::ImageDesc::new_2d(
            "wrongly tracked",
            lanterna::vk::Format::R8G8B8A8_UNORM,
            8,
            8,
            lanterna::vk::ImageUsageFlags::TRANSFER_SRC
                | lanterna::vk::ImageUsageFlags::TRANSFER_DST
                | lanterna::vk::ImageUsageFlags::SAMPLED,
        ),
    )
}

#[test]
fn strict_mode_makes_a_validation_error_the_submit_s_error() {
    use lanterna::{Context, ContextDesc, ValidationLog};
    use std::sync::Arc;
    lanterna_tests::harness::init_logging();
    // Strict: the submit that caused the error returns it, naming the VUID.
    let log = Arc::new(ValidationLog::default());
    let ctx = Context::with_log(ContextDesc::default().strict(true), log.clone()).unwrap();
    let img = image(&ctx).unwrap();
    let err = wrong_old_layout(&ctx, &img).unwrap_err();
    let lanterna::Error::Validation {
        during,
        vuid,
        count,
        ..
    } = &err
    else {
        panic!("expected Error::Validation, got {err:?}");
    };
    assert_eq!(during, "Context::submit");
    assert!(
        vuid.contains("VUID") || vuid.contains("UNASSIGNED"),
        "{err}"
    );
    assert!(*count >= 1, "{err}");
    assert!(err.to_string().contains(vuid.as_str()), "{err}");
    let reported = log.messages();
    assert!(reported.iter().any(|m| &m.id == vuid), "{reported:?}");
    // The next, correct submission is Ok: errors do not carry over.
    ctx.submit(|rec| {
        rec.transition(
            &img,
            lanterna::ResourceState::TRANSFER_SRC,
            lanterna::ResourceState::SHADER_READ,
        );
        Ok(())
    })
    .unwrap();
    drop(img);
    drop(ctx);
    let seen = log.take();
    assert!(!seen.is_empty());

    // Not strict: the same mistake is only logged, and submit returns Ok.
    let log = Arc::new(ValidationLog::default());
    let desc = ContextDesc::default()
        .validation(Validation::On)
        .strict(false);
    let ctx = Context::with_log(desc, log.clone()).unwrap();
    let img = image(&ctx).unwrap();
    wrong_old_layout(&ctx, &img).unwrap();
    drop(img);
    drop(ctx);
    let seen = log.take();
    assert!(
        seen.iter().any(|m| m.id == *vuid),
        "the same error, logged: {seen:?}"
    );
}

#[test]
fn strict_mode_names_the_error_of_a_graph_frame() {
    use lanterna::graph::{GraphRunner, Output, RenderGraph};
    use lanterna::{Context, ContextDesc, ValidationLog};
    use std::sync::Arc;
    lanterna_tests::harness::init_logging();
    let log = Arc::new(ValidationLog::default());
    let ctx = Context::with_log(ContextDesc::default().strict(true), log.clone()).unwrap();
    let img = image(&ctx).unwrap();
    let err = {
        let mut runner = GraphRunner::new(&ctx).unwrap();
        let mut g = RenderGraph::new();
        // Imported as sampled, but it was never transitioned there.
        let h = g.import_image(
            "wrongly tracked",
            &img,
            lanterna::ResourceState::SHADER_READ,
        );
        g.add_transfer_pass("clear").copy_dst(h).record(move |cx| {
            let i = cx.image(h)?;
            cx.commands()?.clear_color_image(i, [1.0; 4]);
            Ok(())
        });
        g.output(h, Output::Readback);
        let err = runner.run(g).unwrap_err();
        runner.wait_idle().unwrap();
        err
    };
    assert!(
        matches!(&err, lanterna::Error::Validation { during, .. } if during == "a graph frame"),
        "{err:?}"
    );
    drop(img);
    drop(ctx);
    assert!(!log.take().is_empty());
}
