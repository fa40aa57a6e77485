//! Empty: it only lets `[build-dependencies]` unify the host's features (see Cargo.toml).

fn main() {}
