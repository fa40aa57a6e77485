//! The `bottlegym` command line: run single episodes and the paper's experiments
//! (`bottlegym_agents::cli`).

use std::process::ExitCode;

use bottlegym_agents::cli::{Host, main_from};

fn main() -> ExitCode {
    let code = main_from(std::env::args_os(), Host::Binary);
    ExitCode::from(u8::try_from(code).unwrap_or(1))
}
