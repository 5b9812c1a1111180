//! Errors of terrain generation: every message names the bad parameter and its value.

use crate::kind::TerrainKind;

/// Why a terrain could not be generated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TerrainError {
    /// A parameter is out of its valid range.
    #[error("invalid terrain parameter `{param}` = {value}: {reason}")]
    InvalidParam {
        /// Dotted path of the parameter, e.g. `spiral.revolutions`.
        param: String,
        /// Its value.
        value: f64,
        /// What is wrong with it.
        reason: String,
    },
    /// The requested level is not in the table.
    #[error("{kind} has no {table} level {level} (valid: 0..{count})")]
    LevelOutOfRange {
        /// The terrain kind.
        kind: TerrainKind,
        /// `"train"` or `"test"`.
        table: &'static str,
        /// The requested level index.
        level: usize,
        /// How many levels the table has.
        count: usize,
    },
    /// A terrain kind name that is not one of ours.
    #[error("unknown terrain kind {name:?}; valid kinds: pyramid, straight, lshaped, spiral")]
    UnknownKind {
        /// The name given.
        name: String,
    },
}

impl TerrainError {
    /// Shorthand for [`TerrainError::InvalidParam`].
    pub(crate) fn invalid(param: impl Into<String>, value: f32, reason: impl Into<String>) -> Self {
        // Through the f32's shortest decimal form, so a message says 0.8, not 0.800000011920929.
        let value = value.to_string().parse().unwrap_or(f64::from(value));
        TerrainError::InvalidParam {
            param: param.into(),
            value,
            reason: reason.into(),
        }
    }
}
