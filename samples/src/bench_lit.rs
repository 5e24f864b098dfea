//! `lanterna bench lit-spheres`: SCENES.md's lit-spheres through the render
//! graph and the forward lighting pass, timed as the scene prescribes (one
//! warm-up frame, then each frame submitted and waited for).

use std::path::Path;
use std::time::{Duration, Instant};

use lanterna::graph::GraphRunner;
use lanterna::Context;
use lanterna_passes::lighting::Shading;
use lanterna_passes::lit_spheres::LitSpheres;

/// What one run measured.
#[derive(Debug, Clone)]
pub struct LitSpheresReport {
    /// `lanterna` or `raw-ash`, with `-generic` for the generic shaders.
    pub renderer: &'static str,
    /// Device name.
    pub device: String,
    /// From process start to the end of the warm-up frame.
    pub first_frame: Duration,
    /// Frame times.
    pub frames: Vec<Duration>,
    /// Peak resident memory (VmHWM), in KiB, when known.
    pub peak_kib: Option<u64>,
}

impl LitSpheresReport {
    fn sorted(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self.frames.iter().map(|d| d.as_secs_f64() * 1e3).collect();
        v.sort_by(|a, b| a.total_cmp(b));
        v
    }

    /// Median frame time, ms.
    pub fn median_ms(&self) -> f64 {
        let v = self.sorted();
        v.get(v.len() / 2).copied().unwrap_or(0.0)
    }

    /// As text.
    pub fn text(&self) -> String {
        let v = self.sorted();
        format!(
            "lit-spheres 1920x1080, {} on {}: first frame {:.1} ms after start; {} frames: median {:.2} ms, min {:.2} ms, max {:.2} ms; peak memory {}",
            self.renderer,
            self.device,
            self.first_frame.as_secs_f64() * 1e3,
            v.len(),
            self.median_ms(),
            v.first().copied().unwrap_or(0.0),
            v.last().copied().unwrap_or(0.0),
            self.peak_kib.map(|k| format!("{} MiB", k / 1024)).unwrap_or_else(|| "unknown".into()),
        )
    }

    /// As JSON.
    pub fn json(&self) -> String {
        let v = self.sorted();
        serde_json::json!({
            "scene": "lit-spheres",
            "renderer": self.renderer,
            "device": self.device,
            "first_frame_ms": self.first_frame.as_secs_f64() * 1e3,
            "frames": v.len(),
            "median_ms": self.median_ms(),
            "min_ms": v.first(),
            "max_ms": v.last(),
            "peak_kib": self.peak_kib,
        })
        .to_string()
    }
}

/// Peak resident memory of this process (Linux), KiB.
pub fn peak_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Renders lit-spheres `frames` times after a warm-up; writes the last
/// frame to `out` when given.
pub fn run(
    ctx: &Context,
    started: Instant,
    frames: usize,
    out: Option<&Path>,
    shading: Shading,
) -> Result<LitSpheresReport, String> {
    let e = |e: lanterna::Error| e.to_string();
    let scene = LitSpheres::with_shading(ctx, 1920, 1080, shading).map_err(e)?;
    let mut runner = GraphRunner::new(ctx).map_err(e)?;
    let (warm, _) = scene.frame(false);
    runner.run(warm).map_err(e)?;
    runner.wait_idle().map_err(e)?;
    let first_frame = started.elapsed();
    let mut times = Vec::with_capacity(frames);
    for _ in 0..frames {
        let t = Instant::now();
        let (g, _) = scene.frame(false);
        runner.run(g).map_err(e)?;
        runner.wait_idle().map_err(e)?;
        times.push(t.elapsed());
    }
    if let Some(path) = out {
        let (g, color) = scene.frame(true);
        let image = runner.run(g).map_err(e)?.rgba8(color).map_err(e)?;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
        }
        image
            .save(path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(LitSpheresReport {
        renderer: match shading {
            Shading::Specialized => "lanterna",
            Shading::Generic => "lanterna-generic",
        },
        device: ctx.device_info().name.clone(),
        first_frame,
        frames: times,
        peak_kib: peak_kib(),
    })
}

/// The same scene hand-written against ash (the `lanterna-baseline` crate).
pub fn run_baseline(
    started: Instant,
    frames: usize,
    out: Option<&Path>,
    shading: Shading,
) -> Result<LitSpheresReport, String> {
    let specialized = shading == Shading::Specialized;
    let m = lanterna_baseline::run_lit_spheres(started, frames, out.is_some(), specialized)?;
    if let (Some(path), Some(image)) = (out, &m.image) {
        image
            .save(path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(LitSpheresReport {
        renderer: if specialized {
            "raw-ash"
        } else {
            "raw-ash-generic"
        },
        device: m.device,
        first_frame: m.first_frame,
        frames: m.frames,
        peak_kib: peak_kib(),
    })
}
