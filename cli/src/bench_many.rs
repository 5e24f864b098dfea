//! `lanterna bench many-draws`: the draw-heavy scene (lanterna-passes'
//! `many_draws`) through the render graph, fed by declared draws, the
//! record closure or per-draw uniform data, or through the raw-ash
//! baseline. Each frame is submitted and waited for; the report gives the
//! frame times, the time spent compiling and recording the frame's
//! commands, and what the recorder emitted.

use std::path::Path;
use std::time::{Duration, Instant};

use lanterna::commands::CommandCounts;
use lanterna::graph::GraphRunner;
use lanterna::Context;
use lanterna_passes::many_draws::{Feed, ManyDraws, View};

/// The most draws a frame of the benchmark takes (`--draws`): a million
/// declared draws hold about half a gigabyte.
pub const MAX_DRAWS: usize = 1_000_000;

/// What `lanterna bench many-draws` runs.
#[derive(Debug, Clone, Copy)]
pub struct ManyOptions<'o> {
    /// Draws a frame.
    pub draws: usize,
    /// Passes the draws are spread over.
    pub passes: usize,
    /// Frames timed after the warm-up.
    pub frames: usize,
    /// How the per-draw data is fed (Lanterna only).
    pub feed: Feed,
    /// What the camera sees.
    pub view: View,
    /// Recording threads (Lanterna only; `None`: the runner's default).
    pub threads: Option<usize>,
    /// Where to write the last frame.
    pub out: Option<&'o Path>,
}

/// What one run measured.
#[derive(Debug, Clone)]
pub struct ManyReport {
    /// `lanterna-declared`, `lanterna-closure`, `lanterna-uniform` or `raw-ash`.
    pub renderer: String,
    /// Draws a frame.
    pub draws: usize,
    /// Passes a frame.
    pub passes: usize,
    /// Recording threads (1 for the baseline).
    pub threads: usize,
    /// Frame times, each frame submitted and waited for.
    pub frames: Vec<Duration>,
    /// Time each frame spent recording its commands (Lanterna only).
    pub recording: Vec<Duration>,
    /// Time each frame spent compiling its declared draws (Lanterna only).
    pub compile: Vec<Duration>,
    /// CPU time of the calling thread for each frame, from building the
    /// frame's data (rows, commands, graph) to its submission, the
    /// device's work not counted (lavapipe does it on the same cores).
    pub cpu: Vec<Duration>,
    /// What the last frame recorded (Lanterna only).
    pub counts: Option<CommandCounts>,
    /// Descriptor sets allocated, over the whole run (Lanterna only).
    pub sets_allocated: u64,
}

fn median(v: &[Duration]) -> f64 {
    let mut ms: Vec<f64> = v.iter().map(|d| d.as_secs_f64() * 1e3).collect();
    ms.sort_by(|a, b| a.total_cmp(b));
    ms.get(ms.len() / 2).copied().unwrap_or(0.0)
}

impl ManyReport {
    /// Median frame time, ms.
    pub fn median_ms(&self) -> f64 {
        median(&self.frames)
    }

    /// Median time recording a frame's commands, ms.
    pub fn recording_ms(&self) -> f64 {
        median(&self.recording)
    }

    /// Median CPU time to build and submit a frame, ms.
    pub fn cpu_ms(&self) -> f64 {
        median(&self.cpu)
    }

    /// Median time compiling a frame's declared draws, ms.
    pub fn compile_ms(&self) -> f64 {
        median(&self.compile)
    }

    /// As text.
    pub fn text(&self) -> String {
        let mut s = format!(
            "many-draws {} draws over {} passes, {}, {} recording thread(s): {} frames, median {:.2} ms, \
             CPU to submit {:.3} ms",
            self.draws,
            self.passes,
            self.renderer,
            self.threads,
            self.frames.len(),
            self.median_ms(),
            self.cpu_ms()
        );
        if !self.recording.is_empty() {
            s.push_str(&format!(
                ", compiling draws {:.2} ms, recording {:.2} ms",
                self.compile_ms(),
                self.recording_ms()
            ));
        }
        if let Some(c) = &self.counts {
            s.push_str(&format!(
                "; recorded {} draws, {} indirect draws, {} pipeline binds, {} set binds, {} vertex-buffer binds, \
                 {} index-buffer binds, {} pushes, {} secondary buffers, {} binds skipped; {} \
                 descriptor sets allocated",
                c.draws,
                c.indirect_draws,
                c.pipeline_binds,
                c.descriptor_set_binds,
                c.vertex_buffer_binds,
                c.index_buffer_binds,
                c.push_constants,
                c.secondary_buffers,
                c.skipped,
                self.sets_allocated
            ));
        }
        s
    }

    /// As JSON.
    pub fn json(&self) -> String {
        serde_json::json!({
            "scene": "many-draws",
            "renderer": self.renderer,
            "draws": self.draws,
            "passes": self.passes,
            "threads": self.threads,
            "frames": self.frames.len(),
            "median_ms": self.median_ms(),
            "cpu_ms": self.cpu_ms(),
            "recording_ms": self.recording_ms(),
            "compile_ms": self.compile_ms(),
            "draws_recorded": self.counts.map(|c| c.draws),
            "indirect_draws_recorded": self.counts.map(|c| c.indirect_draws),
            "pipeline_binds": self.counts.map(|c| c.pipeline_binds),
            "sets_allocated": self.sets_allocated,
        })
        .to_string()
    }
}

/// Renders the scene through Lanterna's graph: one warm-up frame, then
/// `frames` timed ones.
pub fn run(ctx: &Context, options: ManyOptions<'_>) -> Result<ManyReport, String> {
    let e = |e: lanterna::Error| e.to_string();
    let mut scene = ManyDraws::new(ctx).map_err(e)?;
    scene.set_view(options.view).map_err(e)?;
    let mut runner = GraphRunner::new(ctx).map_err(e)?;
    if let Some(t) = options.threads {
        runner.set_recording_threads(t);
    }
    let mut frames = Vec::with_capacity(options.frames);
    let mut recording = Vec::with_capacity(options.frames);
    let mut compile = Vec::with_capacity(options.frames);
    let mut cpu = Vec::with_capacity(options.frames);
    for f in 0..=options.frames {
        let last = f == options.frames;
        let t = Instant::now();
        let built = std::time::Instant::now();
        let (graph, color) = scene
            .frame_mut(
                options.draws,
                options.passes,
                f as u64,
                options.feed,
                last && options.out.is_some(),
            )
            .map_err(e)?;
        let built = built.elapsed();
        let out = runner.run(graph).map_err(e)?;
        let submitted = built + runner.cpu_time();
        runner.wait_idle().map_err(e)?;
        if f > 0 {
            cpu.push(submitted);
            frames.push(t.elapsed());
            recording.push(runner.recording_time());
            compile.push(runner.compile_time());
        }
        if let (true, Some(path)) = (last, options.out) {
            let image = out.rgba8(color).map_err(e)?;
            image
                .save(path)
                .map_err(|e| format!("{}: {e}", path.display()))?;
        }
    }
    Ok(ManyReport {
        renderer: format!("lanterna-{}", options.feed.name()),
        draws: options.draws,
        passes: options.passes,
        threads: runner.recording_threads(),
        frames,
        recording,
        compile,
        cpu,
        counts: Some(runner.command_counts()),
        sets_allocated: runner.descriptor_stats().allocated,
    })
}

/// Which raw-ash twin draws the scene (`--baseline`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Twin {
    /// A push and a `vkCmdDrawIndexed` a draw.
    RawAsh,
    /// Rows in a storage buffer, one `vkCmdDrawIndexedIndirect`.
    Indirect,
    /// The same after a culling dispatch, one `vkCmdDrawIndexedIndirectCount`.
    IndirectFrustum,
}

impl Twin {
    /// Every twin.
    pub const ALL: [Twin; 3] = [Twin::RawAsh, Twin::Indirect, Twin::IndirectFrustum];

    /// The name `--baseline` takes.
    pub fn name(self) -> &'static str {
        match self {
            Twin::RawAsh => "raw-ash",
            Twin::Indirect => "raw-ash-indirect",
            Twin::IndirectFrustum => "raw-ash-indirect-frustum",
        }
    }
}

/// The same scene through a raw-ash baseline.
pub fn run_baseline(
    started: Instant,
    options: ManyOptions<'_>,
    twin: Twin,
) -> Result<ManyReport, String> {
    let run = lanterna_baseline::ManyRun {
        draws: options.draws,
        passes: options.passes,
        frames: options.frames,
        readback: options.out.is_some(),
        view_proj: options.view.view_proj().to_cols_array(),
    };
    let m = match twin {
        Twin::RawAsh => lanterna_baseline::run_many_draws(started, &run)?,
        Twin::Indirect => lanterna_baseline::run_many_indirect(started, &run, false)?,
        Twin::IndirectFrustum => lanterna_baseline::run_many_indirect(started, &run, true)?,
    };
    if let (Some(path), Some(image)) = (options.out, &m.image) {
        image
            .save(path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(ManyReport {
        renderer: twin.name().to_string(),
        draws: options.draws,
        passes: options.passes,
        threads: 1,
        frames: m.frames,
        recording: Vec::new(),
        compile: Vec::new(),
        cpu: m.cpu,
        counts: None,
        sets_allocated: 0,
    })
}
