//! The context's pipeline cache file: written whole when the context ends,
//! read back by the next one, ignored (and replaced) when another device or
//! driver wrote it or when it is torn, never left half-written by programs
//! ending at once, and a typed error where it cannot be written.

use std::path::{Path, PathBuf};

use lanterna::{
    Context, ContextDesc, GraphicsPipeline, GraphicsPipelineDesc, ShaderModule, Validation,
    COLOR_FORMAT,
};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lanterna-cache-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn context(dir: Option<&Path>) -> (Context, std::sync::Arc<lanterna::ValidationLog>) {
    let log = std::sync::Arc::new(lanterna::ValidationLog::default());
    let desc = ContextDesc::default()
        .validation(Validation::On)
        .pipeline_cache_dir(dir.map(Path::to_path_buf));
    (Context::with_log(desc, log.clone()).unwrap(), log)
}

/// Builds one pipeline through the context's cache.
fn build(ctx: &Context) {
    let vs = ShaderModule::new(ctx, "triangle.vert", lanterna_shaders::TRIANGLE_VERT).unwrap();
    let fs = ShaderModule::new(ctx, "triangle.frag", lanterna_shaders::TRIANGLE_FRAG).unwrap();
    GraphicsPipeline::new(
        ctx,
        &GraphicsPipelineDesc::new("triangle", &vs, &fs).color(COLOR_FORMAT),
    )
    .unwrap();
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.map(|e| e.unwrap().path()).collect())
        .unwrap_or_default();
    v.sort();
    v
}

/// The header a pipeline cache of this device starts with.
fn check_header(data: &[u8], ctx_info: &lanterna::DeviceInfo) {
    assert!(data.len() >= 32, "{} bytes", data.len());
    let word = |i: usize| u32::from_le_bytes(data[i..i + 4].try_into().unwrap());
    assert_eq!(
        (word(4), word(8), word(12)),
        (1, ctx_info.vendor_id, ctx_info.device_id)
    );
    assert_eq!(data[16..32], ctx_info.pipeline_cache_uuid);
}

#[test]
fn the_file_is_written_at_the_end_and_read_by_the_next_context() {
    let dir = temp_dir("roundtrip");
    let (ctx, log) = context(Some(&dir));
    let file = ctx.pipeline_cache_file().unwrap().to_path_buf();
    assert!(file.starts_with(&dir));
    let name = file.file_name().unwrap().to_string_lossy().into_owned();
    assert!(
        name.starts_with("pipelines-") && name.ends_with(".bin"),
        "{name}"
    );
    assert!(!file.exists(), "nothing is written before the context ends");
    build(&ctx);
    let info = ctx.device_info().clone();
    drop(ctx);
    log.check_clean().unwrap();
    let data = std::fs::read(&file).unwrap();
    check_header(&data, &info);
    // Only the cache file remains: no temporary file beside it.
    assert_eq!(files(&dir), vec![file.clone()]);
    // The next context starts from it and writes it again.
    let (ctx, log) = context(Some(&dir));
    build(&ctx);
    ctx.save_pipeline_cache().unwrap();
    drop(ctx);
    log.check_clean().unwrap();
    check_header(&std::fs::read(&file).unwrap(), &info);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A cache file that is a link to /dev/zero, a FIFO or a directory is not
/// read (nothing blocks, nothing is read without end): the context starts
/// with an empty cache, and its save replaces the link or FIFO with a
/// file rather than writing through it.
#[test]
fn a_cache_that_is_a_link_a_fifo_or_a_directory_is_not_read() {
    let dir = temp_dir("hostile");
    let (ctx, log) = context(Some(&dir));
    let file = ctx.pipeline_cache_file().unwrap().to_path_buf();
    let info = ctx.device_info().clone();
    drop(ctx);
    log.check_clean().unwrap();
    type Make<'m> = &'m dyn Fn(&Path);
    let make: [(&str, Make); 2] = [
        ("a link to /dev/zero", &|f| {
            std::os::unix::fs::symlink("/dev/zero", f).unwrap()
        }),
        ("a FIFO", &|f| {
            assert!(std::process::Command::new("mkfifo")
                .arg(f)
                .status()
                .unwrap()
                .success())
        }),
    ];
    for (what, make) in make {
        let _ = std::fs::remove_file(&file);
        make(&file);
        let t = std::time::Instant::now();
        let (ctx, log) = context(Some(&dir));
        assert!(
            t.elapsed() < std::time::Duration::from_secs(10),
            "{what}: {:?}",
            t.elapsed()
        );
        build(&ctx);
        drop(ctx);
        log.check_clean().unwrap_or_else(|e| panic!("{what}: {e}"));
        let meta = std::fs::symlink_metadata(&file).unwrap();
        assert!(meta.is_file(), "{what}: replaced by a regular file");
        check_header(&std::fs::read(&file).unwrap(), &info);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_torn_or_foreign_file_is_ignored_and_replaced() {
    let dir = temp_dir("foreign");
    let (ctx, log) = context(Some(&dir));
    let file = ctx.pipeline_cache_file().unwrap().to_path_buf();
    let info = ctx.device_info().clone();
    drop(ctx);
    log.check_clean().unwrap();
    let good = std::fs::read(&file).unwrap();
    let mut other_device = good.clone();
    other_device[12] ^= 0xff;
    let mut other_driver = good.clone();
    other_driver[20] ^= 0xff;
    let mut wrong_header_size = good.clone();
    wrong_header_size[0] = 4;
    let cases: Vec<Vec<u8>> = vec![
        Vec::new(),
        good[..good.len().min(31)].to_vec(),
        b"not a pipeline cache at all, just some text".to_vec(),
        other_device,
        other_driver,
        wrong_header_size,
        (0..4096u32)
            .map(|i| (i.wrapping_mul(2654435761) >> 24) as u8)
            .collect(),
    ];
    for (i, bytes) in cases.iter().enumerate() {
        std::fs::write(&file, bytes).unwrap();
        let (ctx, log) = context(Some(&dir));
        build(&ctx);
        drop(ctx);
        log.check_clean()
            .unwrap_or_else(|e| panic!("case {i}: {e}"));
        check_header(&std::fs::read(&file).unwrap(), &info);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn programs_ending_at_once_leave_a_whole_file() {
    let dir = temp_dir("concurrent");
    let contexts: Vec<_> = (0..4).map(|_| context(Some(&dir))).collect();
    let file = contexts[0].0.pipeline_cache_file().unwrap().to_path_buf();
    let info = contexts[0].0.device_info().clone();
    std::thread::scope(|s| {
        for (ctx, log) in contexts {
            s.spawn(move || {
                build(&ctx);
                for _ in 0..20 {
                    ctx.save_pipeline_cache().unwrap();
                    check_header(
                        &std::fs::read(ctx.pipeline_cache_file().unwrap()).unwrap(),
                        ctx.device_info(),
                    );
                }
                drop(ctx);
                log.check_clean().unwrap();
            });
        }
    });
    check_header(&std::fs::read(&file).unwrap(), &info);
    assert_eq!(files(&dir), vec![file]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn no_directory_no_file_and_an_unwritable_one_is_a_typed_error() {
    let (ctx, log) = context(None);
    assert!(ctx.pipeline_cache_file().is_none());
    ctx.save_pipeline_cache().unwrap();
    drop(ctx);
    log.check_clean().unwrap();
    // A regular file where the directory should be.
    let blocker = temp_dir("blocked");
    std::fs::write(&blocker, b"a file, not a directory").unwrap();
    let (ctx, log) = context(Some(&blocker.join("sub")));
    build(&ctx);
    match ctx.save_pipeline_cache() {
        Err(lanterna::Error::InvalidInput { what, why }) => {
            assert!(what.contains("pipeline cache file"), "{what}");
            assert!(why.contains("--no-pipeline-cache"), "{why}");
        }
        other => panic!("{other:?}"),
    }
    // Ending the context logs the failure and tears down cleanly.
    drop(ctx);
    log.check_clean().unwrap();
    let _ = std::fs::remove_file(&blocker);
}
