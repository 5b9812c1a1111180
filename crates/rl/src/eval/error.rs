//! Errors of an evaluation run.

use crate::error::EnvError;
use crate::policy::PolicyError;
use std::path::PathBuf;
use thiserror::Error;

/// Why an evaluation could not run or finish.
#[derive(Debug, Error)]
pub enum EvalError {
    /// A setting is out of range.
    #[error("invalid evaluation settings: {0}")]
    Settings(String),
    /// No policy to evaluate was found.
    #[error("{0}")]
    NoPolicy(String),
    /// A policy is missing, corrupt or does not fit the environment.
    #[error(transparent)]
    Policy(#[from] PolicyError),
    /// The environment could not be built.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The env config could not be loaded.
    #[error("{0}")]
    Config(String),
    /// A policy produced NaN or infinite actions.
    #[error(
        "policy {policy} produced a non-finite action ({value}) for env {env}, joint {joint}, on \
         {terrain} level {level}"
    )]
    NonFiniteAction {
        /// The policy file.
        policy: PathBuf,
        /// Env index.
        env: usize,
        /// Joint index.
        joint: usize,
        /// The value.
        value: f32,
        /// Stair type.
        terrain: String,
        /// Level, 1-based.
        level: usize,
    },
    /// The physics kept blowing up.
    #[error("{0}")]
    Physics(String),
    /// An MCAP recording failed.
    #[error("MCAP recording failed: {0}")]
    Record(String),
    /// A result file could not be written.
    #[error("cannot write {path}: {message}")]
    Output {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

impl EvalError {
    /// A problem with what was asked (settings, policies, configs) rather than one met while
    /// running: `eval` exits 2 for these, the binding raises ValueError.
    pub fn is_setup(&self) -> bool {
        matches!(
            self,
            EvalError::NoPolicy(_)
                | EvalError::Policy(_)
                | EvalError::Settings(_)
                | EvalError::Config(_)
        )
    }
}
