//! The stair-climbing decision process on top of `stairdog-sim` and `stairdog-terrain`:
//! observations, rewards, terminations, curriculum, metrics, policy inference.
#![warn(missing_docs)]

pub mod bank;
pub mod cfg;
pub mod curriculum;
pub mod env;
pub mod episode;
pub mod error;
pub mod eval;
pub mod gait;
pub mod geom;
pub mod metrics;
pub mod obs;
pub mod policy;
pub mod randomization;
pub mod record;
pub mod reward;
pub mod vec_env;

pub use cfg::{EnvCfg, load_config};
pub use env::{Env, Mode};
pub use error::{ConfigError, EnvError};
pub use vec_env::{StepInfo, VecEnv};
