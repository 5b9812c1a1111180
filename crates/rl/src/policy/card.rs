//! The policy card: the sidecar JSON `python -m stairdog.export` writes beside the ONNX file
//! (and into its metadata), and the checks that the policy fits the environment it is run in.

use super::{METADATA_KEY, PolicyError};
use crate::cfg::{EnvCfg, load_config_str};
use crate::obs::ObsLayout;
use serde::{Deserialize, Serialize};
use stairdog_sim::RobotModel;
use std::path::{Path, PathBuf};
use tract_onnx::pb;

/// Value of the card's `format` key this code reads.
pub const CARD_FORMAT: &str = "stairdog-policy/1";

/// Largest difference tolerated between a recorded float and the environment's, e.g. the
/// default pose (JSON round trip of f32 values through f64).
const FLOAT_TOLERANCE: f32 = 1e-6;

/// One observation segment as the card records it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CardSegment {
    /// Segment name.
    pub name: String,
    /// First index.
    pub offset: usize,
    /// Number of values.
    pub size: usize,
}

/// What a consumer needs to feed and read the policy, and where it came from (the keys of the
/// exporter's sidecar JSON; unknown keys are ignored so the exporter can add some).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyCard {
    /// `"stairdog-policy/1"`.
    pub format: String,
    /// Observation segments, in order.
    pub obs_layout: Vec<CardSegment>,
    /// Observation size (521).
    pub obs_dim: usize,
    /// Action size (12).
    pub action_dim: usize,
    /// Joint targets = default pose + action_scale x action, rad per unit.
    pub action_scale: f32,
    /// Default joint pose, rad, in `joint_names` order.
    pub default_joint_pos: Vec<f32>,
    /// Joint order of actions and joint observations.
    pub joint_names: Vec<String>,
    /// Control period the policy was trained at, s.
    pub step_dt: f32,
    /// The run's fully resolved config (env tables and learner tables), or empty.
    #[serde(default)]
    pub config_toml: String,
    /// The checkpoint it was exported from.
    #[serde(default)]
    pub source_checkpoint: String,
    /// Training iteration of that checkpoint.
    #[serde(default)]
    pub iteration: u64,
    /// Environment steps of training behind it.
    #[serde(default)]
    pub env_steps: u64,
}

impl PolicyCard {
    /// The card of the ONNX file at `onnx`: its `.json` sibling if present, else the graph's
    /// `stairdog_policy` metadata entry.
    pub fn find(onnx: &Path, proto: &pb::ModelProto) -> Result<Self, PolicyError> {
        let sidecar = onnx.with_extension("json");
        let (text, origin) = if sidecar.is_file() {
            let text = std::fs::read_to_string(&sidecar).map_err(|e| PolicyError::Card {
                path: onnx.to_path_buf(),
                message: format!("cannot read its card {}: {e}", sidecar.display()),
            })?;
            (text, sidecar.display().to_string())
        } else if let Some(e) = proto.metadata_props.iter().find(|e| e.key == METADATA_KEY) {
            (e.value.clone(), format!("its `{METADATA_KEY}` metadata"))
        } else {
            return Err(PolicyError::Card {
                path: onnx.to_path_buf(),
                message: format!(
                    "no card: neither {} nor `{METADATA_KEY}` metadata in the graph; export the \
                     policy with `python -m stairdog.export RUN --out {}`",
                    sidecar.display(),
                    onnx.display()
                ),
            });
        };
        Self::parse(&text).map_err(|message| PolicyError::Card {
            path: onnx.to_path_buf(),
            message: format!("{origin}: {message}"),
        })
    }

    /// Parse the card's JSON text.
    pub fn parse(text: &str) -> Result<Self, String> {
        let card: PolicyCard = serde_json::from_str(text).map_err(|e| e.to_string())?;
        if card.format != CARD_FORMAT {
            return Err(format!(
                "format is `{}`, this build reads `{CARD_FORMAT}`",
                card.format
            ));
        }
        Ok(card)
    }

    /// The env config the policy was trained with, if the card carries it.
    pub fn env_config(&self, onnx: &Path) -> Result<Option<EnvCfg>, PolicyError> {
        if self.config_toml.trim().is_empty() {
            return Ok(None);
        }
        load_config_str(&self.config_toml, Path::new("."))
            .map(Some)
            .map_err(|e| PolicyError::Card {
                path: onnx.to_path_buf(),
                message: format!("its recorded config_toml does not load: {e}"),
            })
    }

    /// Every way the policy differs from the environment it is about to drive; empty if none.
    pub fn differences(&self, layout: &ObsLayout, cfg: &EnvCfg, model: &RobotModel) -> Vec<String> {
        let mut out = Vec::new();
        let ours: Vec<CardSegment> = layout
            .segments()
            .iter()
            .map(|s| CardSegment {
                name: s.name.to_string(),
                offset: s.offset,
                size: s.size,
            })
            .collect();
        if self.obs_layout != ours {
            out.push(format!(
                "observation layout: policy {} vs env {}",
                fmt_layout(&self.obs_layout),
                fmt_layout(&ours)
            ));
        }
        if self.obs_dim != layout.dim() {
            out.push(format!(
                "obs_dim: policy {} vs env {}",
                self.obs_dim,
                layout.dim()
            ));
        }
        if self.action_dim != 12 {
            out.push(format!("action_dim: policy {} vs env 12", self.action_dim));
        }
        if (self.action_scale - cfg.action.scale).abs() > FLOAT_TOLERANCE {
            out.push(format!(
                "action scale: policy {} vs env action.scale {}",
                self.action_scale, cfg.action.scale
            ));
        }
        let pose = model.default_pose();
        let pose_differs = self.default_joint_pos.len() != pose.len()
            || self
                .default_joint_pos
                .iter()
                .zip(&pose)
                .any(|(a, b)| (a - b).abs() > FLOAT_TOLERANCE);
        if pose_differs {
            out.push(format!(
                "default joint pose: policy {:?} vs env {:?}",
                self.default_joint_pos, pose
            ));
        }
        if self.joint_names.as_slice() != model.joint_names().as_slice() {
            out.push(format!(
                "joint order: policy {:?} vs env {:?}",
                self.joint_names,
                model.joint_names()
            ));
        }
        if (self.step_dt - cfg.step_dt_s()).abs() > FLOAT_TOLERANCE {
            out.push(format!(
                "control step: policy {} s vs env {} s",
                self.step_dt,
                cfg.step_dt_s()
            ));
        }
        out
    }

    /// [`differences`](Self::differences) as an error naming the policy file.
    pub fn check(
        &self,
        onnx: &Path,
        layout: &ObsLayout,
        cfg: &EnvCfg,
        model: &RobotModel,
    ) -> Result<(), PolicyError> {
        let differences = self.differences(layout, cfg, model);
        if differences.is_empty() {
            Ok(())
        } else {
            Err(PolicyError::Mismatch {
                path: PathBuf::from(onnx),
                differences,
            })
        }
    }
}

fn fmt_layout(l: &[CardSegment]) -> String {
    let parts: Vec<String> = l
        .iter()
        .map(|s| format!("{}@{}+{}", s.name, s.offset, s.size))
        .collect();
    format!("[{}]", parts.join(", "))
}
