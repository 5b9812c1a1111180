//! `bench policy`: ONNX policy inference alone. Observation rows come from real envs (the
//! policy's training config, reset and stepped under the policy itself), then `act` on one
//! thread and `act_par` on pools of T threads are timed per batch size.

use std::error::Error;
use std::path::Path;
use std::time::Instant;

use clap::Args;
use stairdog_rl::policy::OnnxPolicy;
use stairdog_rl::{EnvCfg, VecEnv, load_config};

#[derive(Args)]
pub struct PolicyArgs {
    /// The ONNX policy.
    #[arg(long, default_value = "policies/stage1_pyramid.onnx")]
    policy: String,
    /// Env config used when the policy's card records none.
    #[arg(long, default_value = "configs/stage1_pyramid.toml")]
    config: String,
    /// Batch sizes (rows per call), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "20,64,256,1024")]
    batches: Vec<usize>,
    /// Thread counts for `act_par`, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    threads: Vec<usize>,
    /// Rows inferred per timed repetition (at least one call).
    #[arg(long, default_value_t = 8192)]
    rows: usize,
    /// Timed repetitions; the table shows their median.
    #[arg(long, default_value_t = 5)]
    repeats: usize,
    /// Envs that produce the observations (each control step adds this many rows).
    #[arg(long, default_value_t = 64)]
    envs: usize,
    /// Seed of the envs.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// The env config the policy was trained with, else the file `fallback`.
fn env_cfg(policy: &OnnxPolicy, fallback: &str) -> Result<EnvCfg, Box<dyn Error>> {
    Ok(match policy.card().env_config(policy.path())? {
        Some(cfg) => cfg,
        None => load_config(fallback)?,
    })
}

/// At least `rows` observation rows: `envs` envs reset with `seed`, then stepped under the
/// policy, each control step's observations appended.
fn observations(
    policy: &OnnxPolicy,
    cfg: EnvCfg,
    envs: usize,
    seed: u64,
    rows: usize,
) -> Result<Vec<f32>, Box<dyn Error>> {
    let mut v = VecEnv::new(cfg, envs, seed, 1)?;
    let (n, d) = (v.num_envs(), v.obs_dim());
    let mut obs = vec![0.0f32; n * d];
    let (mut rew, mut term, mut trunc) = (vec![0.0f32; n], vec![false; n], vec![false; n]);
    let mut act = vec![0.0f32; n * policy.action_dim()];
    v.reset(&mut obs)?;
    let mut all = Vec::with_capacity(rows.div_ceil(n) * n * d);
    while all.len() < rows * d {
        all.extend_from_slice(&obs);
        policy.act(&obs, &mut act)?;
        v.step(&act, &mut obs, &mut rew, &mut term, &mut trunc)?;
    }
    all.truncate(rows * d);
    Ok(all)
}

/// One inference call: observations `[n, d]` -> actions `[n, a]`.
type Infer<'a> = dyn Fn(&[f32], &mut [f32]) -> Result<(), Box<dyn Error>> + 'a;

/// Median over `repeats` of the wall time per row of `infer` run on consecutive `batch`-row
/// slices of `obs` (cycling) until `rows` rows are done, in microseconds.
fn us_per_row(
    obs: &[f32],
    (d, a_dim): (usize, usize),
    batch: usize,
    rows: usize,
    repeats: usize,
    infer: &Infer<'_>,
) -> Result<f64, Box<dyn Error>> {
    let slices = obs.len() / (batch * d);
    let calls = rows.div_ceil(batch).max(1);
    let mut act = vec![0.0f32; batch * a_dim];
    infer(&obs[..batch * d], &mut act)?; // warm-up
    let mut times = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let t0 = Instant::now();
        for c in 0..calls {
            let s = c % slices;
            infer(&obs[s * batch * d..(s + 1) * batch * d], &mut act)?;
        }
        times.push(t0.elapsed().as_secs_f64() * 1e6 / (calls * batch) as f64);
    }
    times.sort_by(f64::total_cmp);
    Ok(times[times.len() / 2])
}

/// One table row: `| what | batch | rows/s | us/row |`.
fn print_row(what: &str, batch: usize, us: f64) {
    println!("| {what} | {batch} | {:.0} | {us:.1} |", 1e6 / us);
}

pub fn run(args: &PolicyArgs) -> Result<(), Box<dyn Error>> {
    let policy = OnnxPolicy::load(&args.policy)?;
    let d = policy.obs_dim();
    let max_batch = args.batches.iter().copied().max().unwrap_or(1);
    let cfg = env_cfg(&policy, &args.config)?;
    let obs = observations(&policy, cfg, args.envs, args.seed, max_batch.max(args.envs))?;
    println!(
        "bench policy: {} ({} -> {}), rows from {} envs (seed {}), {} rows per repetition, median \
         of {}",
        Path::new(&args.policy).display(),
        d,
        policy.action_dim(),
        args.envs,
        args.seed,
        args.rows,
        args.repeats
    );
    println!();
    println!("| call | batch | rows/s | us/row |");
    println!("|---|---:|---:|---:|");
    let dims = (d, policy.action_dim());
    for &batch in &args.batches {
        let time =
            |infer: &Infer<'_>| us_per_row(&obs, dims, batch, args.rows, args.repeats, infer);
        print_row("act", batch, time(&|o, a| Ok(policy.act(o, a)?))?);
        for &threads in &args.threads {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()?;
            let us = time(&|o, a| Ok(pool.install(|| policy.act_par(o, a))?))?;
            print_row(&format!("act_par, {threads} threads"), batch, us);
        }
    }
    Ok(())
}
