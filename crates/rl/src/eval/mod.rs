//! The paper's evaluation: each policy on each (stair type, test level), N episodes each, the
//! six metrics with falls, time-outs and a 95% interval on success, and the stage comparison.
//!
//! ```no_run
//! use stairdog_rl::eval::{ConfigChoice, EvalCfg, Job, Runner, load_policy};
//! use stairdog_terrain::TerrainKind;
//! use std::sync::{Arc, atomic::AtomicBool};
//!
//! let eval = EvalCfg { episodes: 20, ..EvalCfg::default() };
//! let runner = Runner::new(eval, "results/eval".into(), Arc::new(AtomicBool::new(false)))?;
//! let choice = ConfigChoice::CardElse("configs/eval.toml".into());
//! let p = load_policy("policies/stage2_straight.onnx".as_ref(), &choice, &[], runner.model())?;
//! let jobs = vec![Job { policy: 0, kind: TerrainKind::Straight, level: 3, stage: 2 }];
//! let out = runner.run(&[p], &jobs, false, &mut |_| {})?;
//! println!("{}", stairdog_rl::eval::report::metrics_markdown(&out.results));
//! # Ok::<(), stairdog_rl::eval::EvalError>(())
//! ```

mod cell;
mod cfg;
mod error;
mod external;
pub mod report;
mod select;
mod stages;

pub use cell::{CellCtx, CellOutcome, CellResult};
pub use cfg::{EVAL_TERRAINS, EvalCfg, NUM_TEST_LEVELS, cell_seed, parse_levels, shares};
pub use error::EvalError;
pub use external::ExternalCell;
pub use select::{
    Assignment, ConfigChoice, HOW_TO_EXPORT, LoadedPolicy, STAGE1_FILE, assign_from_dir,
    load_policy, stage2_file,
};
pub use stages::{STAGE_LEVEL, StagePlan, plan_stages};

use serde_json::json;
use stairdog_sim::RobotModel;
use stairdog_terrain::TerrainKind;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// One policy on one (stair type, level).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Job {
    /// Index into the loaded policies.
    pub policy: usize,
    /// Stair type.
    pub kind: TerrainKind,
    /// Test level, 1-based.
    pub level: usize,
    /// Training stage of the policy (1 or 2), for the stage comparison.
    pub stage: u8,
}

/// Progress reports from [`Runner::run`].
#[derive(Clone, Copy, Debug)]
pub enum Progress<'a> {
    /// A job is starting.
    Job {
        /// The job.
        job: &'a Job,
        /// Its policy's name.
        policy: &'a str,
    },
    /// An episode finished.
    Episode,
}

/// What a run produced.
#[derive(Debug, Default)]
pub struct RunOutput {
    /// Finished jobs, in job order.
    pub results: Vec<CellResult>,
    /// Stages of the finished jobs.
    pub stages: Vec<u8>,
    /// Stopped early by the stop flag.
    pub interrupted: bool,
    /// Wall time, s.
    pub wall_s: f64,
}

/// Runs jobs on a thread pool of its own.
pub struct Runner {
    eval: EvalCfg,
    model: Arc<RobotModel>,
    pool: rayon::ThreadPool,
    stop: Arc<AtomicBool>,
    out_dir: PathBuf,
}

impl Runner {
    /// A runner writing recordings under `out_dir/mcap`; setting `stop` ends the run after the
    /// current control step.
    pub fn new(eval: EvalCfg, out_dir: PathBuf, stop: Arc<AtomicBool>) -> Result<Self, EvalError> {
        eval.validate().map_err(EvalError::Settings)?;
        let model = RobotModel::go2().map_err(|e| EvalError::Config(e.to_string()))?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(eval.threads)
            .thread_name(|i| format!("stairdog-eval-{i}"))
            .build()
            .map_err(|e| EvalError::Config(format!("thread pool: {e}")))?;
        Ok(Runner {
            eval,
            model,
            pool,
            stop,
            out_dir,
        })
    }

    /// The robot model (for checking policies against it).
    pub fn model(&self) -> &Arc<RobotModel> {
        &self.model
    }

    /// The protocol.
    pub fn eval(&self) -> &EvalCfg {
        &self.eval
    }

    /// Threads in the pool.
    pub fn num_threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Where job `job`'s recording goes: `mcap/<terrain>_L<level>.mcap`, prefixed with the policy
    /// name when `by_policy`.
    pub fn recording_path(&self, job: &Job, policy: &str, by_policy: bool) -> PathBuf {
        let stem = format!("{}_L{}", job.kind.name(), job.level);
        let name = if by_policy {
            format!("{policy}_{stem}.mcap")
        } else {
            format!("{stem}.mcap")
        };
        self.out_dir.join("mcap").join(name)
    }

    /// Run `jobs` in order. With `recordings_by_policy`, recording names carry the policy
    /// (several policies on one cell); recordings are written only if `eval.record > 0`.
    pub fn run(
        &self,
        policies: &[LoadedPolicy],
        jobs: &[Job],
        recordings_by_policy: bool,
        progress: &mut dyn FnMut(Progress<'_>),
    ) -> Result<RunOutput, EvalError> {
        let started = Instant::now();
        let mut out = RunOutput::default();
        for job in jobs {
            let p = &policies[job.policy];
            progress(Progress::Job {
                job,
                policy: &p.name,
            });
            let ctx = CellCtx {
                policy: &p.policy,
                policy_name: &p.name,
                env_cfg: &p.env_cfg,
                model: &self.model,
                eval: &self.eval,
                pool: &self.pool,
                stop: &self.stop,
            };
            let record_to = (self.eval.record > 0)
                .then(|| self.recording_path(job, &p.name, recordings_by_policy));
            match ctx.run(job.kind, job.level, record_to, &mut || {
                progress(Progress::Episode)
            })? {
                CellOutcome::Done(r) => {
                    out.results.push(*r);
                    out.stages.push(job.stage);
                }
                CellOutcome::Interrupted => {
                    out.interrupted = true;
                    break;
                }
            }
        }
        out.wall_s = started.elapsed().as_secs_f64();
        Ok(out)
    }

    /// The JSON document describing the run (protocol, policies, timing) around `cells`.
    pub fn run_json(
        &self,
        policies: &[LoadedPolicy],
        notes: &[String],
        out: &RunOutput,
        cells: Vec<serde_json::Value>,
    ) -> serde_json::Value {
        let e = &self.eval;
        let policies: Vec<_> = policies
            .iter()
            .map(|p| {
                let c = p.policy.card();
                json!({
                    "name": p.name,
                    "path": p.policy.path().display().to_string(),
                    "env_config": p.config_origin,
                    "source_checkpoint": c.source_checkpoint,
                    "iteration": c.iteration,
                    "env_steps": c.env_steps,
                })
            })
            .collect();
        json!({
            "protocol": {
                "terrains": e.terrains.iter().map(|k| k.name()).collect::<Vec<_>>(),
                "levels": e.levels,
                "episodes": e.episodes,
                "seed": e.seed,
                "num_envs": e.num_envs(),
                "variants": e.variants,
                "record": e.record,
                "observation_noise": false,
            },
            "policies": policies,
            "notes": notes,
            "interrupted": out.interrupted,
            "wall_s": out.wall_s,
            "threads": self.num_threads(),
            "cells": cells,
        })
    }
}

/// Write `metrics.csv`, `metrics.json` and `episodes.csv` of a protocol run into `dir`.
pub fn write_protocol(
    dir: &Path,
    runner: &Runner,
    policies: &[LoadedPolicy],
    notes: &[String],
    out: &RunOutput,
) -> Result<(), EvalError> {
    let cells = out.results.iter().map(report::cell_json).collect();
    let doc = runner.run_json(policies, notes, out, cells);
    report::write_atomic(&dir.join("metrics.csv"), &report::metrics_csv(&out.results))?;
    report::write_atomic(
        &dir.join("episodes.csv"),
        &report::episodes_csv(&out.results),
    )?;
    let text = serde_json::to_string_pretty(&doc).expect("JSON serialises");
    report::write_atomic(&dir.join("metrics.json"), &(text + "\n"))
}

/// Write `stages.csv` and `stages.json` of a stage comparison into `dir`.
pub fn write_stages(
    dir: &Path,
    runner: &Runner,
    policies: &[LoadedPolicy],
    notes: &[String],
    out: &RunOutput,
) -> Result<(), EvalError> {
    let staged: Vec<(u8, CellResult)> = out
        .stages
        .iter()
        .copied()
        .zip(out.results.iter().cloned())
        .collect();
    let cells = staged
        .iter()
        .map(|(s, r)| {
            let mut v = report::cell_json(r);
            v["stage"] = json!(s);
            v
        })
        .collect();
    let doc = runner.run_json(policies, notes, out, cells);
    report::write_atomic(&dir.join("stages.csv"), &report::stages_csv(&staged))?;
    let text = serde_json::to_string_pretty(&doc).expect("JSON serialises");
    report::write_atomic(&dir.join("stages.json"), &(text + "\n"))
}
