//! `bench env`: control steps per second of the whole environment (physics, observations,
//! rewards, resets), per terrain type, and the share of thread time in each phase.

use std::error::Error;
use std::time::Instant;

use clap::Args;
use stairdog_rl::{EnvCfg, VecEnv, load_config};
use stairdog_terrain::TerrainKind;

#[derive(Args)]
pub struct EnvArgs {
    /// Number of envs.
    #[arg(long, default_value_t = 256)]
    envs: usize,
    /// Threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Terrain types, comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "pyramid,straight,lshaped,spiral"
    )]
    terrain: Vec<TerrainKind>,
    /// Config file (its `task.terrains` is replaced by each `--terrain` in turn).
    #[arg(long, default_value = "configs/stage1_pyramid.toml")]
    config: String,
    /// Timed control steps.
    #[arg(long, default_value_t = 200)]
    steps: usize,
    /// Untimed control steps first.
    #[arg(long, default_value_t = 25)]
    warmup: usize,
    /// Print one JSON object per terrain instead of a table.
    #[arg(long)]
    json: bool,
}

/// A deterministic, gait-like action pattern (the policy is not what is being timed).
fn actions(n: usize, k: usize, out: &mut [f32]) {
    let t = k as f32 * 0.02;
    for i in 0..n {
        for j in 0..12 {
            let phase = if (j / 3) % 3 == 0 {
                0.0
            } else {
                std::f32::consts::PI
            };
            out[i * 12 + j] =
                0.5 * (std::f32::consts::TAU * 2.0 * t + phase + i as f32 * 0.1).sin();
        }
    }
}

pub fn run(args: &EnvArgs) -> Result<(), Box<dyn Error>> {
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let base: EnvCfg = load_config(&args.config)?;
    if !args.json {
        println!(
            "bench env: {} envs, {} threads, {} timed steps (+{} warm-up), config {}",
            args.envs, threads, args.steps, args.warmup, args.config
        );
        println!();
        println!(
            "| terrain | control steps/s | per thread | physics | obs | rewards | resets | other |"
        );
        println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    }
    for &kind in &args.terrain {
        let mut cfg = base.clone();
        cfg.task.terrains = vec![kind];
        let mut v = VecEnv::new(cfg, args.envs, 0, threads)?;
        let n = v.num_envs();
        let mut obs = vec![0.0f32; n * v.obs_dim()];
        let (mut rew, mut term, mut trunc) = (vec![0.0f32; n], vec![false; n], vec![false; n]);
        let mut a = vec![0.0f32; n * 12];
        v.reset(&mut obs)?;
        for k in 0..args.warmup {
            actions(n, k, &mut a);
            v.step(&a, &mut obs, &mut rew, &mut term, &mut trunc)?;
        }
        v.set_profiling(true);
        let t0 = Instant::now();
        for k in 0..args.steps {
            actions(n, args.warmup + k, &mut a);
            v.step(&a, &mut obs, &mut rew, &mut term, &mut trunc)?;
        }
        let wall = t0.elapsed().as_secs_f64();
        let p = v.phase_times();
        let rate = (n * args.steps) as f64 / wall;
        let thread_ns = wall * 1e9 * threads as f64;
        let share = |ns: u64| 100.0 * ns as f64 / thread_ns;
        let other =
            100.0 - share(p.physics_ns) - share(p.obs_ns) - share(p.reward_ns) - share(p.reset_ns);
        if args.json {
            println!(
                "{{\"terrain\":\"{kind}\",\"envs\":{n},\"threads\":{threads},\"control_steps_per_s\":{rate:.1},\"physics_share\":{:.4},\"obs_share\":{:.4},\"reward_share\":{:.4},\"reset_share\":{:.4}}}",
                share(p.physics_ns) / 100.0,
                share(p.obs_ns) / 100.0,
                share(p.reward_ns) / 100.0,
                share(p.reset_ns) / 100.0
            );
        } else {
            println!(
                "| {kind} | {rate:.0} | {:.0} | {:.1}% | {:.1}% | {:.1}% | {:.1}% | {other:.1}% |",
                rate / threads as f64,
                share(p.physics_ns),
                share(p.obs_ns),
                share(p.reward_ns),
                share(p.reset_ns)
            );
        }
    }
    if !args.json {
        println!();
        println!(
            "Shares are of thread time (wall x threads); `other` is scheduling, waiting at the end of each parallel step, and the batch's bookkeeping."
        );
    }
    Ok(())
}
