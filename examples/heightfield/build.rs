//! The application's shaders, compiled when it builds: a broken shader
//! fails the build with its file:line:column. `palette.comp` declares a
//! specialization constant, so it is kept as a `GlslSource` (the rest are
//! SPIR-V words).

fn main() {
    lanterna_glsl::build::Shaders::new("shaders")
        .include_dir("shaders/include")
        .run();
}
