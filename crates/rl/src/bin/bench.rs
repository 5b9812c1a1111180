//! Workspace benchmarks: `bench sim` times the physics alone (worlds of the Go2 under an
//! open-loop gait); `bench env` will time the whole decision process (observations, rewards,
//! resets) once it has a benchmark of its own.
//!
//!     cargo run --release --bin bench -- sim --worlds 256 --threads 2 --terrain stairs [--json]

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[path = "bench/sim.rs"]
mod sim;

#[derive(Parser)]
#[command(
    name = "bench",
    about = "Benchmarks of the stairdog simulator and environment"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Physics only: many Go2 worlds stepped in parallel under an open-loop gait.
    Sim(sim::SimArgs),
    // Env(env::EnvArgs): the full environment step, added with its benchmark.
}

fn main() -> ExitCode {
    let result = match Cli::parse().command {
        Command::Sim(args) => sim::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("bench: {e}");
            ExitCode::FAILURE
        }
    }
}
