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
