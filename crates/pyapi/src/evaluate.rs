//! `evaluate`: the paper's evaluation protocol (the `eval` binary's) from Python.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use stairdog_rl::cfg::parse_override;
use stairdog_rl::eval::{self, ConfigChoice, EvalCfg, EvalError, Job, Runner, report};
use stairdog_terrain::TerrainKind;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

pub(crate) fn eval_err(e: EvalError) -> PyErr {
    if e.is_setup() {
        PyValueError::new_err(e.to_string())
    } else {
        PyRuntimeError::new_err(e.to_string())
    }
}

/// A stair type by name; ValueError naming it otherwise.
pub(crate) fn terrain_kind(name: &str) -> PyResult<TerrainKind> {
    name.parse::<TerrainKind>()
        .map_err(|e| PyValueError::new_err(format!("terrain {name:?}: {e}")))
}

/// `KEY=VALUE` overrides as the tables `eval::load_policy` takes; ValueError for a bad one.
pub(crate) fn parse_sets(sets: Option<Vec<String>>) -> PyResult<Vec<toml::Table>> {
    sets.unwrap_or_default()
        .iter()
        .map(|s| parse_override(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// `eval`'s choice of env config: `config` when given, else the card's, else `fallback`.
pub(crate) fn config_choice(config: Option<PathBuf>, fallback: String) -> ConfigChoice {
    match config {
        Some(p) => ConfigChoice::File(p),
        None => ConfigChoice::CardElse(PathBuf::from(fallback)),
    }
}

/// Evaluate one ONNX policy (with its card) on `terrains` x `levels` (1-based test levels),
/// `episodes` each, as `eval --policy` does: the same envs, starts, goals and metrics for the
/// same seed. The env config is the card's (else `fallback_config`), or `config` when given,
/// with `sets` (`KEY=VALUE`) applied. With `out`, writes metrics.csv, metrics.json and
/// episodes.csv there (and the first `record` episodes of each cell as MCAP). Returns (the
/// Markdown table, the cells as JSON: one object per (terrain, level) with the metrics).
#[pyfunction]
#[pyo3(signature = (policy, terrains, levels, episodes=300, seed=0, threads=0, episode_s=20.0,
    config=None, fallback_config="configs/eval.toml".to_string(), sets=None, out=None, record=0))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    py: Python<'_>,
    policy: PathBuf,
    terrains: Vec<String>,
    levels: Vec<usize>,
    episodes: usize,
    seed: u64,
    threads: usize,
    episode_s: f32,
    config: Option<PathBuf>,
    fallback_config: String,
    sets: Option<Vec<String>>,
    out: Option<PathBuf>,
    record: usize,
) -> PyResult<(String, String)> {
    let kinds = terrains
        .iter()
        .map(|t| terrain_kind(t))
        .collect::<PyResult<Vec<_>>>()?;
    if record > 0 && out.is_none() {
        return Err(PyValueError::new_err(
            "record > 0 needs an out folder for the MCAP files",
        ));
    }
    let sets = parse_sets(sets)?;
    let cfg = EvalCfg {
        terrains: kinds.clone(),
        levels: levels.clone(),
        episodes,
        seed,
        threads,
        record,
        episode_length_s: (episode_s != 0.0).then_some(episode_s),
        ..EvalCfg::default()
    };
    let dir = out.clone().unwrap_or_else(std::env::temp_dir);
    let runner = Runner::new(cfg, dir, Arc::new(AtomicBool::new(false))).map_err(eval_err)?;
    let choice = config_choice(config, fallback_config);
    let loaded = eval::load_policy(&policy, &choice, &sets, runner.model()).map_err(eval_err)?;
    let jobs: Vec<Job> = kinds
        .iter()
        .flat_map(|&kind| {
            levels.iter().map(move |&level| Job {
                policy: 0,
                kind,
                level,
                stage: 2,
            })
        })
        .collect();
    let policies = [loaded];
    let result = py.detach(|| runner.run(&policies, &jobs, false, &mut |_| {}));
    let result = result.map_err(eval_err)?;
    if let Some(dir) = &out {
        eval::write_protocol(dir, &runner, &policies, &[], &result).map_err(eval_err)?;
    }
    let json = serde_json::to_string(&result.results)
        .map_err(|e| PyRuntimeError::new_err(format!("results to JSON: {e}")))?;
    Ok((report::metrics_markdown(&result.results), json))
}
