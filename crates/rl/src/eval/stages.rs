//! The stage comparison (the paper's Fig. 9): the stage-1 policy on every stair type against
//! each type's own stage-2 policy, at level 3.

use super::Job;
use super::error::EvalError;
use super::select::{HOW_TO_EXPORT, STAGE1_FILE, stage2_file};
use stairdog_terrain::TerrainKind;
use std::path::{Path, PathBuf};

/// The level the paper compares the stages on (1-based).
pub const STAGE_LEVEL: usize = 3;

/// Policies and jobs of a stage comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct StagePlan {
    /// Policy files; index 0 is the stage-1 policy.
    pub policies: Vec<PathBuf>,
    /// Jobs: per type and level, stage 1 then (if it exists) the type's stage 2.
    pub jobs: Vec<Job>,
    /// Stage-2 policies that were not found.
    pub notes: Vec<String>,
}

/// The plan for folder `dir`: `stage1_pyramid.onnx` (required) and `stage2_<type>.onnx` (each
/// optional) on `kinds` at `levels`.
pub fn plan_stages(
    dir: &Path,
    kinds: &[TerrainKind],
    levels: &[usize],
) -> Result<StagePlan, EvalError> {
    let stage1 = dir.join(STAGE1_FILE);
    if !stage1.is_file() {
        return Err(EvalError::NoPolicy(format!(
            "--compare-stages needs the stage-1 policy {}; {HOW_TO_EXPORT}",
            stage1.display()
        )));
    }
    let mut plan = StagePlan {
        policies: vec![stage1],
        jobs: Vec::new(),
        notes: Vec::new(),
    };
    for &kind in kinds.iter().filter(|k| **k != TerrainKind::Pyramid) {
        let own = dir.join(stage2_file(kind));
        let stage2 = if own.is_file() {
            plan.policies.push(own);
            Some(plan.policies.len() - 1)
        } else {
            plan.notes
                .push(format!("no {}: {kind} has no stage-2 bar", own.display()));
            None
        };
        for &level in levels {
            plan.jobs.push(Job {
                policy: 0,
                kind,
                level,
                stage: 1,
            });
            if let Some(p) = stage2 {
                plan.jobs.push(Job {
                    policy: p,
                    kind,
                    level,
                    stage: 2,
                });
            }
        }
    }
    Ok(plan)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stage1_runs_everywhere_and_stage2_only_on_its_own_type() {
        let d = std::env::temp_dir().join(format!("stairdog-stages-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        for f in ["stage1_pyramid.onnx", "stage2_lshaped.onnx"] {
            std::fs::write(d.join(f), b"x").unwrap();
        }
        let kinds = [TerrainKind::Straight, TerrainKind::LShaped];
        let p = plan_stages(&d, &kinds, &[STAGE_LEVEL]).unwrap();
        assert_eq!(
            p.policies,
            vec![d.join("stage1_pyramid.onnx"), d.join("stage2_lshaped.onnx")]
        );
        let jobs: Vec<(usize, TerrainKind, u8)> =
            p.jobs.iter().map(|j| (j.policy, j.kind, j.stage)).collect();
        assert_eq!(
            jobs,
            vec![
                (0, TerrainKind::Straight, 1),
                (0, TerrainKind::LShaped, 1),
                (1, TerrainKind::LShaped, 2)
            ]
        );
        assert!(p.notes[0].contains("stage2_straight.onnx"));
        std::fs::remove_file(d.join("stage1_pyramid.onnx")).unwrap();
        assert!(plan_stages(&d, &kinds, &[3]).is_err());
    }
}
