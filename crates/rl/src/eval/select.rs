//! Which policy runs on which stair type, and the env config each one runs under.
//!
//! From a folder (`policies/` by default): `stage2_<type>.onnx` for each type, else the stage-1
//! policy `stage1_pyramid.onnx` (said in a note). The env config is the one the policy was
//! trained with (its card's resolved `config_toml`), unless the caller names a config file;
//! a policy whose card carries none runs under the fallback file (`configs/eval.toml`).

use super::error::EvalError;
use crate::cfg::{EnvCfg, apply_overrides, load_config};
use crate::obs::ObsLayout;
use crate::policy::OnnxPolicy;
use stairdog_sim::RobotModel;
use stairdog_terrain::TerrainKind;
use std::path::{Path, PathBuf};

/// File name of the stage-1 policy in a policy folder.
pub const STAGE1_FILE: &str = "stage1_pyramid.onnx";

/// File name of the stage-2 policy of `kind`.
pub fn stage2_file(kind: TerrainKind) -> String {
    format!("stage2_{}.onnx", kind.name())
}

/// How to get a policy, for the error when there is none.
pub const HOW_TO_EXPORT: &str = "train one and export it, e.g.\n  \
    python -m stairdog.train --config configs/stage1_pyramid.toml\n  \
    python -m stairdog.export runs/<run> --out policies/stage1_pyramid.onnx\n\
    (see docs/evaluation.md), or pass --policy FILE.onnx";

/// The policy chosen for one stair type.
#[derive(Clone, Debug, PartialEq)]
pub struct Assignment {
    /// Stair type.
    pub kind: TerrainKind,
    /// Policy file.
    pub path: PathBuf,
    /// Why a fallback was used, if one was.
    pub note: Option<String>,
}

/// The default choice from folder `dir` for each of `kinds`.
pub fn assign_from_dir(dir: &Path, kinds: &[TerrainKind]) -> Result<Vec<Assignment>, EvalError> {
    let stage1 = dir.join(STAGE1_FILE);
    let mut out = Vec::new();
    for &kind in kinds {
        let own = if kind == TerrainKind::Pyramid {
            stage1.clone()
        } else {
            dir.join(stage2_file(kind))
        };
        if own.is_file() {
            out.push(Assignment {
                kind,
                path: own,
                note: None,
            });
        } else if stage1.is_file() {
            out.push(Assignment {
                kind,
                path: stage1.clone(),
                note: Some(format!(
                    "no {}: {kind} is evaluated with the stage-1 policy {}",
                    own.display(),
                    stage1.display()
                )),
            });
        } else {
            return Err(EvalError::NoPolicy(format!(
                "no policy for {kind}: neither {} nor {} exists; {HOW_TO_EXPORT}",
                own.display(),
                stage1.display()
            )));
        }
    }
    Ok(out)
}

/// A policy ready to run, with the env config it runs under.
pub struct LoadedPolicy {
    /// The policy.
    pub policy: OnnxPolicy,
    /// Its name in reports (file stem).
    pub name: String,
    /// The env config.
    pub env_cfg: EnvCfg,
    /// Where the env config came from, in words.
    pub config_origin: String,
}

/// Where the env config of a policy comes from.
#[derive(Clone, Debug)]
pub enum ConfigChoice {
    /// The card's config, else this file.
    CardElse(PathBuf),
    /// Always this file.
    File(PathBuf),
}

/// Load `path`, pick its env config, apply `overrides` to it (`cfg::parse_override` tables;
/// `eval --set`) and check that the policy fits the result.
pub fn load_policy(
    path: &Path,
    config: &ConfigChoice,
    overrides: &[toml::Table],
    model: &RobotModel,
) -> Result<LoadedPolicy, EvalError> {
    let policy = OnnxPolicy::load(path)?;
    let from_file = |p: &Path| {
        load_config(p)
            .map_err(|e| EvalError::Config(format!("env config for {}: {e}", path.display())))
    };
    let (env_cfg, config_origin) = match config {
        ConfigChoice::File(p) => (from_file(p)?, p.display().to_string()),
        ConfigChoice::CardElse(p) => match policy.card().env_config(path)? {
            Some(cfg) => (cfg, "the policy's training config".to_string()),
            None => (from_file(p)?, p.display().to_string()),
        },
    };
    let env_cfg = apply_overrides(&env_cfg, overrides)
        .map_err(|e| EvalError::Config(format!("overrides for {}: {e}", path.display())))?;
    policy
        .card()
        .check(path, &ObsLayout::default(), &env_cfg, model)?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string());
    Ok(LoadedPolicy {
        policy,
        name,
        env_cfg,
        config_origin,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir_with(files: &[&str], tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("stairdog-select-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        for f in files {
            std::fs::write(d.join(f), b"x").unwrap();
        }
        d
    }

    #[test]
    fn stage2_files_are_preferred_and_stage1_fills_the_gaps_with_a_note() {
        let d = dir_with(&["stage1_pyramid.onnx", "stage2_straight.onnx"], "fallback");
        let kinds = [TerrainKind::Straight, TerrainKind::Spiral];
        let a = assign_from_dir(&d, &kinds).unwrap();
        assert_eq!(a[0].path, d.join("stage2_straight.onnx"));
        assert!(a[0].note.is_none());
        assert_eq!(a[1].path, d.join("stage1_pyramid.onnx"));
        assert!(a[1].note.as_deref().unwrap().contains("stage2_spiral.onnx"));
    }

    #[test]
    fn an_empty_folder_says_how_to_get_a_policy() {
        let d = dir_with(&[], "empty");
        let e = assign_from_dir(&d, &[TerrainKind::LShaped])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("stage2_lshaped.onnx") && e.contains("python -m stairdog.export"),
            "{e}"
        );
    }
}
