//! `lanterna bench graph`: how long the render-graph compiler takes for
//! graphs of 10 to 10,000 passes of five shapes (a chain, one source read
//! by all, many feeding one, a random DAG of aliasable transients, the
//! deferred frame repeated), and what a cached plan costs a pass to
//! execute.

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

/// Fan-in: n - 1 passes each write a buffer of their own; one last pass
/// reads them all.
fn fan_in(n: usize) -> RenderGraph<'static> {
    let mut g = RenderGraph::new();
    let buffers: Vec<_> = (1..n)
        .map(|i| {
            let b = g.buffer(&format!("b{i}"), 256);
            g.add_compute_pass(&format!("p{i}")).storage_write(b);
            b
        })
        .collect();
    let out = g.buffer("sum", 256);
    let mut last = g.add_compute_pass("gather");
    for &b in &buffers {
        last = last.storage_read(b);
    }
    last.storage_write(out);
    g.output(out, Output::Export(None));
    g
}

/// A random DAG (fixed seed): each pass reads up to three resources made
/// by earlier passes and writes a new transient image or buffer; a few are
/// outputs, the rest die early and can share memory.
fn random_dag(n: usize) -> RenderGraph<'static> {
    let mut g = RenderGraph::new();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move |m: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % m as u64) as usize
    };
    let mut made: Vec<lanterna::graph::Handle> = Vec::new();
    for i in 0..n {
        let image = next(2) == 0;
        let reads: Vec<_> = if made.is_empty() {
            Vec::new()
        } else {
            // Mostly recent resources, so lifetimes stay short.
            (0..next(4))
                .map(|_| made[made.len() - 1 - next(made.len().min(16))])
                .collect()
        };
        let written: lanterna::graph::Handle = if image {
            g.image(
                &format!("t{i}"),
                ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 256, 256),
            )
            .into()
        } else {
            g.buffer(&format!("t{i}"), 4096).into()
        };
        let mut p = g.add_compute_pass(&format!("p{i}"));
        for r in reads {
            p = p.storage_read(r);
        }
        p.storage_write(written);
        if next(200) == 0 || i == n - 1 {
            g.output(written, Output::Export(None));
        }
        made.push(written);
    }
    g
}

/// The deferred frame (G-buffer of three images and depth, lighting,
/// tonemap) repeated, each copy's lighting also reading the last copy's
/// result: four passes a copy.
fn deferred(n: usize) -> RenderGraph<'static> {
    let mut g = RenderGraph::new();
    let info = |f| ImageInfo::new_2d(f, 320, 180);
    let mut previous = None;
    for k in 0..n.div_ceil(4) {
        let albedo = g.image(&format!("albedo{k}"), info(vk::Format::R8G8B8A8_UNORM));
        let normal = g.image(&format!("normal{k}"), info(vk::Format::R16G16B16A16_SFLOAT));
        let position = g.image(
            &format!("position{k}"),
            info(vk::Format::R16G16B16A16_SFLOAT),
        );
        let depth = g.image(&format!("depth{k}"), info(vk::Format::D32_SFLOAT));
        let hdr = g.image(&format!("hdr{k}"), info(vk::Format::R16G16B16A16_SFLOAT));
        let ldr = g.image(&format!("ldr{k}"), info(vk::Format::R8G8B8A8_UNORM));
        g.add_pass(&format!("gbuffer{k}"))
            .write_color(albedo, LoadOp::Clear([0.0; 4]))
            .write_color(normal, LoadOp::Clear([0.0; 4]))
            .write_color(position, LoadOp::Clear([0.0; 4]))
            .depth(depth, lanterna::graph::DepthLoad::Clear(1.0));
        let lighting = g
            .add_pass(&format!("lighting{k}"))
            .read(albedo)
            .read(normal)
            .read(position)
            .write_color(hdr, LoadOp::DontCare);
        if let Some(p) = previous {
            lighting.read(p);
        }
        g.add_pass(&format!("tonemap{k}"))
            .read(hdr)
            .write_color(ldr, LoadOp::DontCare);
        g.add_pass(&format!("overlay{k}"))
            .depth(depth, lanterna::graph::DepthLoad::Clear(1.0))
            .write_color(ldr, LoadOp::Load);
        previous = Some(ldr);
    }
    if let Some(p) = previous {
        g.output(p, Output::Export(None));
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
        "{:>7} {:>8} {:>12} {:>12}",
        "passes", "shape", "compile µs", "µs / pass"
    );
    for n in [10usize, 100, 1000, 10000] {
        for (shape, make) in [
            ("chain", chain as fn(usize) -> RenderGraph<'static>),
            ("wide", wide),
            ("fan-in", fan_in),
            ("dag", random_dag),
            ("deferred", deferred),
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
            let _ = writeln!(out, "{n:>7} {shape:>8} {m:>12.1} {:>12.3}", m / n as f64);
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
