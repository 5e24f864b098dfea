//! `heightfield --out FILE.png [--size N]`: renders one frame headless and
//! writes the tinted, lit terrain. Exits non-zero on any error or any
//! validation message.

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut out = "heightfield.png".to_string();
    let mut size = 256u32;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match (a.as_str(), it.next()) {
            ("--out", Some(v)) => out = v.clone(),
            ("--size", Some(v)) => match v.parse() {
                Ok(n) if n > 0 => size = n,
                _ => {
                    eprintln!("heightfield: --size takes a positive number, not '{v}'");
                    return ExitCode::from(2);
                }
            },
            _ => {
                eprintln!("usage: heightfield [--out FILE.png] [--size N]");
                return ExitCode::from(2);
            }
        }
    }
    let ctx = match lanterna::Context::new() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("heightfield: {e}");
            return ExitCode::FAILURE;
        }
    };
    let log = ctx.validation_log();
    let result = heightfield::Heightfield::new(&ctx, size, size).and_then(|mut app| app.render());
    drop(ctx);
    match result {
        Ok(frame) => {
            if let Err(e) = frame.graded.save(&out) {
                eprintln!("heightfield: cannot write {out}: {e}");
                return ExitCode::FAILURE;
            }
            if let Err(e) = log.check_clean() {
                eprintln!("heightfield: {e}");
                return ExitCode::FAILURE;
            }
            println!("wrote {out}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("heightfield: {e}");
            ExitCode::FAILURE
        }
    }
}
