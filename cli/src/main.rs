//! The `lanterna` command.
//!
//! `lanterna reflect FILE.spv [--json]` prints what a SPIR-V module takes and
//! gives: inputs, the derived vertex input state, descriptors, push
//! constants and outputs. A file that is not SPIR-V, or is truncated, exits
//! with status 2 and one line on stderr.
//!
//! `lanterna render SCENE.toml -o out.png [--width W --height H]` renders a
//! scene file headless; `--window` shows it in a window instead (drag to
//! orbit, wheel to zoom, Esc to quit; `--vsync off`, `--exit-after N`,
//! `--screenshot PNG`; `--watch` loads the scene again whenever it or a
//! file beside it is saved).
//!
//! `lanterna bench graph` prints the render graph's compile and execute
//! costs; `lanterna bench lit-spheres [--frames 60] [--out PNG] [--json]`
//! times docs/scenes.md's standard scene; `lanterna bench spec` what
//! specialization constants cost on the GLSL path.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "lanterna", about = "Lanterna's command-line tools")]
struct Cli {
    #[command(subcommand)]
    command: Command,
    #[command(flatten)]
    cache: lanterna_app::CacheArgs,
}

#[derive(Subcommand)]
enum Command {
    /// Reflect a SPIR-V module.
    Reflect {
        /// The .spv file.
        file: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Render a scene file headless to a PNG.
    Render {
        /// The scene (TOML).
        scene: PathBuf,
        /// The PNG to write (headless; required without --window).
        #[arg(short = 'o', long = "out", required_unless_present = "window")]
        out: Option<PathBuf>,
        /// Override the scene's width.
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
        width: Option<u32>,
        /// Override the scene's height.
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
        height: Option<u32>,
        /// Render this many frames and report their times.
        #[arg(long, default_value_t = 1)]
        frames: usize,
        /// Write the frame's render graph (Graphviz dot) here.
        #[arg(long)]
        dot: Option<PathBuf>,
        /// Print each pass's GPU time (timestamp queries) of the last frame.
        #[arg(long)]
        profile: bool,
        /// With --window: load the scene again when it or a file beside it
        /// changes (a broken edit is printed once; the last good scene
        /// stays).
        #[arg(long, requires = "window")]
        watch: bool,
        #[command(flatten)]
        window: lanterna_app::window::WindowArgs,
        /// The most instances the scene may place (default 1,048,576; a
        /// glTF mesh's primitives count one each).
        #[arg(long, value_name = "N")]
        max_instances: Option<u64>,
        /// The most vertices the scene may build over all instances
        /// (default 33,554,432).
        #[arg(long, value_name = "N")]
        max_vertices: Option<u64>,
        /// The most triangles the scene may build over all instances
        /// (default 16,777,216).
        #[arg(long, value_name = "N")]
        max_triangles: Option<u64>,
    },
    /// Run a benchmark: graph (render-graph compile and execute costs),
    /// lit-spheres (docs/scenes.md's standard scene), many-draws (N cubes,
    /// each its own draw), rt, spec or gltf-chain (loading a chain of
    /// nodes).
    Bench {
        /// Which benchmark.
        which: String,
        /// Frames to time after the warm-up (lit-spheres).
        #[arg(long, default_value_t = 60)]
        frames: usize,
        /// Write the last frame here (lit-spheres).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print JSON (lit-spheres).
        #[arg(long)]
        json: bool,
        /// Run the hand-written baseline instead: raw-ash (lit-spheres).
        #[arg(long)]
        baseline: Option<String>,
        /// Draw with the generic lighting shaders instead of the variant
        /// specialized for the scene (lit-spheres, either renderer).
        #[arg(long)]
        generic: bool,
        /// Print each pass's GPU time of the last frame (lit-spheres).
        #[arg(long)]
        profile: bool,
        /// Print where the time to the first frame went (lit-spheres).
        #[arg(long)]
        startup: bool,
        /// Draws a frame (many-draws).
        #[arg(long, default_value_t = 1000)]
        draws: usize,
        /// Passes the draws are spread over (many-draws).
        #[arg(long, default_value_t = 1)]
        passes: usize,
        /// How per-draw data is fed: declared, closure, uniform, named,
        /// indirect or indirect-frustum (many-draws).
        #[arg(long, default_value = "declared")]
        feed: String,
        /// What the camera sees: all of the grid, or a quarter (many-draws).
        #[arg(long, default_value = "all")]
        view: String,
        /// Threads recording declared draws (many-draws; default: the cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Spheres in the top level (rt).
        #[arg(long, default_value_t = 1000,
              value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
        instances: u32,
        /// The occlusion image's side (rt).
        #[arg(long, default_value_t = 128,
              value_parser = clap::value_parser!(u32).range(8..=4096))]
        size: u32,
        /// Occlusion rays a pixel: STRATA² (rt).
        #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=64))]
        strata: u32,
        /// What rt times: refit (the top level refitted --frames times),
        /// occlusion or shadows (--frames frames of that pass) or
        /// both (refits and occlusion).
        #[arg(long, default_value = "both")]
        part: String,
    },
}

/// `println!` that stops quietly when stdout is closed (`lanterna reflect
/// x.spv | head`) instead of panicking.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

/// `print!`, as [`say!`].
macro_rules! say_raw {
    ($($t:tt)*) => {{
        use std::io::Write;
        let _ = write!(std::io::stdout(), $($t)*);
    }};
}

fn main() -> ExitCode {
    let started = std::time::Instant::now();
    lanterna_app::quiet_library_backtraces();
    let cli = Cli::parse();
    // Warnings (a pipeline cache not saved, a glTF's ignored extensions)
    // reach stderr as in the samples.
    lanterna_app::init_logging();
    cli.cache.apply();
    match cli.command {
        Command::Reflect { file, json } => match lanterna_cli::reflect_cmd::run(&file, json) {
            Ok(out) => {
                say!("{}", out.trim_end());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("lanterna reflect: {}", e.replace('\n', " "));
                ExitCode::from(2)
            }
        },
        Command::Render {
            scene,
            out,
            width,
            height,
            frames,
            dot,
            profile,
            watch,
            window,
            max_instances,
            max_vertices,
            max_triangles,
        } => {
            let _ = BUDGET.set(lanterna_scene::SceneBudget {
                max_instances,
                max_vertices,
                max_triangles,
            });
            let done = if window.window {
                window_scene(&scene, (width, height), frames, dot, &window, watch)
            } else {
                let out = out.unwrap_or_default();
                lanterna_app::check_output_path(&out)
                    .map_err(|e| Failed::input(e.to_string()))
                    .and_then(|()| {
                        render_scene(
                            &scene,
                            &out,
                            (width, height),
                            frames,
                            dot.as_deref(),
                            profile,
                        )
                    })
            };
            match done {
                Ok(()) => ExitCode::SUCCESS,
                Err(Failed { code, message }) => {
                    eprintln!("lanterna render: {message}");
                    ExitCode::from(code)
                }
            }
        }
        Command::Bench {
            which,
            frames,
            out,
            json,
            baseline,
            generic,
            profile,
            startup,
            draws,
            passes,
            feed,
            view,
            threads,
            instances,
            size,
            strata,
            part,
        } => match which.as_str() {
            "many-draws" => {
                use lanterna_passes::many_draws::{Feed, View};
                let Some(feed) = Feed::ALL.into_iter().find(|f| f.name() == feed) else {
                    let known: Vec<_> = Feed::ALL.iter().map(|f| f.name()).collect();
                    eprintln!(
                        "lanterna bench many-draws: unknown feed '{feed}' (known: {})",
                        known.join(", ")
                    );
                    return ExitCode::from(2);
                };
                let Some(view) = View::ALL.into_iter().find(|v| v.name() == view) else {
                    eprintln!(
                        "lanterna bench many-draws: unknown view '{view}' (known: all, quarter, walled)"
                    );
                    return ExitCode::from(2);
                };
                if draws > lanterna_cli::bench_many::MAX_DRAWS {
                    eprintln!(
                        "lanterna bench many-draws: --draws {draws} is more than {}",
                        lanterna_cli::bench_many::MAX_DRAWS
                    );
                    return ExitCode::from(2);
                }
                let options = lanterna_cli::bench_many::ManyOptions {
                    draws,
                    passes: passes.max(1),
                    frames,
                    feed,
                    view,
                    threads,
                    out: out.as_deref(),
                };
                let twin = baseline.as_deref().map(|b| {
                    lanterna_cli::bench_many::Twin::ALL
                        .into_iter()
                        .find(|t| t.name() == b)
                        .ok_or(b)
                });
                let result = match twin {
                    Some(Ok(twin)) => lanterna_cli::bench_many::run_baseline(started, options, twin),
                    Some(Err(other)) => Err(format!(
                        "unknown baseline '{other}' (known: raw-ash, raw-ash-indirect, raw-ash-indirect-frustum)"
                    )),
                    None => lanterna::Context::with_desc(lanterna_app::program_context_desc())
                        .map_err(|e| e.to_string())
                        .and_then(|ctx| lanterna_cli::bench_many::run(&ctx, options)),
                };
                match result {
                    Ok(report) => {
                        say!("{}", if json { report.json() } else { report.text() });
                        ExitCode::SUCCESS
                    }
                    Err(e) => {
                        eprintln!("lanterna bench many-draws: {e}");
                        ExitCode::FAILURE
                    }
                }
            }
            "lit-spheres" => {
                let shading = if generic {
                    lanterna_passes::lighting::Shading::Generic
                } else {
                    lanterna_passes::lighting::Shading::Specialized
                };
                let result = match baseline.as_deref() {
                    Some("raw-ash") => lanterna_cli::bench_lit::run_baseline(
                        started,
                        frames,
                        out.as_deref(),
                        shading,
                    ),
                    Some(other) => Err(format!("unknown baseline '{other}' (known: raw-ash)")),
                    None => {
                        let t = std::time::Instant::now();
                        lanterna::Context::with_desc(lanterna_app::program_context_desc())
                            .map_err(|e| e.to_string())
                            .and_then(|ctx| {
                                let options = lanterna_cli::bench_lit::BenchOptions {
                                    frames,
                                    out: out.as_deref(),
                                    shading,
                                    profile,
                                };
                                lanterna_cli::bench_lit::run(&ctx, started, t.elapsed(), options)
                            })
                    }
                };
                match result {
                    Ok(report) => {
                        say!("{}", if json { report.json() } else { report.text() });
                        if startup && !json {
                            say_raw!("{}", report.startup_text());
                        }
                        if profile && !json && !report.pass_times.is_empty() {
                            say_raw!("{}", lanterna::graph::format_pass_times(&report.pass_times));
                        }
                        ExitCode::SUCCESS
                    }
                    Err(e) => {
                        eprintln!("lanterna bench lit-spheres: {e}");
                        ExitCode::FAILURE
                    }
                }
            }
            "rt" => {
                use lanterna_baseline::TracedPass as P;
                let (refits, traced, pass) = match part.as_str() {
                    "refit" => (frames, 0, P::Occlusion),
                    "occlusion" => (0, frames, P::Occlusion),
                    "shadows" => (0, frames, P::Shadows),
                    "both" => (frames, frames, P::Occlusion),
                    other => {
                        eprintln!(
                            "lanterna bench rt: unknown part '{other}' (known: refit, occlusion, shadows, both)"
                        );
                        return ExitCode::from(2);
                    }
                };
                let run = lanterna_baseline::RtRun {
                    instances: instances as usize,
                    refits,
                    frames: traced,
                    pass,
                    size,
                    strata,
                };
                let report = match baseline.as_deref() {
                    Some("raw-ash") => lanterna_cli::bench_rt::run_raw(&run),
                    Some(other) => Err(format!("unknown baseline '{other}' (known: raw-ash)")),
                    None => lanterna::Context::with_desc(lanterna_app::program_context_desc())
                        .and_then(|ctx| lanterna_cli::bench_rt::run(&ctx, &run))
                        .map_err(|e| e.to_string()),
                };
                match report {
                    Ok(r) => {
                        say!("{}", r.json());
                        ExitCode::SUCCESS
                    }
                    Err(e) => {
                        eprintln!("lanterna bench rt: {e}");
                        ExitCode::FAILURE
                    }
                }
            }
            "spec" => {
                let table = lanterna::Context::with_desc(lanterna_app::program_context_desc())
                    .and_then(|ctx| lanterna_cli::bench_spec::run(&ctx));
                match table {
                    Ok(table) => {
                        say!("{table}");
                        ExitCode::SUCCESS
                    }
                    Err(e) => {
                        eprintln!("lanterna bench spec: {e}");
                        ExitCode::FAILURE
                    }
                }
            }
            "gltf-chain" => match lanterna_cli::bench_load::run() {
                Ok(table) => {
                    say!("{table}");
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("lanterna bench gltf-chain: {e}");
                    ExitCode::FAILURE
                }
            },
            "graph" => {
                let ctx = lanterna::Context::with_desc(lanterna_app::program_context_desc())
                    .map_err(|e| eprintln!("no device, compile only: {e}"))
                    .ok();
                let tables = lanterna_cli::bench_graph::run(ctx.as_ref())
                    .and_then(|a| Ok(a + &lanterna_cli::bench_graph_sync::run()?));
                match tables {
                    Ok(table) => {
                        say!("{table}");
                        ExitCode::SUCCESS
                    }
                    Err(e) => {
                        eprintln!("lanterna bench graph: {e}");
                        ExitCode::FAILURE
                    }
                }
            }
            other => {
                eprintln!(
                    "lanterna bench: unknown benchmark '{other}' (known: graph, lit-spheres, many-draws, rt, spec)"
                );
                ExitCode::from(2)
            }
        },
    }
}

/// Why `lanterna render` stopped: `code` 2 for bad input (the scene file,
/// what it names, the options), 1 for what fails after the input was
/// accepted (the device, the window, writing the image).
struct Failed {
    code: u8,
    message: String,
}

impl Failed {
    fn input(message: String) -> Self {
        Failed { code: 2, message }
    }

    fn device(e: impl ToString) -> Self {
        Failed {
            code: 1,
            message: e.to_string(),
        }
    }
}

/// The scene budget `render` was given (its --max-* options).
static BUDGET: std::sync::OnceLock<lanterna_scene::SceneBudget> = std::sync::OnceLock::new();

fn load_scene(
    scene: &std::path::Path,
    width: Option<u32>,
    height: Option<u32>,
) -> Result<lanterna_scene::Scene, Failed> {
    let path = scene;
    let scene = lanterna_scene::load_sized(path, width, height)
        .map_err(|e| Failed::input(e.to_string()))?;
    scene
        .check_budget(path, &BUDGET.get().copied().unwrap_or_default())
        .map_err(|e| Failed::input(e.to_string()))?;
    for w in scene.warnings() {
        eprintln!("{w}");
    }
    Ok(scene)
}

/// `render --window`: the scene in a window with an orbit camera.
fn window_scene(
    scene: &std::path::Path,
    (width, height): (Option<u32>, Option<u32>),
    frames: usize,
    dot: Option<PathBuf>,
    args: &lanterna_app::window::WindowArgs,
    watch: bool,
) -> Result<(), Failed> {
    let s = load_scene(scene, width, height)?;
    let mut options = args.options(
        &format!("lanterna: {}", scene.display()),
        s.size.0,
        s.size.1,
    );
    options.dot = dot;
    if options.exit_after.is_none() && frames > 1 {
        options.exit_after = Some(frames as u64);
    }
    if watch {
        lanterna_app::window::show_scene_watched(scene, (width, height), &s, &options)
            .map_err(Failed::device)?;
    } else {
        lanterna_app::window::show_scene(&s, &options).map_err(Failed::device)?;
    }
    Ok(())
}

fn render_scene(
    scene: &std::path::Path,
    out: &std::path::Path,
    (width, height): (Option<u32>, Option<u32>),
    frames: usize,
    dot: Option<&std::path::Path>,
    profile: bool,
) -> Result<(), Failed> {
    let s = load_scene(scene, width, height)?;
    let ctx = lanterna::Context::with_desc(lanterna_app::program_context_desc())
        .map_err(Failed::device)?;
    let (image, stats) = lanterna_scene::render_frames_with(
        &ctx,
        &s,
        frames,
        dot,
        lanterna_passes::lighting::Shading::Specialized,
        profile,
    )
    .map_err(Failed::device)?;
    if profile && !stats.pass_times.is_empty() {
        say_raw!("{}", lanterna::graph::format_pass_times(&stats.pass_times));
        if let Some(o) = stats.overlap {
            say!(
                "overlap bound: serial {:.3} ms, critical path {:.3} ms, with this plan's queues {:.3} ms (a second queue could save {:.0} % at best)",
                o.serial,
                o.critical_path,
                o.with_lanes,
                100.0 * (1.0 - o.critical_path / o.serial.max(1e-12))
            );
        }
    }
    if !stats.frames.is_empty() {
        let mut ms: Vec<f64> = stats.frames.iter().map(|d| d.as_secs_f64() * 1e3).collect();
        ms.sort_by(|a, b| a.total_cmp(b));
        say!(
            "{} frames: median {:.2} ms, min {:.2} ms, max {:.2} ms",
            ms.len(),
            ms[ms.len() / 2],
            ms[0],
            ms[ms.len() - 1]
        );
    }
    if let Some(d) = dot {
        say!("wrote {}", d.display());
    }
    lanterna_app::finish(&ctx, &image, out).map_err(Failed::device)
}
