//! `lanterna bench graph`, second part: what the barrier verifier costs
//! (and that it grows linearly), what the memory-saving order saves, and
//! what history images and the async lane cost the compiler.

use std::fmt::Write as _;
use std::time::Instant;

use lanterna::graph::{
    compile, compile_with, memory, CompileOptions, HistoryInit, ImageInfo, LoadOp, Order, Output,
    Queues, RenderGraph,
};
use lanterna::vk;

/// `passes` passes, each writing two new transients (an image and a
/// buffer) and reading up to three of the last sixteen: 2 × `passes`
/// resources.
fn two_per_pass(passes: usize) -> RenderGraph<'static> {
    let mut g = RenderGraph::new();
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move |m: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % m.max(1) as u64) as usize
    };
    let mut made: Vec<lanterna::graph::Handle> = Vec::new();
    for i in 0..passes {
        let image = g.image(
            &format!("i{i}"),
            ImageInfo::new_2d(vk::Format::R8G8B8A8_UNORM, 64, 64),
        );
        let buffer = g.buffer(&format!("b{i}"), 1024);
        let mut p = g.add_compute_pass(&format!("p{i}"));
        for _ in 0..next(4) {
            if let Some(&r) = made
                .len()
                .checked_sub(1 + next(made.len().min(16)))
                .map(|k| &made[k])
            {
                p = p.storage_read(r);
            }
        }
        let _ = p.storage_write(image).storage_write(buffer);
        if next(50) == 0 || i == passes - 1 {
            g.output(image, Output::Export(None));
        }
        made.push(image.into());
        made.push(buffer.into());
    }
    g
}

/// `chains` independent chains declared all draws first: each clears a
/// 1024² image and blits it into a 64² thumbnail (an output).
fn draw_blit_chains(chains: usize) -> RenderGraph<'static> {
    let mut g = RenderGraph::new();
    let format = vk::Format::R8G8B8A8_UNORM;
    let big: Vec<_> = (0..chains)
        .map(|i| g.image(&format!("big{i}"), ImageInfo::new_2d(format, 1024, 1024)))
        .collect();
    for (i, &b) in big.iter().enumerate() {
        g.add_pass(&format!("draw{i}"))
            .write_color(b, LoadOp::Clear([0.5; 4]));
    }
    for (i, &b) in big.iter().enumerate() {
        let thumb = g.image(&format!("thumb{i}"), ImageInfo::new_2d(format, 64, 64));
        g.add_transfer_pass(&format!("blit{i}"))
            .copy_src(b)
            .copy_dst(thumb);
        g.output(thumb, Output::Readback);
    }
    g
}

/// `passes` passes over 20 history images: each pass samples one
/// history's last frame and a transient, and writes another transient;
/// every history's current image is written once; 30 passes spread over
/// the graph ask for the async queue.
fn with_histories(passes: usize) -> RenderGraph<'static> {
    let mut g = RenderGraph::new();
    let info = ImageInfo::new_2d(vk::Format::R16G16B16A16_SFLOAT, 128, 128);
    let histories: Vec<_> = (0..20)
        .map(|i| g.history_image(&format!("h{i}"), info, HistoryInit::Clear([0.0; 4])))
        .collect();
    let mut last = None;
    for i in 0..passes {
        let t = g.image(&format!("t{i}"), info);
        let h = histories[i % 20];
        let mut p = g.add_compute_pass(&format!("p{i}")).read(h.previous);
        if let Some(l) = last {
            p = p.read(l);
        }
        if i < 20 {
            p = p.storage_write(h.current);
        }
        if i % (passes / 30).max(1) == 1 {
            p = p.on_async_queue();
        }
        let _ = p.storage_write(t);
        last = Some(t);
    }
    if let Some(l) = last {
        g.output(l, Output::Export(None));
    }
    g
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn time(repeats: usize, mut f: impl FnMut() -> Result<(), String>) -> Result<f64, String> {
    let mut times = Vec::new();
    for _ in 0..repeats {
        let t = Instant::now();
        f()?;
        times.push(t.elapsed().as_secs_f64() * 1e6);
    }
    Ok(median(times))
}

/// The table as text.
pub fn run() -> Result<String, String> {
    let mut out = String::new();
    let _ = writeln!(out, "\nbarrier verifier (Plan::verify, median)");
    let _ = writeln!(
        out,
        "{:>7} {:>10} {:>10} {:>12} {:>12}",
        "passes", "resources", "barriers", "verify µs", "µs / pass"
    );
    for passes in [200usize, 2000, 20000] {
        let g = two_per_pass(passes);
        let desc = g.desc().clone();
        let plan = compile(&desc).map_err(|e| e.to_string())?;
        let barriers: usize = plan.barriers.iter().map(Vec::len).sum();
        let repeats = if passes >= 20000 { 5 } else { 25 };
        let m = time(repeats, || plan.verify(&desc).map_err(|e| e.to_string()))?;
        let _ = writeln!(
            out,
            "{passes:>7} {:>10} {barriers:>10} {m:>12.1} {:>12.3}",
            desc.resources.len(),
            m / passes as f64
        );
    }
    let _ = writeln!(
        out,
        "\nmemory-saving order, six draw→blit chains of 1024² images declared all draws first"
    );
    let g = draw_blit_chains(6);
    let desc = g.desc().clone();
    let need = |r| memory::estimate(&desc.resources[r]);
    let _ = writeln!(
        out,
        "{:>12} {:>14} {:>14} {:>9}",
        "order", "peak_live KiB", "aliased KiB", "barriers"
    );
    for order in [Order::Declaration, Order::MemorySaving] {
        let plan = compile_with(&desc, &need, order).map_err(|e| e.to_string())?;
        let barriers: usize =
            plan.barriers.iter().map(Vec::len).sum::<usize>() + plan.final_barriers.len();
        let _ = writeln!(
            out,
            "{:>12} {:>14} {:>14} {barriers:>9}",
            format!("{order:?}"),
            plan.memory.peak_live / 1024,
            plan.memory.aliased_bytes / 1024
        );
    }
    let _ = writeln!(
        out,
        "\ncompile with 20 history images and 30 async passes (median; async lane on another family)"
    );
    let _ = writeln!(
        out,
        "{:>7} {:>12} {:>12} {:>12} {:>9}",
        "passes", "compile µs", "µs / pass", "submissions", "releases"
    );
    for passes in [100usize, 1000, 10000] {
        let g = with_histories(passes);
        let desc = g.desc().clone();
        let repeats = if passes >= 10000 { 5 } else { 25 };
        let options = CompileOptions {
            queues: Queues {
                main_family: 0,
                async_family: Some(1),
            },
            ..Default::default()
        };
        let need = |r| memory::estimate(&desc.resources[r]);
        let mut plan = None;
        let m = time(repeats, || {
            plan = Some(compile_with(&desc, &need, options).map_err(|e| e.to_string())?);
            Ok(())
        })?;
        let plan = plan.ok_or("no plan")?;
        let _ = writeln!(
            out,
            "{passes:>7} {m:>12.1} {:>12.3} {:>12} {:>9}",
            m / passes as f64,
            plan.submissions.len(),
            plan.releases.iter().map(Vec::len).sum::<usize>() + plan.start_releases.len()
        );
    }
    Ok(out)
}
