//! `lanterna bench spec`: what specialization constants cost on the
//! library's GLSL path, where naga writes the words for each set of values
//! (it cannot write `OpSpecConstant`). For each of Lanterna's compute
//! shaders, with one `layout(constant_id)` constant added: parsing the
//! source again (what `ShaderModule::from_glsl_source` does once), writing
//! one specialized variant (once per set of values), and, measured in the
//! same run, creating the compute pipeline from those words (what the
//! driver does for every pipeline anyway; distinct variants, so no cache
//! answers). Medians of 9.

use std::fmt::Write as _;
use std::time::Instant;

use lanterna::glsl::{GlslModule, GlslOptions, ShaderStage};
use lanterna::{ComputePipeline, Context, ShaderModule};

fn median_ms(mut f: impl FnMut() -> lanterna::Result<()>) -> lanterna::Result<f64> {
    let mut times = Vec::new();
    for _ in 0..9 {
        let t = Instant::now();
        f()?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    Ok(times[times.len() / 2])
}

/// The table, one row a compute shader.
pub fn run(ctx: &Context) -> lanterna::Result<String> {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "specialization on the GLSL path (naga), medians of 9, ms:\n\
         {:<22} {:>6} {:>8} {:>9} {:>10} {:>8}",
        "shader", "lines", "parse", "variant", "pipeline", "variant/pipeline"
    );
    for s in lanterna_shaders::ALL
        .iter()
        .filter(|s| s.stage == ShaderStage::Compute && !s.file.ends_with(".wgsl"))
    {
        // One constant, used, so the variant really substitutes it.
        let source = s.source.replacen(
            "void main()",
            "layout(constant_id = 9) const float BENCH_SCALE = 1.0;\n\
             float bench_scaled(float v) { return v * BENCH_SCALE; }\nvoid main()",
            1,
        );
        let parse = || {
            GlslModule::parse(&source, s.stage, s.file, &GlslOptions::default())
                .map_err(lanterna::glsl::CompileError::join)
        };
        let module = parse()?;
        let parse_ms = median_ms(|| parse().map(drop).map_err(Into::into))?;
        let mut value = 0.5;
        let variant_ms = median_ms(|| {
            value += 0.25;
            module.spirv(&[(9, value)]).map(drop).map_err(Into::into)
        })?;
        // Pipelines of distinct variants, so no cache answers.
        let mut shaders = Vec::new();
        for i in 0..9 {
            let words = module.spirv(&[(9, 100.0 + i as f64)])?;
            shaders.push(ShaderModule::new(ctx, s.file, &words)?);
        }
        let mut next = shaders.iter();
        let pipeline_ms = median_ms(|| match next.next() {
            Some(shader) => ComputePipeline::new(ctx, s.file, shader).map(drop),
            None => Ok(()),
        })?;
        let _ = writeln!(
            out,
            "{:<22} {:>6} {:>8.3} {:>9.3} {:>10.3} {:>8.2}",
            s.file,
            source.lines().count(),
            parse_ms,
            variant_ms,
            pipeline_ms,
            variant_ms / pipeline_ms
        );
    }
    Ok(out)
}
