//! Fidelity scenarios: fixed runs of the Go2 whose outcomes say how far a change of physics
//! settings (rate, solver, collision geometry) moves the simulation away from the reference
//! settings ([`reference_cfg`]: 5 ms physics, 4 steps per 20 ms control step).
//!
//! [`measure`] runs every scenario under one [`SimCfg`]; [`compare`] sets a candidate's numbers
//! against the reference's and judges each difference against [`Tolerances`]. The scenarios:
//!
//! - standing on flat ground and on the test staircase for 2 s ([`Stance`]): base height, foot
//!   penetration, foot slip once settled;
//! - open-loop gaits for 4 s ([`GaitRun`]): a trot on flat ground and marching in place on the
//!   stairs, each an ensemble of worlds started at different phases of the gait, with the base
//!   trajectory sampled at every control step and robust per-run measures (mean speeds, mean
//!   height, yaw rate, power, penetration, stance slip, falls);
//! - a calf step response with the robot floating in zero gravity ([`StepResponse`]), sampled at
//!   every physics step: the place where explicit PD is first to chatter as the step grows.
//!
//! Open-loop gaits are chaotic: two settings that are both faithful can put a trotting robot
//! centimetres apart after a few seconds because one foot touched down a millisecond earlier.
//! So candidates are judged on ensemble means of robust measures, not on pointwise trajectory
//! distance (which [`compare`] reports but does not judge).

mod compare;
mod gait;
mod stance;
mod step_response;

use rapier3d::math::{Pose as RPose, Vector};
use rapier3d::parry::query;
use rapier3d::parry::shape::Ball;

pub use compare::{Check, Limit, Tolerances, compare};
pub use gait::{ENSEMBLE, GaitRun, GaitScenario, WorldGait};
pub use stance::{Stance, StanceScenario};
pub use step_response::StepResponse;

use crate::cfg::SimCfg;
use crate::error::SimError;
use crate::model::RobotModel;
use crate::terrain_shapes::TerrainShapes;

/// The reference settings every candidate is compared with: 5 ms physics steps, 4 per 20 ms
/// control step (Isaac Lab's Go2 rate, which the paper trains with), Rapier's solver at one
/// iteration, the full collision model of the URDF.
pub fn reference_cfg() -> SimCfg {
    SimCfg {
        dt_s: 0.005,
        decimation: 4,
        solver_iterations: 1,
        pgs_iterations: 1,
        stabilization_iterations: 0,
        ccd_substeps: 0,
        ..SimCfg::default()
    }
}

/// Every scenario's outcome under one set of physics settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Fidelity {
    /// The settings measured.
    pub cfg: SimCfg,
    /// Standing on flat ground.
    pub stand_flat: Stance,
    /// Standing on the test staircase, rear feet on the first tread, front on the second.
    pub stand_stairs: Stance,
    /// The trot ensemble on flat ground.
    pub trot_flat: GaitRun,
    /// The marching ensemble on the stairs.
    pub march_stairs: GaitRun,
    /// The floating calf step response.
    pub calf_step: StepResponse,
}

/// Runs every scenario under `cfg`, single-threaded. Deterministic in `cfg`.
///
/// # Errors
/// If `cfg` fails [`SimCfg::validate`], or its control step is not 20 ms (the scenarios
/// compare physics rates at the project's 50 Hz control rate, sample for sample).
pub fn measure(model: &std::sync::Arc<RobotModel>, cfg: &SimCfg) -> Result<Fidelity, SimError> {
    cfg.validate()?;
    let control_dt = cfg.control_dt_s();
    if (control_dt - CONTROL_DT_S).abs() > 1e-4 {
        return Err(SimError::Config(format!(
            "fidelity scenarios need a 20 ms control step, got dt_s * decimation = {control_dt} s"
        )));
    }
    Ok(Fidelity {
        cfg: cfg.clone(),
        stand_flat: StanceScenario::Flat.run(model, cfg)?,
        stand_stairs: StanceScenario::Stairs.run(model, cfg)?,
        trot_flat: GaitScenario::TrotFlat.run(model, cfg)?,
        march_stairs: GaitScenario::MarchStairs.run(model, cfg)?,
        calf_step: StepResponse::run(model, cfg),
    })
}

/// The control step every scenario runs at, seconds.
pub const CONTROL_DT_S: f32 = 0.02;

/// Depth of the deepest overlap of a foot sphere (`centre_m`, `radius_m`) with any terrain
/// piece, metres (0 when it touches nothing). Geometric, so it measures what the solver left,
/// whatever the solver.
pub(crate) fn foot_penetration_m(
    terrain: &TerrainShapes,
    centre_m: [f32; 3],
    radius_m: f32,
) -> f32 {
    let ball = Ball::new(radius_m);
    let at = RPose::from_translation(Vector::from(centre_m));
    terrain
        .shapes()
        .iter()
        .filter_map(|p| query::contact(&at, &ball, &p.pose, p.shape.as_ref(), 0.0).ok()?)
        .map(|c| -c.dist)
        .fold(0.0, f32::max)
}

/// Heading of a unit quaternion `[x, y, z, w]`, rad in (-pi, pi].
pub(crate) fn yaw_of(q: [f32; 4]) -> f32 {
    let [x, y, z, w] = q;
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

/// Mean and sample standard deviation of `v` (0 for fewer than two values).
pub(crate) fn mean_std(v: &[f32]) -> (f32, f32) {
    let n = v.len() as f32;
    if v.is_empty() {
        return (f32::NAN, 0.0);
    }
    let mean = v.iter().sum::<f32>() / n;
    if v.len() < 2 {
        return (mean, 0.0);
    }
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / (n - 1.0);
    (mean, var.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures;

    #[test]
    fn penetration_is_the_overlap_depth() {
        let ground = TerrainShapes::new(&fixtures::flat_ground()).unwrap();
        assert_eq!(foot_penetration_m(&ground, [0.0, 0.0, 0.05], 0.02), 0.0);
        let d = foot_penetration_m(&ground, [1.0, 2.0, 0.017], 0.02);
        assert!((d - 0.003).abs() < 1e-6, "{d}");
    }

    #[test]
    fn yaw_of_a_turn_about_z() {
        let a: f32 = 0.7;
        let q = [0.0, 0.0, (a / 2.0).sin(), (a / 2.0).cos()];
        assert!((yaw_of(q) - a).abs() < 1e-6);
        // A pure pitch has no heading.
        let p = [0.0, (0.3f32).sin(), 0.0, (0.3f32).cos()];
        assert!(yaw_of(p).abs() < 1e-6);
    }

    #[test]
    fn mean_and_spread() {
        let (m, s) = mean_std(&[1.0, 2.0, 3.0]);
        assert!((m - 2.0).abs() < 1e-6 && (s - 1.0).abs() < 1e-6);
    }

    #[test]
    fn only_20_ms_control_steps_are_measured() {
        let model = RobotModel::go2().unwrap();
        let cfg = SimCfg {
            decimation: 2,
            ..reference_cfg()
        };
        let err = measure(&model, &cfg).unwrap_err().to_string();
        assert!(err.contains("20 ms"), "{err}");
    }
}
