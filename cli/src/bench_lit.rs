//! `lanterna bench lit-spheres`: docs/scenes.md's lit-spheres through the render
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
    /// Each pass's GPU time in the last frame, when profiled.
    pub pass_times: Vec<lanterna::graph::PassTime>,
    /// Where the time to the first frame went (Lanterna's path only).
    pub startup: Vec<(String, Duration)>,
}

/// What `lanterna bench lit-spheres` runs.
#[derive(Debug, Clone, Copy)]
pub struct BenchOptions<'o> {
    /// Frames timed after the warm-up.
    pub frames: usize,
    /// Where to write the last frame.
    pub out: Option<&'o Path>,
    /// Generic or specialized shaders.
    pub shading: Shading,
    /// Time each pass on the GPU.
    pub profile: bool,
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

    /// The start-up steps as a table, with their share of the time to the
    /// first frame.
    pub fn startup_text(&self) -> String {
        let total = self.first_frame.as_secs_f64() * 1e3;
        let mut out = format!("time to the first frame, {total:.1} ms after main():\n");
        let mut sum = 0.0;
        for (what, d) in &self.startup {
            let ms = d.as_secs_f64() * 1e3;
            sum += ms;
            out.push_str(&format!(
                "  {ms:>8.2} ms {:>5.1} %  {what}\n",
                100.0 * ms / total.max(1e-9)
            ));
        }
        out.push_str(&format!(
            "  {:>8.2} ms {:>5.1} %  other (argument parsing, logging)\n",
            total - sum,
            100.0 * (total - sum) / total.max(1e-9)
        ));
        out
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
            "startup_ms": self.startup.iter().map(|(w, d)| serde_json::json!({
                "step": w, "ms": d.as_secs_f64() * 1e3,
            })).collect::<Vec<_>>(),
            "pass_gpu_ms": self.pass_times.iter().map(|t| serde_json::json!({
                "pass": t.pass, "ms": t.gpu.as_secs_f64() * 1e3,
            })).collect::<Vec<_>>(),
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
/// frame to `out` when given. `context_time` is how long creating `ctx`
/// took (its steps come from [`Context::startup_timings`]).
pub fn run(
    ctx: &Context,
    started: Instant,
    context_time: Duration,
    options: BenchOptions<'_>,
) -> Result<LitSpheresReport, String> {
    let e = |e: lanterna::Error| e.to_string();
    let mut startup: Vec<(String, Duration)> = ctx
        .startup_timings()
        .iter()
        .map(|(w, d)| (format!("context: {w}"), *d))
        .collect();
    let listed: Duration = startup.iter().map(|(_, d)| *d).sum();
    startup.push((
        "context: the rest (queue, command pool)".to_string(),
        context_time.saturating_sub(listed),
    ));
    let scene = LitSpheres::with_shading(ctx, 1920, 1080, options.shading).map_err(e)?;
    startup.extend(
        scene
            .startup_timings()
            .iter()
            .map(|(w, d)| (w.to_string(), *d)),
    );
    let mut clock = Instant::now();
    let mut lap = |what: &str, startup: &mut Vec<(String, Duration)>| {
        let now = Instant::now();
        startup.push((what.to_string(), now - clock));
        clock = now;
    };
    let mut runner = GraphRunner::new(ctx).map_err(e)?;
    if options.profile && !runner.set_profiling(true) {
        eprintln!("lanterna: this device has no timestamps: no per-pass GPU times");
    }
    lap("graph runner (frame slots)", &mut startup);
    let (mut warm, _) = scene.frame(false);
    runner.prepare(&mut warm).map_err(e)?;
    lap(
        "plan and pipelines (one vkCreateGraphicsPipelines)",
        &mut startup,
    );
    runner.run(warm).map_err(e)?;
    runner.wait_idle().map_err(e)?;
    lap("first frame: record, submit, render (the driver compiles its shaders here on lavapipe), wait", &mut startup);
    let first_frame = started.elapsed();
    let mut times = Vec::with_capacity(options.frames);
    for _ in 0..options.frames {
        let t = Instant::now();
        let (g, _) = scene.frame(false);
        runner.run(g).map_err(e)?;
        runner.wait_idle().map_err(e)?;
        times.push(t.elapsed());
    }
    if let Some(path) = options.out {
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
        renderer: match options.shading {
            Shading::Specialized => "lanterna",
            Shading::Generic => "lanterna-generic",
        },
        device: ctx.device_info().name.clone(),
        first_frame,
        frames: times,
        peak_kib: peak_kib(),
        pass_times: runner.pass_times().map(<[_]>::to_vec).unwrap_or_default(),
        startup,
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
        pass_times: Vec::new(),
        startup: Vec::new(),
    })
}
