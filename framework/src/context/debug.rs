//! Validation messages: the VK_EXT_debug_utils callback, which routes every
//! message to `log` and keeps a count and a copy of each by severity.

use std::ffi::{c_void, CStr};
use std::fmt;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use ash::vk;

/// How severe a validation message is, as the layer reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    /// Diagnostic chatter (loader and layer information).
    Verbose,
    /// Informational messages.
    Info,
    /// Something that is probably a mistake or slow.
    Warning,
    /// A violation of the Vulkan specification.
    Error,
}

impl Severity {
    fn from_vk(flags: vk::DebugUtilsMessageSeverityFlagsEXT) -> Self {
        if flags.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
            Severity::Error
        } else if flags.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING) {
            Severity::Warning
        } else if flags.contains(vk::DebugUtilsMessageSeverityFlagsEXT::INFO) {
            Severity::Info
        } else {
            Severity::Verbose
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// One message from the validation layer (or the loader).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ValidationMessage {
    /// Its severity.
    pub severity: Severity,
    /// The message id name, usually a VUID such as
    /// `VUID-VkBufferCreateInfo-size-00912`.
    pub id: String,
    /// The full text.
    pub text: String,
}

impl fmt::Display for ValidationMessage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{:?}] {}: {}", self.severity, self.id, self.text)
    }
}

/// The messages a context's debug messenger received, counted by severity.
///
/// Warnings and errors are kept in full; info and verbose messages are only
/// counted and logged. A [`Context`](crate::Context) shares its log through
/// [`Context::validation_log`](crate::Context::validation_log); the log
/// outlives the context, so messages sent while the device and the instance
/// are destroyed (leaked objects) are there too.
#[derive(Debug, Default)]
pub struct ValidationLog {
    counts: [AtomicU64; 4],
    kept: Mutex<Vec<ValidationMessage>>,
    /// Errors ever received (never reset), for strict mode's marks.
    error_seq: AtomicU64,
    /// The latest errors with their sequence numbers (at most
    /// [`RECENT_ERRORS`]).
    recent: Mutex<std::collections::VecDeque<(u64, ValidationMessage)>>,
}

/// How many of the latest errors the log keeps for strict mode.
const RECENT_ERRORS: usize = 64;

impl ValidationLog {
    /// How many messages of this severity arrived.
    pub fn count(&self, severity: Severity) -> u64 {
        self.counts[severity.index()].load(Ordering::Relaxed)
    }

    /// Warnings plus errors.
    pub fn problems(&self) -> u64 {
        self.count(Severity::Warning) + self.count(Severity::Error)
    }

    /// A copy of every warning and error received so far.
    pub fn messages(&self) -> Vec<ValidationMessage> {
        self.kept.lock().map(|m| m.clone()).unwrap_or_default()
    }

    /// Removes and returns the kept warnings and errors, and resets every
    /// count to zero.
    pub fn take(&self) -> Vec<ValidationMessage> {
        for c in &self.counts {
            c.store(0, Ordering::Relaxed);
        }
        self.kept
            .lock()
            .map(|mut m| std::mem::take(&mut *m))
            .unwrap_or_default()
    }

    /// `Ok` when no warning or error arrived; otherwise an error listing them.
    pub fn check_clean(&self) -> Result<(), ValidationFailure> {
        let messages = self.messages();
        if self.problems() == 0 {
            Ok(())
        } else {
            Err(ValidationFailure { messages })
        }
    }

    /// A mark: how many errors have ever arrived.
    pub(crate) fn error_mark(&self) -> u64 {
        self.error_seq.load(Ordering::SeqCst)
    }

    /// The errors that arrived after `mark` (the latest ones, at most
    /// [`RECENT_ERRORS`]), and how many arrived in all.
    pub(crate) fn errors_since(&self, mark: u64) -> (Vec<ValidationMessage>, u64) {
        let total = self.error_mark().saturating_sub(mark);
        let recent = self
            .recent
            .lock()
            .map(|r| {
                r.iter()
                    .filter(|(seq, _)| *seq >= mark)
                    .map(|(_, m)| m.clone())
                    .collect()
            })
            .unwrap_or_default();
        (recent, total)
    }

    fn record(&self, message: ValidationMessage) {
        self.counts[message.severity.index()].fetch_add(1, Ordering::Relaxed);
        if message.severity == Severity::Error {
            if let Ok(mut recent) = self.recent.lock() {
                let seq = self.error_seq.fetch_add(1, Ordering::SeqCst);
                if recent.len() == RECENT_ERRORS {
                    recent.pop_front();
                }
                recent.push_back((seq, message.clone()));
            }
        }
        let level = match message.severity {
            Severity::Error => log::Level::Error,
            Severity::Warning => log::Level::Warn,
            Severity::Info => log::Level::Debug,
            Severity::Verbose => log::Level::Trace,
        };
        log::log!(target: "lanterna::validation", level, "{}: {}", message.id, message.text);
        if message.severity >= Severity::Warning {
            if let Ok(mut kept) = self.kept.lock() {
                kept.push(message);
            }
        }
    }
}

/// The validation layer reported warnings or errors.
#[derive(Debug, Clone, thiserror::Error)]
#[error("the validation layer reported {} message(s):\n{}", messages.len(), list(messages))]
pub struct ValidationFailure {
    /// Every warning and error, in order of arrival.
    pub messages: Vec<ValidationMessage>,
}

fn list(messages: &[ValidationMessage]) -> String {
    messages
        .iter()
        .map(|m| format!("  {m}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The severities the messenger subscribes to.
pub(crate) fn severities() -> vk::DebugUtilsMessageSeverityFlagsEXT {
    vk::DebugUtilsMessageSeverityFlagsEXT::ERROR
        | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
        | vk::DebugUtilsMessageSeverityFlagsEXT::INFO
}

/// The message types the messenger subscribes to.
pub(crate) fn message_types() -> vk::DebugUtilsMessageTypeFlagsEXT {
    vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
        | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
        | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE
}

/// The callback the layer calls. `user_data` points at the context's
/// [`ValidationLog`], which lives as long as the instance.
pub(crate) unsafe extern "system" fn callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    // A panic must never cross this FFI boundary: catch it and drop it.
    let _ = std::panic::catch_unwind(|| {
        if data.is_null() || user_data.is_null() {
            return;
        }
        // SAFETY: the layer passes a valid callback-data struct for the
        // duration of the call; `user_data` is the `ValidationLog` the
        // instance owner keeps alive until after vkDestroyInstance.
        let (data, log) = unsafe { (&*data, &*(user_data as *const ValidationLog)) };
        let id = cstr_or_empty(data.p_message_id_name);
        let text = cstr_or_empty(data.p_message);
        let severity = demoted(Severity::from_vk(severity), &id, &text);
        log.record(ValidationMessage { severity, id, text });
    });
    vk::FALSE
}

/// A driver's remark on a valid module, which is no problem of the
/// program's, kept as information rather than a warning. One so far:
/// Mesa's SPIR-V parser (`vk_nir.c`) warns "Location must be on input,
/// output, uniform, sampler or image variable" for ray payloads and
/// callable data that glslang decorates with their GLSL `location`, which
/// SPV_KHR_ray_tracing allows and spirv-val accepts.
pub(crate) fn demoted(severity: Severity, id: &str, text: &str) -> Severity {
    let mesa_payload_location = (id.contains("vk_nir.c") || text.contains("vk_nir.c"))
        && text.contains("Location must be on input, output, uniform, sampler or image variable");
    if severity == Severity::Warning && mesa_payload_location {
        Severity::Info
    } else {
        severity
    }
}

fn cstr_or_empty(ptr: *const std::ffi::c_char) -> String {
    if ptr.is_null() {
        String::new()
    } else {
        // SAFETY: the layer's strings are NUL-terminated and live for the call.
        unsafe { CStr::from_ptr(ptr) }
            .to_string_lossy()
            .into_owned()
    }
}

/// Whether the Khronos validation layer runs under this context.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Validation {
    /// No layer: the release default.
    Off,
    /// `VK_LAYER_KHRONOS_validation` with its default checks: the debug-build
    /// default.
    On,
    /// The layer plus synchronization validation (VK_EXT_validation_features).
    Sync,
}

impl Validation {
    /// The level from `LANTERNA_VALIDATION` (`0`, `1`, `sync`, or `strict`,
    /// which is `1` plus [`ContextDesc::strict`](super::ContextDesc#structfield.strict)), if set;
    /// otherwise on in debug builds and off in release builds.
    pub fn from_env() -> Self {
        match std::env::var("LANTERNA_VALIDATION").ok().as_deref() {
            Some("0") | Some("off") => Validation::Off,
            Some("sync") => Validation::Sync,
            Some(_) => Validation::On,
            None if cfg!(debug_assertions) => Validation::On,
            None => Validation::Off,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_mesas_payload_location_remark_is_demoted() {
        let text = "../src/vulkan/runtime/vk_nir.c:58: SPIR-V offset 264: SPIR-V WARNING:\n    \
                    Location must be on input, output, uniform, sampler or image variable";
        assert_eq!(demoted(Severity::Warning, "", text), Severity::Info);
        assert_eq!(demoted(Severity::Error, "", text), Severity::Error);
        let other = "../src/vulkan/runtime/vk_nir.c:58: SPIR-V WARNING: something else";
        assert_eq!(demoted(Severity::Warning, "", other), Severity::Warning);
        let layer = "Location must be on input, output, uniform, sampler or image variable";
        assert_eq!(
            demoted(Severity::Warning, "VUID-x", layer),
            Severity::Warning,
            "the layer's own message stays a warning"
        );
    }
}
