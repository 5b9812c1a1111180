//! The joint actuator: a PD law clipped by a DC-motor torque-speed curve (Isaac Lab's
//! `DCMotor`, as in its Go2 config).

use crate::cfg::SimCfg;
use crate::model::NUM_JOINTS;

/// PD gains and the motor limits of the 12 joints.
#[derive(Clone, Debug, PartialEq)]
pub struct Actuator {
    kp: f32,
    kd: f32,
    saturation_nm: f32,
    velocity_limit_rad_s: f32,
    effort_nm: [f32; NUM_JOINTS],
}

impl Actuator {
    /// The actuator of `cfg`, with per-joint effort limits (N m) from the URDF.
    pub fn new(cfg: &SimCfg, effort_nm: &[f32; NUM_JOINTS]) -> Actuator {
        Actuator {
            kp: cfg.kp,
            kd: cfg.kd,
            saturation_nm: cfg.torque_saturation_nm,
            velocity_limit_rad_s: cfg.velocity_limit_rad_s,
            effort_nm: *effort_nm,
        }
    }

    /// The torque range `[min, max]` (N m) of joint `j` turning at `qd` rad/s. At speed the
    /// torque that drives the motion falls linearly from the saturation torque to zero at the
    /// velocity limit, while braking torque grows; both stay within the effort limit.
    #[inline]
    pub fn limits(&self, j: usize, qd: f32) -> [f32; 2] {
        let effort = self.effort_nm[j];
        let speed = qd / self.velocity_limit_rad_s;
        // max/min rather than clamp: they never panic, whatever a non-finite speed gives.
        let max = (self.saturation_nm * (1.0 - speed)).max(0.0).min(effort);
        let min = (self.saturation_nm * (-1.0 - speed)).max(-effort).min(0.0);
        [min, max]
    }

    /// The torque (N m) of joint `j`: `kp (q* - q) - kd qd + tau_ff`, clipped to
    /// [`Actuator::limits`].
    #[inline]
    pub fn torque(&self, j: usize, target: f32, q: f32, qd: f32, feedforward: f32) -> f32 {
        let [min, max] = self.limits(j, qd);
        (self.kp * (target - q) - self.kd * qd + feedforward)
            .max(min)
            .min(max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn go2_like() -> Actuator {
        let mut effort = [23.7; NUM_JOINTS];
        effort[2] = 45.43;
        Actuator::new(&SimCfg::default(), &effort)
    }

    #[test]
    fn pd_law_inside_the_limits() {
        let a = go2_like();
        // 25 * 0.2 - 0.5 * 2 + 0.5 = 4.5
        assert!((a.torque(0, 0.3, 0.1, 2.0, 0.5) - 4.5).abs() < 1e-6);
    }

    #[test]
    fn saturation_at_rest_and_speed_derating() {
        let a = go2_like();
        assert_eq!(a.torque(0, 10.0, 0.0, 0.0, 0.0), 23.5);
        assert_eq!(a.torque(0, -10.0, 0.0, 0.0, 0.0), -23.5);
        // Moving forward at 15 rad/s: half the saturation torque is left forward.
        assert_eq!(a.limits(0, 15.0), [-23.7, 11.75]);
        // At and beyond the velocity limit nothing drives the motion further.
        assert_eq!(a.limits(0, 30.0)[1], 0.0);
        assert_eq!(a.limits(0, 45.0), [-23.7, 0.0]);
        // Braking a fast calf may use its higher effort limit, never more.
        assert_eq!(a.limits(2, 40.0)[0], -45.43);
        assert_eq!(a.limits(2, -15.0), [-11.75, 35.25]);
    }
}
