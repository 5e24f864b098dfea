//! `lanterna bench graph`: how long the render-graph compiler takes for
//! chains and wide graphs of 10 to 10,000 passes, and what a cached plan
//! costs a pass to execute.

use std::fmt::Write as _;
use std::time::Instant;

use lanterna::graph::{compile, GraphRunner, ImageInfo, LoadOp, Output, RenderGraph};
use lanterna::{vk, Context};

/// A chain: pass i reads buffer i-1 and writes buffer i.
fn chain(n: usize) -> RenderGraph<'static> {
    let mut g = RenderGraph::new();
    let buffers: Vec<_> = (0..n).map(|i| g.buffer(&format!("b{i}"), 256)).collect();
    for i in 0..n {
        let mut p = g.add_compute_pass(&format!("p{i}"));
        if i > 0 {
            p = p.storage_read(buffers[i - 1]);
        }
        p.storage_write(buffers[i]);
    }
    g.output(buffers[n - 1], Output::Export(None));
    g
}

/// A wide graph: one pass renders a source image, every other pass samples
/// it into a buffer of its own, all outputs.
fn wide(n: usize) -> RenderGraph<'static> {
    let mut g = RenderGraph::new();
    let source = g.image(
        "source",
        ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 64, 64),
    );
    g.add_pass("source")
        .write_color(source, LoadOp::Clear([0.0; 4]));
    for i in 1..n {
        let b = g.buffer(&format!("b{i}"), 256);
        g.add_compute_pass(&format!("p{i}"))
            .read(source)
            .storage_write(b);
        g.output(b, Output::Export(None));
    }
    g
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Runs the benchmark; the table as text.
pub fn run(ctx: Option<&Context>) -> Result<String, String> {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "render-graph compile time (median of repeated runs, CPU only)"
    );
    let _ = writeln!(
        out,
        "{:>7} {:>6} {:>12} {:>12}",
        "passes", "shape", "compile µs", "µs / pass"
    );
    for n in [10usize, 100, 1000, 10000] {
        for (shape, make) in [
            ("chain", chain as fn(usize) -> RenderGraph<'static>),
            ("wide", wide),
        ] {
            let repeats = if n >= 10000 { 5 } else { 25 };
            let mut times = Vec::new();
            for _ in 0..repeats {
                let g = make(n);
                let desc = g.desc().clone();
                let t = Instant::now();
                let plan = compile(&desc).map_err(|e| e.to_string())?;
                times.push(t.elapsed().as_secs_f64() * 1e6);
                std::hint::black_box(plan);
            }
            let m = median(times);
            let _ = writeln!(out, "{n:>7} {shape:>6} {m:>12.1} {:>12.3}", m / n as f64);
        }
    }
    if let Some(ctx) = ctx {
        let n = 1000;
        let mut runner = GraphRunner::new(ctx).map_err(|e| e.to_string())?;
        runner.run(chain(n)).map_err(|e| e.to_string())?; // compile + transients
        let mut times = Vec::new();
        for _ in 0..20 {
            let g = chain(n);
            let t = Instant::now();
            runner.run(g).map_err(|e| e.to_string())?;
            times.push(t.elapsed().as_secs_f64() * 1e6);
        }
        runner.wait_idle().map_err(|e| e.to_string())?;
        let m = median(times);
        let _ = writeln!(
            out,
            "\nexecuting a cached plan of {n} compute passes (record + submit, {}): {m:.0} µs, {:.2} µs / pass",
            ctx.device_info().name,
            m / n as f64
        );
    }
    Ok(out)
}
