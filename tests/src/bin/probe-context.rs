//! Creates a context from the environment and says what happened: `ok:
//! DEVICE` and exit 0, or `error: MESSAGE` and exit 1. The environment tests
//! run it with a broken environment (no driver, no loader, no such device).

fn main() -> std::process::ExitCode {
    match lanterna::Context::new() {
        Ok(ctx) => {
            println!("ok: {}", ctx.device_info().name);
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            println!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
