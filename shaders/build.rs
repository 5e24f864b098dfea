//! Compiles every GLSL file under glsl/ to SPIR-V 1.3 with lanterna-glsl
//! (naga, `#include` resolved beside each file) and embeds the words and
//! the expanded sources (see src/lib.rs), with an index of them all.

use std::fmt::Write as _;

fn main() {
    lanterna_glsl::build::Shaders::new("glsl")
        .embed_sources(true)
        .run_with(|compiled| {
            let mut all = String::from("/// Every embedded shader, in file-name order.\n");
            all.push_str("pub static ALL: &[EmbeddedShader] = &[\n");
            for c in compiled {
                let _ = writeln!(
                    all,
                    "    EmbeddedShader {{ file: {:?}, stage: ShaderStage::{:?}, words: {}, source: {}_GLSL }},",
                    c.file, c.stage, c.ident, c.ident
                );
            }
            all.push_str("];\n");
            all
        });
}
