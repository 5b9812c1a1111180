//! A calf step response with the robot floating in zero gravity, sampled at every physics step.
//!
//! The PD torque is computed from the joint state at the start of each physics step and held
//! over it, and Rapier integrates semi-implicitly (velocity first, then position). For one
//! joint of inverse inertia `m` (1/(kg m^2)) under `tau = -kp x - kd v`, a step of `h` seconds
//! maps `(x, v)` linearly; the map's eigenvalues have product `1 - kd h m` and both lie inside
//! the unit circle only while `(kd h + kp h^2 / 2) m < 2`. Once `kd h m > 1` one eigenvalue is
//! negative: a part of every disturbance flips sign at each physics step (chatter), decaying
//! more slowly the closer the stability number gets to 2. The calf, the lightest distal link,
//! has the largest `m`; its response in the air (no contact to add inertia) is where a larger
//! step shows this first.

use std::sync::Arc;

use crate::cfg::SimCfg;
use crate::model::{NUM_JOINTS, RobotModel};
use crate::state::{ResetState, StepStatus};
use crate::world::World;

/// The joint stepped: FL calf.
const JOINT: usize = 2;
/// Size of the target step, rad (towards a straighter knee).
const STEP_RAD: f32 = 0.3;
/// Length of the response, seconds.
const RESPONSE_S: f32 = 0.2;
/// Joint speeds below this are rest, not motion, when counting reversals, rad/s.
const REST_RAD_S: f32 = 0.05;

/// What the step response showed.
#[derive(Clone, Debug, PartialEq)]
pub struct StepResponse {
    /// `(time s, joint angle - start angle rad)` after every physics step.
    pub samples: Vec<(f32, f32)>,
    /// How far the joint went past the target, rad (0 if it never did).
    pub overshoot_rad: f32,
    /// Sign reversals of the joint velocity while it moves faster than 0.05 rad/s: about one
    /// for a well-damped response, one per physics step while it chatters.
    pub velocity_reversals: usize,
    /// Distance from the target at the end (0.2 s), rad.
    pub final_error_rad: f32,
    /// `max_j kd dt m_j` over the joints at the start pose (`m_j` = `diag(M^-1)`, base free):
    /// above 1 explicit PD has a sign-alternating mode.
    pub damping_number: f32,
    /// `max_j (kd dt + kp dt^2 / 2) m_j`: explicit PD is unstable at 2 and above.
    pub stability_number: f32,
    /// Whether the world stopped on a non-finite value.
    pub non_finite: bool,
}

impl StepResponse {
    /// Steps the FL calf target by 0.3 rad with the robot at rest in the air, gravity off,
    /// physics as in `cfg` (its dt and PD law; the response is read at every physics step).
    pub fn run(model: &Arc<RobotModel>, cfg: &SimCfg) -> StepResponse {
        let floating = SimCfg {
            gravity_m_s2: 0.0,
            decimation: 1,
            ..cfg.clone()
        };
        let mut w = World::new(model.clone(), &floating);
        w.reset(&ResetState::standing(model, [0.0, 0.0, 1.0]));
        let minv = w.joint_inverse_inertia();
        let h = cfg.dt_s;
        let max_over =
            |f: &dyn Fn(f32) -> f32| (0..NUM_JOINTS).map(|j| f(minv[j])).fold(0.0, f32::max);
        let damping_number = max_over(&|m| cfg.kd * h * m);
        let stability_number = max_over(&|m| (cfg.kd * h + cfg.kp * h * h / 2.0) * m);

        let q0 = w.state().q[JOINT];
        let mut targets = *w.joint_targets();
        targets[JOINT] += STEP_RAD;
        w.set_joint_targets(&targets);
        let steps = (RESPONSE_S / h).round() as usize;
        let mut samples = Vec::with_capacity(steps);
        let (mut reversals, mut last_sign) = (0, 0.0f32);
        let mut non_finite = false;
        for k in 0..steps {
            if w.step() == StepStatus::NonFinite {
                non_finite = true;
                break;
            }
            let s = w.state();
            samples.push(((k + 1) as f32 * h, s.q[JOINT] - q0));
            let v = s.qd[JOINT];
            if v.abs() > REST_RAD_S {
                if last_sign != 0.0 && v.signum() != last_sign {
                    reversals += 1;
                }
                last_sign = v.signum();
            }
        }
        let overshoot_rad = samples
            .iter()
            .map(|(_, x)| x - STEP_RAD)
            .fold(0.0, f32::max);
        let final_error_rad = samples
            .last()
            .map_or(f32::NAN, |(_, x)| (x - STEP_RAD).abs());
        StepResponse {
            samples,
            overshoot_rad,
            velocity_reversals: reversals,
            final_error_rad,
            damping_number,
            stability_number,
            non_finite,
        }
    }

    /// Largest distance between this response and `reference`'s, rad, with this one
    /// interpolated linearly at the reference's sample times (those within its span).
    pub fn max_deviation_rad(&self, reference: &StepResponse) -> f32 {
        let at = |t: f32| -> Option<f32> {
            let i = self.samples.iter().position(|(ts, _)| *ts >= t - 1e-6)?;
            let (t1, x1) = self.samples[i];
            let (t0, x0) = if i == 0 {
                (0.0, 0.0)
            } else {
                self.samples[i - 1]
            };
            Some(x0 + (x1 - x0) * (t - t0) / (t1 - t0).max(1e-9))
        };
        reference
            .samples
            .iter()
            .filter_map(|(t, x)| Some((at(*t)? - x).abs()))
            .fold(0.0, f32::max)
    }
}
