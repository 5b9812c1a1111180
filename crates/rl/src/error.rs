//! Errors of the environment layer.

use thiserror::Error;

/// A configuration could not be loaded or is inconsistent.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not valid TOML.
    #[error("config {path} is not valid TOML: {message}")]
    Parse {
        /// The file.
        path: String,
        /// What the parser said.
        message: String,
    },
    /// A key is unknown or a value has the wrong type.
    #[error("config {path}: bad key or value at `{key}`: {message}")]
    BadKey {
        /// The file.
        path: String,
        /// Dotted path of the offending key.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// `base = ...` files include each other.
    #[error("config {path}: `base` files form a cycle")]
    BaseCycle {
        /// The file.
        path: String,
    },
    /// A reward weight names no known term.
    #[error("unknown reward term `{name}` in [reward.weights]; known terms: {known}")]
    UnknownRewardTerm {
        /// The unknown name.
        name: String,
        /// The known names.
        known: String,
    },
    /// A value is out of range or inconsistent with another.
    #[error("invalid config: {0}")]
    Invalid(String),
}

/// An environment call was given bad input.
#[derive(Debug, Error)]
pub enum EnvError {
    /// A buffer has the wrong length.
    #[error("{what} must have {expected} values ({shape}), got {got}")]
    BadLength {
        /// Which buffer.
        what: &'static str,
        /// The expected length.
        expected: usize,
        /// Its shape in words, e.g. "[num_envs=16, 12]".
        shape: String,
        /// The length given.
        got: usize,
    },
    /// An action is NaN or infinite.
    #[error("action of env {env}, joint {joint} is not finite ({value})")]
    NonFiniteAction {
        /// Env index.
        env: usize,
        /// Joint index (0..12).
        joint: usize,
        /// The value.
        value: f32,
    },
    /// The configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Terrain generation failed.
    #[error("terrain: {0}")]
    Terrain(String),
    /// Simulator setup failed.
    #[error("simulator: {0}")]
    Sim(String),
}
