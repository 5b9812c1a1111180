//! `eval`: the paper's evaluation of exported policies (see docs/evaluation.md).
//!
//!     cargo run --release --bin eval                      # policies/ on everything
//!     cargo run --release --bin eval -- --policy P.onnx --terrain spiral --levels 4-6 --episodes 50
//!     cargo run --release --bin eval -- --compare-stages  # Fig. 9: stage 1 vs stage 2, level 3
//!
//! Exit codes: 0 done; 1 the evaluation failed; 2 bad arguments or policies; 130 interrupted
//! (Ctrl-C or SIGTERM: the finished cells and open recordings are written).

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use stairdog_rl::cfg::{parse_override, task_config};
use stairdog_rl::eval::{
    self, ConfigChoice, EvalCfg, EvalError, Job, LoadedPolicy, Progress, RunOutput, Runner,
    STAGE_LEVEL, report,
};
use stairdog_terrain::TerrainKind;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

#[derive(Parser, Debug)]
#[command(
    name = "eval",
    about = "Evaluate stair-climbing policies with the paper's protocol (six metrics per stair type and level)"
)]
struct Cli {
    /// One policy (ONNX from `python -m stairdog.export`) for every stair type.
    #[arg(long, conflicts_with = "policies")]
    policy: Option<PathBuf>,
    /// Folder of policies: stage2_<type>.onnx per type, else stage1_pyramid.onnx.
    #[arg(long, default_value = "policies")]
    policies: PathBuf,
    /// Stair types, comma separated (straight, lshaped, spiral; pyramid also works).
    #[arg(long, value_delimiter = ',', default_value = "straight,lshaped,spiral")]
    terrain: Vec<TerrainKind>,
    /// Test levels, 1-based: `1-6`, `3`, `1,3,5`, `2-4,6`. Default all (level 3 with --compare-stages).
    #[arg(long)]
    levels: Option<String>,
    /// Episodes per (stair type, level).
    #[arg(long, default_value_t = 300)]
    episodes: usize,
    /// Seed of terrains, starts and goals (the same for every policy).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Worker threads (0 = one per core); results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Output folder.
    #[arg(long, default_value = "results/eval")]
    out: PathBuf,
    /// Episodes recorded to MCAP per (stair type, level), the first K (0 = none).
    #[arg(long, default_value_t = 1)]
    record: usize,
    /// Evaluate the stage-1 policy and each stage-2 policy at level 3 (the paper's Fig. 9).
    #[arg(long)]
    compare_stages: bool,
    /// Time-out of every episode, s, the same for every policy (the protocol's 20 s; a stage-1
    /// policy trains on shorter episodes). 0: each policy's env config decides.
    #[arg(long, default_value_t = 20.0)]
    episode_s: f32,
    /// Env config for every policy (a file, or a task name of configs/tasks.toml such as
    /// Stairdog-Spiral-v0), instead of the config each was trained with.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Override a key of each policy's env config, KEY=VALUE (TOML value), repeatable:
    /// `--set randomization.enabled=true --set randomization.in_eval=true`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Env config for policies whose card carries none.
    #[arg(long, default_value = "configs/eval.toml")]
    fallback_config: PathBuf,
    /// Most envs stepped at once per (type, level); results depend on it.
    #[arg(long, default_value_t = EvalCfg::default().max_envs)]
    envs: usize,
    /// Terrain instances per (type, level).
    #[arg(long, default_value_t = EvalCfg::default().variants)]
    variants: usize,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

enum Failure {
    Usage(String),
    Eval(EvalError),
}

impl From<EvalError> for Failure {
    fn from(e: EvalError) -> Self {
        Failure::Eval(e)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(false) => ExitCode::SUCCESS,
        Ok(true) => ExitCode::from(130),
        Err(Failure::Usage(m)) => {
            eprintln!("eval: {m}");
            ExitCode::from(2)
        }
        Err(Failure::Eval(e)) => {
            eprintln!("eval: {e}");
            ExitCode::from(if e.is_setup() { 2 } else { 1 })
        }
    }
}

/// Returns whether the run was interrupted.
fn run(cli: &Cli) -> Result<bool, Failure> {
    let levels = match &cli.levels {
        Some(s) => eval::parse_levels(s).map_err(|e| Failure::Usage(format!("--levels: {e}")))?,
        None if cli.compare_stages => vec![STAGE_LEVEL],
        None => (1..=eval::NUM_TEST_LEVELS).collect(),
    };
    let cfg = EvalCfg {
        terrains: cli.terrain.clone(),
        levels,
        episodes: cli.episodes,
        seed: cli.seed,
        threads: cli.threads,
        max_envs: cli.envs,
        variants: cli.variants,
        record: cli.record,
        episode_length_s: (cli.episode_s != 0.0).then_some(cli.episode_s),
    };
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    // First signal: stop after the current control step and write what is done; second: now.
    ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    })
    .map_err(|e| Failure::Usage(format!("cannot install the Ctrl-C handler: {e}")))?;
    let sets = cli
        .sets
        .iter()
        .map(|s| parse_override(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| Failure::Usage(e.to_string()))?;
    let runner = Runner::new(cfg, cli.out.clone(), stop)?;
    let choice = match &cli.config {
        Some(p) if !p.is_file() => match task_config(&p.to_string_lossy(), Path::new("configs")) {
            Ok(Some(file)) => ConfigChoice::File(file),
            _ => {
                return Err(Failure::Usage(format!(
                    "--config {}: neither a file nor a task name of configs/tasks.toml",
                    p.display()
                )));
            }
        },
        Some(p) => ConfigChoice::File(p.clone()),
        None => ConfigChoice::CardElse(cli.fallback_config.clone()),
    };

    let (paths, jobs, notes) = if cli.compare_stages {
        if cli.policy.is_some() {
            return Err(Failure::Usage(
                "--compare-stages takes a folder (--policies), not --policy".into(),
            ));
        }
        let plan = eval::plan_stages(
            &cli.policies,
            &runner.eval().terrains,
            &runner.eval().levels,
        )?;
        (plan.policies, plan.jobs, plan.notes)
    } else {
        protocol_plan(cli, runner.eval())?
    };
    for n in &notes {
        println!("note: {n}");
    }
    let mut policies: Vec<LoadedPolicy> = Vec::new();
    for p in &paths {
        let mut loaded = eval::load_policy(p, &choice, &sets, runner.model())?;
        if !sets.is_empty() {
            loaded.config_origin += &format!(" with --set {}", cli.sets.join(" --set "));
        }
        policies.push(loaded);
    }
    for p in &policies {
        println!(
            "policy {} ({}): env config from {}",
            p.name,
            p.policy.path().display(),
            p.config_origin
        );
    }

    let e = runner.eval();
    println!(
        "evaluating {} (type, level) jobs x {} episodes on {} threads, {} envs at once -> {}",
        jobs.len(),
        e.episodes,
        runner.num_threads(),
        e.num_envs(),
        cli.out.display()
    );
    let out = run_with_bar(&runner, &policies, &jobs, cli)?;
    if cli.compare_stages {
        eval::write_stages(&cli.out, &runner, &policies, &notes, &out)?;
        let staged: Vec<(u8, eval::CellResult)> = out
            .stages
            .iter()
            .copied()
            .zip(out.results.iter().cloned())
            .collect();
        println!("\n{}", report::stages_markdown(&staged));
    } else {
        eval::write_protocol(&cli.out, &runner, &policies, &notes, &out)?;
        println!("\n{}", report::metrics_markdown(&out.results));
        println!("{}", report::gait_markdown(&out.results));
    }
    let (inf, phys): (f64, f64) = out
        .results
        .iter()
        .fold((0.0, 0.0), |(a, b), r| (a + r.inference_s, b + r.physics_s));
    let steps: u64 = out.results.iter().map(|r| r.env_steps).sum();
    println!(
        "{} jobs in {:.1} s ({steps} env steps; policy inference {inf:.1} s, env stepping {phys:.1} s)",
        out.results.len(),
        out.wall_s
    );
    let written = if cli.compare_stages {
        "stages.csv, stages.json"
    } else {
        "metrics.csv, metrics.json, episodes.csv"
    };
    println!("wrote {written} in {}", cli.out.display());
    if out.interrupted {
        eprintln!(
            "eval: interrupted after {} of {} jobs; the results above cover the finished ones",
            out.results.len(),
            jobs.len()
        );
    }
    Ok(out.interrupted)
}

/// Policies and jobs of the protocol: every type x level, with the policy chosen for the type.
/// Policy files, jobs (indices into the files) and notes for the user.
type Plan = (Vec<PathBuf>, Vec<Job>, Vec<String>);

fn protocol_plan(cli: &Cli, e: &EvalCfg) -> Result<Plan, Failure> {
    let assignments = match &cli.policy {
        Some(p) => e
            .terrains
            .iter()
            .map(|&kind| eval::Assignment {
                kind,
                path: p.clone(),
                note: None,
            })
            .collect(),
        None => eval::assign_from_dir(&cli.policies, &e.terrains)?,
    };
    let mut paths: Vec<PathBuf> = Vec::new();
    let mut jobs = Vec::new();
    let mut notes = Vec::new();
    for a in assignments {
        let policy = match paths.iter().position(|p| *p == a.path) {
            Some(i) => i,
            None => {
                paths.push(a.path.clone());
                paths.len() - 1
            }
        };
        let stage = if a.path.file_name().is_some_and(|n| n == eval::STAGE1_FILE) {
            1
        } else {
            2
        };
        notes.extend(a.note);
        for &level in &e.levels {
            jobs.push(Job {
                policy,
                kind: a.kind,
                level,
                stage,
            });
        }
    }
    Ok((paths, jobs, notes))
}

fn run_with_bar(
    runner: &Runner,
    policies: &[LoadedPolicy],
    jobs: &[Job],
    cli: &Cli,
) -> Result<RunOutput, Failure> {
    let total = (jobs.len() * runner.eval().episodes) as u64;
    let bar = if cli.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:32} {pos}/{len} episodes ({per_sec}, eta {eta}) {msg}",
        )
        .expect("valid template"),
    );
    let out = runner.run(policies, jobs, cli.compare_stages, &mut |p| match p {
        Progress::Job { job, policy } => {
            bar.set_message(format!("{} L{} - {policy}", job.kind.name(), job.level))
        }
        Progress::Episode => bar.inc(1),
    });
    bar.finish_and_clear();
    Ok(out?)
}
