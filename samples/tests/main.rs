//! The sample programs' tests: each opens a window.

mod arguments;
mod pictures;
mod window;
