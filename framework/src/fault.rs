//! Fault injection: make the next (or the n-th) submission, allocation,
//! swapchain acquire or present fail with a chosen Vulkan result, so that
//! an application can prove its error paths — device loss, out of memory,
//! a lost or outdated surface — end in typed errors and a clean teardown.
//!
//! From code: [`Context::inject_fault`](crate::Context::inject_fault). From
//! the environment, for whole programs: `LANTERNA_FAULT=POINT:RESULT@N`
//! (`submit`, `allocate`, `acquire` or `present`; `device-lost`,
//! `out-of-device-memory`, `out-of-date` or `surface-lost`; the N-th call
//! from now, 1 = the next), several separated by commas.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use ash::vk;

use crate::error::{Error, Result};

/// Where a fault can be injected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultPoint {
    /// A queue submission (a graph frame or a one-shot submit).
    Submit,
    /// A memory allocation for a buffer or image.
    Allocate,
    /// Acquiring a swapchain image.
    Acquire,
    /// Presenting a swapchain image.
    Present,
    /// The device's support of a pipeline's vertex format: the next
    /// checked attribute is reported unsupported.
    VertexFormat,
}

#[derive(Debug)]
struct Pending {
    point: FaultPoint,
    countdown: u32,
    result: vk::Result,
}

/// The faults armed on one context.
#[derive(Debug, Default)]
pub(crate) struct Faults {
    armed: AtomicBool,
    pending: Mutex<Vec<Pending>>,
}

impl Faults {
    /// Faults from `LANTERNA_FAULT`, if set; a malformed value is an error.
    pub fn from_env() -> Result<Self> {
        let faults = Faults::default();
        if let Ok(spec) = std::env::var("LANTERNA_FAULT") {
            for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                let (point, result, nth) = parse(item).ok_or_else(|| Error::InvalidInput {
                    what: format!("LANTERNA_FAULT item '{item}'"),
                    why: "expected POINT:RESULT@N with POINT submit, allocate, acquire or \
                          present, RESULT device-lost, out-of-device-memory, out-of-date or \
                          surface-lost, and N ≥ 1"
                        .to_string(),
                })?;
                faults.inject(point, nth, result);
            }
        }
        Ok(faults)
    }

    /// Arms `result` for the `nth` call (1: the next) at `point`.
    pub fn inject(&self, point: FaultPoint, nth: u32, result: vk::Result) {
        let mut pending = self.pending.lock().unwrap_or_else(|p| p.into_inner());
        pending.push(Pending {
            point,
            countdown: nth.max(1),
            result,
        });
        self.armed.store(true, Ordering::Release);
    }

    /// The injected result for this call at `point`, if one is due.
    pub fn check(&self, point: FaultPoint) -> Option<vk::Result> {
        if !self.armed.load(Ordering::Acquire) {
            return None;
        }
        let mut pending = self.pending.lock().unwrap_or_else(|p| p.into_inner());
        let mut fired = None;
        for p in pending.iter_mut().filter(|p| p.point == point) {
            p.countdown -= 1;
            if p.countdown == 0 && fired.is_none() {
                fired = Some(p.result);
            }
        }
        pending.retain(|p| p.countdown > 0);
        if pending.is_empty() {
            self.armed.store(false, Ordering::Release);
        }
        if let Some(r) = fired {
            log::info!("lanterna: injected fault {r:?} at {point:?}");
        }
        fired
    }
}

fn parse(item: &str) -> Option<(FaultPoint, vk::Result, u32)> {
    let (what, nth) = item.split_once('@')?;
    let (point, result) = what.split_once(':')?;
    let point = match point {
        "submit" => FaultPoint::Submit,
        "allocate" => FaultPoint::Allocate,
        "acquire" => FaultPoint::Acquire,
        "present" => FaultPoint::Present,
        "vertex-format" => FaultPoint::VertexFormat,
        _ => return None,
    };
    let result = match result {
        "device-lost" => vk::Result::ERROR_DEVICE_LOST,
        "out-of-device-memory" => vk::Result::ERROR_OUT_OF_DEVICE_MEMORY,
        "out-of-date" => vk::Result::ERROR_OUT_OF_DATE_KHR,
        "surface-lost" => vk::Result::ERROR_SURFACE_LOST_KHR,
        "format-not-supported" => vk::Result::ERROR_FORMAT_NOT_SUPPORTED,
        _ => return None,
    };
    let nth: u32 = nth.parse().ok().filter(|n| *n >= 1)?;
    Some((point, result, nth))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nth_call_fails_once() {
        let f = Faults::default();
        f.inject(FaultPoint::Submit, 2, vk::Result::ERROR_DEVICE_LOST);
        assert_eq!(f.check(FaultPoint::Allocate), None);
        assert_eq!(f.check(FaultPoint::Submit), None);
        assert_eq!(
            f.check(FaultPoint::Submit),
            Some(vk::Result::ERROR_DEVICE_LOST)
        );
        assert_eq!(f.check(FaultPoint::Submit), None);
    }

    #[test]
    fn the_environment_syntax() {
        assert_eq!(
            parse("present:surface-lost@3"),
            Some((FaultPoint::Present, vk::Result::ERROR_SURFACE_LOST_KHR, 3))
        );
        assert_eq!(parse("submit:device-lost@0"), None);
        assert_eq!(parse("submit:oops@1"), None);
        assert_eq!(parse("submit"), None);
    }
}
