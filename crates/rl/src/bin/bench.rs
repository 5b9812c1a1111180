//! Workspace benchmarks: `bench sim` times the physics alone (worlds of the Go2 under an
//! open-loop gait); `bench env` times the whole decision process (physics, observations,
//! rewards, resets) per terrain type; `bench fidelity` sets physics-rate candidates against the
//! reference settings (cost on the stairs and every fidelity measure); `bench policy` times ONNX
//! policy inference alone (`act` and `act_par` per batch size and thread count).
//!
//!     cargo run --release --bin bench -- sim --worlds 256 --threads 2 --terrain stairs [--json]
//!     cargo run --release --bin bench -- env --envs 256 --threads 2 [--terrain spiral] [--json]
//!     cargo run --release --bin bench -- fidelity [--candidates 2,3,5,8,2:2] [--drop-colliders hip]
//!     cargo run --release --bin bench -- policy [--batches 20,64,256,1024] [--threads 1,2]

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[path = "bench/env.rs"]
mod env;
#[path = "bench/fidelity.rs"]
mod fidelity;
#[path = "bench/policy.rs"]
mod policy;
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
    /// The whole environment step (physics, observations, rewards, resets), per terrain type.
    Env(env::EnvArgs),
    /// Physics-rate candidates against the reference (5 ms x 4): cost and fidelity measures.
    Fidelity(fidelity::FidelityArgs),
    /// ONNX policy inference alone: `act` and `act_par` per batch size and thread count.
    Policy(policy::PolicyArgs),
}

fn main() -> ExitCode {
    let result = match Cli::parse().command {
        Command::Sim(args) => sim::run(&args),
        Command::Env(args) => env::run(&args),
        Command::Fidelity(args) => fidelity::run(&args),
        Command::Policy(args) => policy::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("bench: {e}");
            ExitCode::FAILURE
        }
    }
}
