//! The `lanterna` command.
//!
//! `lanterna reflect FILE.spv [--json]` prints what a SPIR-V module takes and
//! gives: inputs, the derived vertex input state, descriptors, push
//! constants and outputs. A file that is not SPIR-V, or is truncated, exits
//! with status 2 and one line on stderr.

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
    }
}
