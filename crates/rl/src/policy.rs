//! Policies exported by `python -m stairdog.export`, run in Rust with tract.
//!
//! An exported policy is an ONNX graph with one input `obs` `[batch, 521]` and one output
//! `actions` `[batch, 12]` (float32, the deterministic mean action), and a sidecar JSON (the
//! [`PolicyCard`]) that says how it was trained. The graph is parsed once (its `Elu` fused into
//! one op, see [`elu`]) and optimised into one plan per batch size of [`PLAN_ROWS`]: tract picks
//! faster kernels for a concrete batch than for a symbolic one (`docs/perf.md`, "Policy
//! inference"). [`OnnxPolicy::act`] runs any number of rows as pieces of those sizes, largest
//! first.
//!
//! Determinism: [`OnnxPolicy::act_par`] cuts the batch into chunks of [`CHUNK_ROWS`] rows
//! whatever the thread count, so each row is computed in the same chunk, at the same position,
//! by the same kernels on every run.

mod card;
pub mod elu;

pub use card::{CardSegment, PolicyCard};

use rayon::prelude::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use thiserror::Error;
use tract_onnx::pb;
use tract_onnx::prelude::*;

/// Rows per chunk of [`OnnxPolicy::act_par`]: small, so that the few dozen envs of a short
/// evaluation still give every thread work; per row, tract is as fast at 4 or 8 rows as at 64.
pub const CHUNK_ROWS: usize = 8;

/// Batch sizes with a plan of their own, largest first. A leftover of fewer rows than the last
/// is padded with zeros up to it: tract's 1-row kernels round differently from its batched ones,
/// while the plans of these sizes give every row the same bits, so a row's action does not
/// depend on how many envs share its batch.
pub const PLAN_ROWS: [usize; 2] = [CHUNK_ROWS, 4];

/// Key of the ONNX metadata entry holding the sidecar JSON (written by the exporter).
pub const METADATA_KEY: &str = "stairdog_policy";

/// A policy could not be loaded, does not fit the environment, or failed to run.
#[derive(Debug, Error)]
pub enum PolicyError {
    /// The file is missing or unreadable.
    #[error("policy {path}: cannot read it: {message}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The file is not an ONNX graph tract can use.
    #[error("policy {path}: not a usable ONNX graph: {message}")]
    Onnx {
        /// The file.
        path: PathBuf,
        /// What tract said.
        message: String,
    },
    /// The graph's inputs or outputs are not `obs [batch, obs_dim]` -> `actions [batch, 12]`.
    #[error("policy {path}: {message}")]
    Signature {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The sidecar JSON is missing or malformed.
    #[error("policy {path}: {message}")]
    Card {
        /// The ONNX file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The policy was trained with another observation layout, action scale, pose or step.
    #[error("policy {path} does not match this environment:\n  - {}", .differences.join("\n  - "))]
    Mismatch {
        /// The ONNX file.
        path: PathBuf,
        /// One line per difference, naming both values.
        differences: Vec<String>,
    },
    /// Buffers of the wrong size were passed to `act`.
    #[error("policy {path}: {message}")]
    BadBatch {
        /// The ONNX file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Inference failed.
    #[error("policy {path}: inference failed: {message}")]
    Run {
        /// The ONNX file.
        path: PathBuf,
        /// What tract said.
        message: String,
    },
}

/// An ONNX policy, loaded and optimised once, shared read-only by all threads.
pub struct OnnxPolicy {
    /// `(rows, plan for exactly that many rows)`, in the order of [`PLAN_ROWS`].
    plans: Vec<(usize, Arc<TypedRunnableModel>)>,
    path: PathBuf,
    obs_dim: usize,
    action_dim: usize,
    card: PolicyCard,
}

impl std::fmt::Debug for OnnxPolicy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OnnxPolicy")
            .field("path", &self.path)
            .field("obs_dim", &self.obs_dim)
            .field("action_dim", &self.action_dim)
            .finish_non_exhaustive()
    }
}

impl OnnxPolicy {
    /// Load `path` (ONNX) and its card: `path` with a `.json` extension if that file exists,
    /// else the card stored in the graph's metadata.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, PolicyError> {
        let path = path.as_ref().to_path_buf();
        let bytes = std::fs::read(&path).map_err(|e| PolicyError::Io {
            path: path.clone(),
            message: e.to_string(),
        })?;
        let onnx_err = |message: String| PolicyError::Onnx {
            path: path.clone(),
            message,
        };
        let proto = tract_onnx::onnx()
            .proto_model_for_read(&mut bytes.as_slice())
            .map_err(|e| onnx_err(format!("{e:#}")))?;
        let card = PolicyCard::find(&path, &proto)?;
        let (obs_dim, action_dim) = signature(&path, &proto)?;
        if obs_dim != card.obs_dim || action_dim != card.action_dim {
            return Err(PolicyError::Card {
                path,
                message: format!(
                    "the graph maps [batch, {obs_dim}] -> [batch, {action_dim}] but its card says \
                     [batch, {}] -> [batch, {}]",
                    card.obs_dim, card.action_dim
                ),
            });
        }
        let plans = plans(&proto, obs_dim).map_err(|e| onnx_err(format!("{e:#}")))?;
        let policy = OnnxPolicy {
            plans,
            path,
            obs_dim,
            action_dim,
            card,
        };
        // A graph that types but cannot run (or yields another shape) fails here, not mid-eval.
        let mut probe = vec![0.0; action_dim];
        policy.act(&vec![0.0; obs_dim], &mut probe)?;
        Ok(policy)
    }

    /// The file it was loaded from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Values per observation row.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Values per action row.
    pub fn action_dim(&self) -> usize {
        self.action_dim
    }

    /// What the exporter recorded about the policy.
    pub fn card(&self) -> &PolicyCard {
        &self.card
    }

    /// Actions for a batch of observations, row-major `[n, obs_dim]` -> `[n, action_dim]`, on the
    /// calling thread.
    ///
    /// The rows go through the plans of [`PLAN_ROWS`] in pieces, largest first (21 rows: 8, 8,
    /// 4, then 1 padded to 4); every row gets the same bits whatever the batch it is in.
    pub fn act(&self, obs: &[f32], actions: &mut [f32]) -> Result<(), PolicyError> {
        let n = self.rows(obs, actions)?;
        let (d, a) = (self.obs_dim, self.action_dim);
        let mut done = 0;
        for (rows, plan) in &self.plans {
            while n - done >= *rows {
                let (o, end) = (&obs[done * d..(done + rows) * d], (done + rows) * a);
                self.run_plan(plan, *rows, o, &mut actions[done * a..end])?;
                done += rows;
            }
        }
        if done < n {
            self.run_padded(&obs[done * d..], &mut actions[done * a..])?;
        }
        Ok(())
    }

    /// Fewer rows than the smallest plan's: zero rows are appended up to its size and their
    /// actions dropped.
    fn run_padded(&self, obs: &[f32], actions: &mut [f32]) -> Result<(), PolicyError> {
        let (rows, plan) = self.plans.last().expect("PLAN_ROWS is not empty");
        let mut padded = vec![0.0; rows * self.obs_dim];
        padded[..obs.len()].copy_from_slice(obs);
        let mut out = vec![0.0; rows * self.action_dim];
        self.run_plan(plan, *rows, &padded, &mut out)?;
        actions.copy_from_slice(&out[..actions.len()]);
        Ok(())
    }

    /// Run `plan`, typed for exactly `n` rows, on `obs` into `actions`.
    fn run_plan(
        &self,
        plan: &Arc<TypedRunnableModel>,
        n: usize,
        obs: &[f32],
        actions: &mut [f32],
    ) -> Result<(), PolicyError> {
        let run_err = |e: TractError| PolicyError::Run {
            path: self.path.clone(),
            message: format!("{e:#}"),
        };
        let input = Tensor::from_shape(&[n, self.obs_dim], obs).map_err(run_err)?;
        let out = plan.run(tvec!(input.into())).map_err(run_err)?;
        let view = out[0].try_as_plain_ram().map_err(run_err)?;
        if view.shape() != [n, self.action_dim] {
            return Err(PolicyError::Signature {
                path: self.path.clone(),
                message: format!(
                    "output `actions` has shape {:?} for {n} observations, expected [{n}, {}]",
                    view.shape(),
                    self.action_dim
                ),
            });
        }
        actions.copy_from_slice(view.as_slice::<f32>().map_err(run_err)?);
        Ok(())
    }

    /// Like [`act`](Self::act), in chunks of [`CHUNK_ROWS`] rows spread over the current rayon
    /// pool. The result does not depend on the number of threads.
    pub fn act_par(&self, obs: &[f32], actions: &mut [f32]) -> Result<(), PolicyError> {
        self.rows(obs, actions)?;
        obs.par_chunks(CHUNK_ROWS * self.obs_dim)
            .zip(actions.par_chunks_mut(CHUNK_ROWS * self.action_dim))
            .try_for_each(|(o, a)| self.act(o, a))
    }

    fn rows(&self, obs: &[f32], actions: &[f32]) -> Result<usize, PolicyError> {
        let n = obs.len() / self.obs_dim;
        if obs.len() != n * self.obs_dim || actions.len() != n * self.action_dim {
            return Err(PolicyError::BadBatch {
                path: self.path.clone(),
                message: format!(
                    "observations must hold a multiple of {} values and actions {} per row; got {} \
                     and {}",
                    self.obs_dim,
                    self.action_dim,
                    obs.len(),
                    actions.len()
                ),
            });
        }
        Ok(n)
    }
}

/// One optimised plan per batch size of [`PLAN_ROWS`]: the graph (its `Elu` fused) is typed and
/// decluttered once with a symbolic batch, then each size is substituted and optimised.
fn plans(
    proto: &pb::ModelProto,
    obs_dim: usize,
) -> TractResult<Vec<(usize, Arc<TypedRunnableModel>)>> {
    let mut onnx = tract_onnx::onnx();
    elu::register(&mut onnx);
    let mut model = onnx.model_for_proto_model(proto)?;
    let batch = model.sym("batch");
    model = model.with_input_fact(0, f32::fact([batch.to_dim(), obs_dim.to_dim()]).into())?;
    let typed = model.into_typed()?.into_decluttered()?;
    PLAN_ROWS
        .iter()
        .map(|&rows| {
            let subs = HashMap::from([(batch.clone(), rows.to_dim())]);
            Ok((
                rows,
                typed
                    .set_symbols(&subs)?
                    .into_optimized()?
                    .into_runnable()?,
            ))
        })
        .collect()
}

/// `(obs_dim, action_dim)` from the graph's declared input `obs [batch, D]` (float32) and output
/// `actions [batch, A]`.
fn signature(path: &Path, proto: &pb::ModelProto) -> Result<(usize, usize), PolicyError> {
    let bad = |message: String| PolicyError::Signature {
        path: path.to_path_buf(),
        message,
    };
    let graph = proto
        .graph
        .as_ref()
        .ok_or_else(|| bad("the file has no graph".into()))?;
    let initializers: Vec<&str> = graph.initializer.iter().map(|t| t.name.as_str()).collect();
    let inputs: Vec<&pb::ValueInfoProto> = graph
        .input
        .iter()
        .filter(|i| !initializers.contains(&i.name.as_str()))
        .collect();
    let names = |v: &[&pb::ValueInfoProto]| {
        v.iter()
            .map(|i| i.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    if inputs.len() != 1 || inputs[0].name != "obs" {
        return Err(bad(format!(
            "expected one input `obs`, the graph has [{}]",
            names(&inputs)
        )));
    }
    let outputs: Vec<&pb::ValueInfoProto> = graph.output.iter().collect();
    if outputs.len() != 1 || outputs[0].name != "actions" {
        return Err(bad(format!(
            "expected one output `actions`, the graph has [{}]",
            names(&outputs)
        )));
    }
    let obs_dim = feature_dim(inputs[0]).map_err(|m| bad(format!("input `obs`: {m}")))?;
    let action_dim = feature_dim(outputs[0]).map_err(|m| bad(format!("output `actions`: {m}")))?;
    Ok((obs_dim, action_dim))
}

/// The fixed second dimension of a float32 `[batch, D]` tensor.
fn feature_dim(v: &pb::ValueInfoProto) -> Result<usize, String> {
    use pb::tensor_shape_proto::dimension::Value;
    let Some(pb::type_proto::Value::TensorType(t)) =
        v.r#type.as_ref().and_then(|t| t.value.as_ref())
    else {
        return Err("is not a tensor".into());
    };
    if t.elem_type != pb::tensor_proto::DataType::Float as i32 {
        return Err(format!(
            "has element type {} (ONNX code), expected float32",
            t.elem_type
        ));
    }
    let dims: Vec<Option<&Value>> = t
        .shape
        .as_ref()
        .map(|s| s.dim.iter().map(|d| d.value.as_ref()).collect())
        .unwrap_or_default();
    match dims.as_slice() {
        [_, Some(Value::DimValue(d))] if *d > 0 => Ok(*d as usize),
        _ => Err(format!(
            "has shape {}, expected [batch, N] with N fixed",
            describe(&dims)
        )),
    }
}

fn describe(dims: &[Option<&pb::tensor_shape_proto::dimension::Value>]) -> String {
    use pb::tensor_shape_proto::dimension::Value;
    let parts: Vec<String> = dims
        .iter()
        .map(|d| match d {
            Some(Value::DimValue(v)) => v.to_string(),
            Some(Value::DimParam(p)) => p.clone(),
            None => "?".into(),
        })
        .collect();
    format!("[{}]", parts.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shipped policy: a real CNN + MLP graph with `Elu`s.
    fn shipped() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../policies/stage1_pyramid.onnx")
    }

    /// `n` rows of fixed pseudo-random values in [-1, 1) (observations are of that order).
    fn obs(n: usize, d: usize) -> Vec<f32> {
        (0..n * d)
            .map(|k| ((k * 2654435761usize) % 2000) as f32 / 1000.0 - 1.0)
            .collect()
    }

    /// tract's own plan of the graph: `Elu` expanded, batch symbolic (the path before the
    /// fused op and the concrete plans).
    fn reference_plan(path: &Path, rows: Option<usize>) -> Arc<TypedRunnableModel> {
        let mut model = tract_onnx::onnx().model_for_path(path).unwrap();
        let batch = model.sym("batch");
        model = model
            .with_input_fact(0, f32::fact([batch.to_dim(), 521.to_dim()]).into())
            .unwrap();
        let mut typed = model.into_typed().unwrap().into_decluttered().unwrap();
        if let Some(n) = rows {
            typed = typed
                .set_symbols(&HashMap::from([(batch, n.to_dim())]))
                .unwrap();
        }
        typed.into_optimized().unwrap().into_runnable().unwrap()
    }

    fn run(plan: &Arc<TypedRunnableModel>, n: usize, obs: &[f32]) -> Vec<f32> {
        let input = Tensor::from_shape(&[n, 521], obs).unwrap();
        let out = plan.run(tvec!(input.into())).unwrap();
        out[0]
            .try_as_plain_ram()
            .unwrap()
            .as_slice::<f32>()
            .unwrap()
            .to_vec()
    }

    #[test]
    fn fused_elu_equals_tracts_expansion_bit_for_bit() {
        let p = OnnxPolicy::load(shipped()).unwrap();
        let o = obs(CHUNK_ROWS, 521);
        let want = run(
            &reference_plan(&shipped(), Some(CHUNK_ROWS)),
            CHUNK_ROWS,
            &o,
        );
        let mut got = vec![0.0; CHUNK_ROWS * 12];
        p.act(&o, &mut got).unwrap();
        assert_eq!(got, want);
    }

    #[test]
    fn a_row_gets_the_same_bits_in_any_batch_and_matches_the_symbolic_plan() {
        let p = OnnxPolicy::load(shipped()).unwrap();
        let symbolic = reference_plan(&shipped(), None);
        for n in [1, 3, 4, 8, 20, 37] {
            let o = obs(n, 521);
            let mut batch = vec![0.0; n * 12];
            p.act(&o, &mut batch).unwrap();
            let want = run(&symbolic, n, &o);
            let mut worst = 0.0f32;
            for r in 0..n {
                let mut one = vec![0.0; 12];
                p.act(&o[r * 521..(r + 1) * 521], &mut one).unwrap();
                assert_eq!(
                    &batch[r * 12..(r + 1) * 12],
                    &one[..],
                    "{n} rows: row {r} differs from the same row alone"
                );
                for k in 0..12 {
                    worst = worst.max((batch[r * 12 + k] - want[r * 12 + k]).abs());
                }
            }
            assert!(worst < 1e-5, "{n} rows: worst difference {worst}");
            assert!(batch.iter().any(|a| a.abs() > 0.05), "trivial output");
        }
    }
}
