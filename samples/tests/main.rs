//! The sample programs' tests: each opens a window.

mod arguments;
mod window;
