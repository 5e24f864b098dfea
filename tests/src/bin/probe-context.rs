//! Creates a context from the environment, allocates one small buffer, and
//! says what happened: `ok: DEVICE` and exit status 0, or `error: MESSAGE`
//! and exit status 1. The environment tests run it with a broken
//! environment (no driver, no loader, no such device, injected faults).

fn main() -> std::process::ExitCode {
    let run = || -> lanterna::Result<String> {
        let ctx = lanterna::Context::new()?;
        let _buffer = lanterna::Buffer::new(
            &ctx,
            &lanterna::BufferDesc {
                name: "probe",
                size: 16,
                usage: lanterna::vk::BufferUsageFlags::TRANSFER_DST,
                location: lanterna::MemoryLocation::CpuToGpu,
            },
        )?;
        Ok(ctx.device_info().name.clone())
    };
    match run() {
        Ok(name) => {
            println!("ok: {name}");
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            println!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
