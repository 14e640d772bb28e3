//! The `swarm-rmp` command: list, show, run and cross-check the paper's scenarios.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    swarm_rmp::gpu::quiet_mesa();
    match cli::main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", e.render(swarm_rmp::frontend::Frontend::Command));
            ExitCode::FAILURE
        }
    }
}
