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

    /// The joint motor that applies [`Actuator::torque`] implicitly ([`PdMode::Implicit`]) over
    /// one physics step starting at speed `qd`. Rapier bounds a motor's torque symmetrically,
    /// `[-max, max]`, while the torque-speed curve is not symmetric at speed; so the middle of
    /// the range, `offset`, is applied as an external torque and the motor covers
    /// `offset +- half_range`. The motor's target absorbs the feed-forward torque and takes the
    /// offset out again (`kp (target - q) = kp (q* - q) + tau_ff - offset`), so that inside the
    /// limits offset and motor sum to the PD law, and at a limit to that limit.
    ///
    /// [`PdMode::Implicit`]: crate::PdMode::Implicit
    #[inline]
    pub fn drive(&self, j: usize, target: f32, qd: f32, feedforward: f32) -> Drive {
        let [min, max] = self.limits(j, qd);
        let offset = 0.5 * (min + max);
        Drive {
            target_rad: target + (feedforward - offset) / self.kp,
            half_range_nm: 0.5 * (max - min),
            offset_nm: offset,
        }
    }

    /// The torque (N m) an implicit PD drive of joint `j` applied over a physics step that ended
    /// at `(q, qd)` and started at speed `qd_start`: the PD law on the end-of-step state (for a
    /// revolute joint `q = q_start + dt qd`, so this is `kp (q* - q_start - dt qd) - kd qd`),
    /// clipped to the limits the step started with. It is exact for the converged solve of the
    /// motor alone; Rapier neither reports a multibody motor's impulse nor iterates its
    /// velocity solve to convergence (one sweep with the contacts), so it is the torque the
    /// motor aimed at.
    #[inline]
    pub fn implicit_torque(
        &self,
        j: usize,
        target: f32,
        q: f32,
        qd: f32,
        feedforward: f32,
        qd_start: f32,
    ) -> f32 {
        let [min, max] = self.limits(j, qd_start);
        (self.kp * (target - q) - self.kd * qd + feedforward)
            .max(min)
            .min(max)
    }

    /// The mass-matrix implicit PD of joint `j` ([`PdMode::ImplicitSpring`]) for one physics
    /// step from `(q, qd)`: an implicit spring resting at `q* + tau_ff / kp` with damping `kd`
    /// while the explicit law's torque is inside the limits, else the limit it passes, held.
    ///
    /// [`PdMode::ImplicitSpring`]: crate::PdMode::ImplicitSpring
    #[inline]
    pub fn spring(&self, j: usize, target: f32, q: f32, qd: f32, feedforward: f32) -> Spring {
        let [min, max] = self.limits(j, qd);
        let tau = self.kp * (target - q) - self.kd * qd + feedforward;
        if min <= tau && tau <= max {
            Spring {
                active: true,
                rest_rad: target + feedforward / self.kp,
                torque_nm: 0.0,
            }
        } else {
            Spring {
                active: false,
                rest_rad: 0.0,
                torque_nm: tau.max(min).min(max),
            }
        }
    }

    /// The torque (N m) `spring` applied over a physics step that ended at `(q, qd)`: exactly
    /// `kp (q* - (q - back_s qd)) - kd qd + tau_ff` while the spring was on, else the held
    /// limit. `back_s` is 0 for backward Euler (the law at the end of the step) and `dt / 2`
    /// for the midpoint spring. The law is evaluated after the step, so it may pass the limits
    /// a little.
    #[inline]
    pub fn spring_torque(
        &self,
        spring: &Spring,
        target: f32,
        q: f32,
        qd: f32,
        feedforward: f32,
        back_s: f32,
    ) -> f32 {
        if spring.active {
            self.kp * (target - (q - back_s * qd)) - self.kd * qd + feedforward
        } else {
            spring.torque_nm
        }
    }

    /// PD stiffness, N m/rad.
    pub fn kp(&self) -> f32 {
        self.kp
    }

    /// PD damping, N m s/rad.
    pub fn kd(&self) -> f32 {
        self.kd
    }
}

/// One physics step of an implicit PD joint motor (see [`Actuator::drive`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Drive {
    /// The motor's position target, rad.
    pub target_rad: f32,
    /// The motor's torque bound, N m (it applies at most this either way).
    pub half_range_nm: f32,
    /// The external torque applied alongside the motor, N m.
    pub offset_nm: f32,
}

/// One physics step of the mass-matrix implicit PD (see [`Actuator::spring`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Spring {
    /// Whether the implicit spring and damper are on.
    pub active: bool,
    /// The spring's rest angle, rad.
    pub rest_rad: f32,
    /// The external torque held over the step while the spring is off, N m.
    pub torque_nm: f32,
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

    /// Offset plus the motor's PD torque (its target shifted) clipped to +-half_range is the
    /// explicit law's torque, inside the limits and at them.
    #[test]
    fn implicit_drive_splits_the_clipped_law() {
        let a = go2_like();
        let kp = 25.0;
        for (target, q, qd, ff) in [
            (0.3, 0.1, 2.0, 0.5),
            (10.0, 0.0, 15.0, 0.0),
            (-10.0, 0.0, 15.0, 1.0),
            (0.2, 0.4, -25.0, -2.0),
        ] {
            for j in [0, 2] {
                let d = a.drive(j, target, qd, ff);
                let motor = (kp * (d.target_rad - q) - a.kd() * qd)
                    .clamp(-d.half_range_nm, d.half_range_nm);
                let want = a.torque(j, target, q, qd, ff);
                assert!(
                    (d.offset_nm + motor - want).abs() < 1e-4,
                    "{j} {target} {qd}"
                );
                assert_eq!(a.implicit_torque(j, target, q, qd, ff, qd), want);
            }
        }
    }
}
