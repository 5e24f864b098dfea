//! The application's shaders, compiled to SPIR-V when it builds: a broken
//! shader fails the build with its file:line:column.

fn main() {
    lanterna_glsl::build::Shaders::new("shaders")
        .include_dir("shaders/include")
        .run();
}
