//! A Vulkan context for tests, checked for validation messages and leaks.

use std::sync::{Arc, Once};

use lanterna::{Context, ContextDesc, Validation, ValidationFailure, ValidationLog};

/// Why a test's use of the device failed.
#[derive(Debug, thiserror::Error)]
pub enum HarnessFailure {
    /// Lanterna returned an error.
    #[error("lanterna error: {0}")]
    Lanterna(#[from] lanterna::Error),
    /// The validation layer reported warnings or errors, during the test or
    /// while the device and instance were destroyed (leaked objects).
    #[error(transparent)]
    Validation(#[from] ValidationFailure),
    /// Objects made in the test outlived it.
    #[error(
        "{handles} device handle(s) and {allocations} allocation(s) outlived the test: \
         every buffer, image, module and pipeline must be dropped before it ends"
    )]
    Leaked {
        /// Live handles to the device after the test body returned.
        handles: usize,
        /// Live memory allocations after the test body returned.
        allocations: usize,
    },
}

/// Starts `env_logger` once, so `RUST_LOG=debug cargo test` shows messages.
pub fn init_logging() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn"))
            .is_test(true)
            .try_init();
    });
}

/// The validation level tests run with: at least the plain layer;
/// synchronization validation when asked for, or when
/// `LANTERNA_VALIDATION=sync`.
fn level(sync: bool) -> Validation {
    if sync || std::env::var("LANTERNA_VALIDATION").as_deref() == Ok("sync") {
        Validation::Sync
    } else {
        Validation::On
    }
}

/// Runs `body` with a fresh context under `validation`, then destroys the
/// context and checks that nothing was leaked and that the layer reported
/// nothing, teardown included.
pub fn try_with_context<T>(
    validation: Validation,
    body: impl FnOnce(&Context) -> lanterna::Result<T>,
) -> Result<T, HarnessFailure> {
    try_with_desc(ContextDesc::default().validation(validation), body)
}

/// [`try_with_context`] with a context made from `desc` (which sets its own
/// validation level): a context that requires features, or acts as if some
/// were absent.
pub fn try_with_desc<T>(
    desc: ContextDesc,
    body: impl FnOnce(&Context) -> lanterna::Result<T>,
) -> Result<T, HarnessFailure> {
    init_logging();
    let log = Arc::new(ValidationLog::default());
    let ctx = Context::with_log(desc, log.clone())?;
    let value = body(&ctx);
    let (handles, allocations) = (ctx.live_handles(), ctx.live_allocations());
    drop(ctx);
    // Layer messages first: they explain most other failures.
    log.check_clean()?;
    let value = value?;
    if handles > 0 || allocations > 0 {
        return Err(HarnessFailure::Leaked {
            handles,
            allocations,
        });
    }
    Ok(value)
}

/// Runs `body` with a validated context (see [`try_with_context`]) and fails
/// the test, listing every message, if anything went wrong.
#[track_caller]
pub fn with_context<T>(body: impl FnOnce(&Context) -> lanterna::Result<T>) -> T {
    try_with_context(level(false), body).unwrap_or_else(|e| panic!("{e}"))
}

/// Like [`with_context`], with synchronization validation on.
#[track_caller]
pub fn with_context_sync<T>(body: impl FnOnce(&Context) -> lanterna::Result<T>) -> T {
    try_with_context(level(true), body).unwrap_or_else(|e| panic!("{e}"))
}
