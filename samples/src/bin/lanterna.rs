//! The `lanterna` command.
//!
//! `lanterna reflect FILE.spv [--json]` prints what a SPIR-V module takes and
//! gives: inputs, the derived vertex input state, descriptors, push
//! constants and outputs. A file that is not SPIR-V, or is truncated, exits
//! with status 2 and one line on stderr.
//!
//! `lanterna bench graph` prints the render graph's compile and execute
//! costs.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "lanterna", about = "Lanterna's command-line tools")]
struct Cli {
    #[command(subcommand)]
    command: Command,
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
    /// Run a benchmark: `graph` (render-graph compile and execute costs).
    Bench {
        /// Which benchmark.
        which: String,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Reflect { file, json } => match lanterna_samples::reflect_cmd::run(&file, json) {
            Ok(out) => {
                println!("{}", out.trim_end());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("lanterna reflect: {}", e.replace('\n', " "));
                ExitCode::from(2)
            }
        },
        Command::Bench { which } => match which.as_str() {
            "graph" => {
                let ctx = lanterna::Context::new()
                    .map_err(|e| eprintln!("no device, compile only: {e}"))
                    .ok();
                match lanterna_samples::bench_graph::run(ctx.as_ref()) {
                    Ok(table) => {
                        println!("{table}");
                        ExitCode::SUCCESS
                    }
                    Err(e) => {
                        eprintln!("lanterna bench graph: {e}");
                        ExitCode::FAILURE
                    }
                }
            }
            other => {
                eprintln!("lanterna bench: unknown benchmark '{other}' (known: graph)");
                ExitCode::from(2)
            }
        },
    }
}
