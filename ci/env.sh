# Sourced by the ci/ scripts: the toolchain on PATH, quiet colorless output.
if ! command -v cargo >/dev/null 2>&1 && [ -x "$HOME/.cargo/bin/cargo" ]; then
  export PATH="$HOME/.cargo/bin:$PATH"
fi
if ! command -v cargo >/dev/null 2>&1; then
  echo "ci: cargo not found; install Rust with rustup (https://rustup.rs)" >&2
  exit 1
fi
export CARGO_TERM_COLOR=never
export RUST_BACKTRACE=1
