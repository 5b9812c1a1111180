//! Per-episode changes of a world's physical parameters, for domain randomization: the
//! simulator applies them; what to draw, and when, is the environment's business.

use crate::cfg::SimCfg;
use crate::error::SimError;

/// Physical parameters of one world that may differ from its [`SimCfg`] and robot model. The
/// default is the identity (nothing changes). Applied by [`World::set_variation`] from the next
/// reset on.
///
/// [`World::set_variation`]: crate::World::set_variation
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhysicsVariation {
    /// Coulomb friction of every robot and terrain collider, replacing [`SimCfg::friction`];
    /// `None` keeps the config's. Must be finite and >= 0.
    pub friction: Option<f32>,
    /// Factor on the PD stiffness [`SimCfg::kp`]. Must be finite and > 0. Default 1.
    pub kp_scale: f32,
    /// Factor on the PD damping [`SimCfg::kd`]. Must be finite and > 0. Default 1.
    pub kd_scale: f32,
    /// Factor on the motors' torque-speed curve and effort limits (a weaker or stronger motor
    /// at the same gains). Must be finite and > 0. Default 1.
    pub motor_strength: f32,
    /// Mass added to the base link, kg (negative removes, keeping at least 10 % of the base's
    /// own); its inertia scales with its mass. Default 0.
    pub base_added_mass_kg: f32,
    /// Shift of the base link's centre of mass, in the base frame, m. Default zero.
    pub base_com_offset_m: [f32; 3],
}

impl Default for PhysicsVariation {
    fn default() -> Self {
        PhysicsVariation {
            friction: None,
            kp_scale: 1.0,
            kd_scale: 1.0,
            motor_strength: 1.0,
            base_added_mass_kg: 0.0,
            base_com_offset_m: [0.0; 3],
        }
    }
}

impl PhysicsVariation {
    /// Check every value; `base_mass_kg` is the base link's own mass (without it, the added mass
    /// is only checked to be finite).
    pub fn validate(&self, base_mass_kg: Option<f32>) -> Result<(), SimError> {
        let bad = |what: &str, v: f32, why: &str| {
            Err(SimError::Config(format!("variation {what} = {v} {why}")))
        };
        if let Some(f) = self.friction
            && !(f.is_finite() && f >= 0.0)
        {
            return bad("friction", f, "must be finite and >= 0");
        }
        for (what, v) in [
            ("kp_scale", self.kp_scale),
            ("kd_scale", self.kd_scale),
            ("motor_strength", self.motor_strength),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(what, v, "must be finite and > 0");
            }
        }
        let m = self.base_added_mass_kg;
        if !(m.is_finite() && base_mass_kg.is_none_or(|b| b + m >= 0.1 * b)) {
            return bad(
                "base_added_mass_kg",
                m,
                "must be finite and keep >= 10 % of the base mass",
            );
        }
        if let Some(v) = self
            .base_com_offset_m
            .iter()
            .find(|v| !v.is_finite() || v.abs() > 0.5)
        {
            return bad("base_com_offset_m", *v, "must be finite and within +-0.5 m");
        }
        Ok(())
    }

    /// `cfg` with this variation's friction, gains and motor curve.
    pub(crate) fn apply(&self, cfg: &SimCfg) -> SimCfg {
        SimCfg {
            friction: self.friction.unwrap_or(cfg.friction),
            kp: cfg.kp * self.kp_scale,
            kd: cfg.kd * self.kd_scale,
            torque_saturation_nm: cfg.torque_saturation_nm * self.motor_strength,
            ..cfg.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{self, Gait};
    use crate::{ResetState, RobotModel, RobotState, TerrainShapes, World};

    fn world(v: Option<PhysicsVariation>) -> World {
        let model = RobotModel::go2().unwrap();
        let mut w = World::new(model.clone(), &SimCfg::default());
        if let Some(v) = v {
            w.set_variation(v).unwrap();
        }
        w.set_terrain(&TerrainShapes::new(&fixtures::flat_ground()).unwrap());
        w.reset(&ResetState::standing(&model, [0.0, 0.0, 0.33]));
        w
    }

    /// Base position and orientation, joint positions and speeds.
    type Key = ([f32; 3], [f32; 4], [f32; 12], [f32; 12]);

    fn key(s: &RobotState) -> Key {
        (s.base_pos, s.base_quat, s.q, s.qd)
    }

    fn trot(w: &mut World, steps: usize) -> Vec<Key> {
        let model = w.model().clone();
        (0..steps)
            .map(|k| {
                w.set_joint_targets(&Gait::Trot.targets(&model, k as f32 * 0.02));
                w.step();
                key(w.state())
            })
            .collect()
    }

    #[test]
    fn the_identity_variation_changes_nothing() {
        let (mut a, mut b) = (world(None), world(Some(PhysicsVariation::default())));
        assert_eq!(trot(&mut a, 40), trot(&mut b, 40));
    }

    #[test]
    fn friction_replaces_every_colliders_coefficient() {
        let w = world(None);
        assert!(w.collider_frictions().iter().all(|&f| f == 1.0));
        let v = PhysicsVariation {
            friction: Some(0.3),
            ..Default::default()
        };
        let w = world(Some(v));
        let f = w.collider_frictions();
        assert!(f.len() > 10 && f.iter().all(|&f| f == 0.3), "{f:?}");
        assert_eq!(w.cfg().kp, SimCfg::default().kp, "gains untouched");
    }

    #[test]
    fn gains_and_motor_strength_scale_the_actuator_only() {
        let base = world(None);
        let v = PhysicsVariation {
            kp_scale: 1.5,
            kd_scale: 0.5,
            motor_strength: 0.8,
            ..Default::default()
        };
        let w = world(Some(v));
        let c = SimCfg::default();
        assert_eq!(
            (w.actuator().kp(), w.actuator().kd()),
            (c.kp * 1.5, c.kd * 0.5)
        );
        for j in 0..12 {
            let [lo, hi] = w.actuator().limits(j, 0.0);
            let [blo, bhi] = base.actuator().limits(j, 0.0);
            assert!((lo - 0.8 * blo).abs() < 1e-5 && (hi - 0.8 * bhi).abs() < 1e-5);
        }
        assert_eq!(w.collider_frictions(), base.collider_frictions());
        assert_eq!(w.total_mass_kg(), base.total_mass_kg());
    }

    #[test]
    fn added_mass_and_com_offset_change_the_base_only() {
        let base = world(None);
        let heavy = world(Some(PhysicsVariation {
            base_added_mass_kg: 2.0,
            ..Default::default()
        }));
        assert!((heavy.total_mass_kg() - base.total_mass_kg() - 2.0).abs() < 1e-4);
        assert_eq!(heavy.actuator(), base.actuator());
        let shifted = world(Some(PhysicsVariation {
            base_com_offset_m: [0.05, 0.0, 0.0],
            ..Default::default()
        }));
        assert!((shifted.total_mass_kg() - base.total_mass_kg()).abs() < 1e-5);
        // Standing still, a heavier base sits lower and a forward CoM pitches the base.
        let (mut b, mut h, mut s) = (base, heavy, shifted);
        let model = b.model().clone();
        for w in [&mut b, &mut h, &mut s] {
            for _ in 0..50 {
                w.set_joint_targets(&model.default_pose());
                w.step();
            }
        }
        assert!(h.state().base_pos[2] < b.state().base_pos[2] - 1e-3);
        assert_ne!(s.state().base_quat, b.state().base_quat);
    }

    #[test]
    fn a_full_step_of_delay_replays_the_previous_targets() {
        let model = RobotModel::go2().unwrap();
        let (mut delayed, mut plain) = (world(None), world(None));
        delayed.set_action_delay(delayed.cfg().decimation).unwrap();
        let rest = model.default_pose();
        let targets: Vec<_> = (0..20)
            .map(|k| Gait::Trot.targets(&model, 0.02 * k as f32))
            .collect();
        for k in 0..20 {
            delayed.set_joint_targets(&targets[k]);
            delayed.step();
            plain.set_joint_targets(if k == 0 { &rest } else { &targets[k - 1] });
            plain.step();
            assert_eq!(key(delayed.state()), key(plain.state()), "step {k}");
        }
        assert!(delayed.set_action_delay(5).is_err());
    }

    #[test]
    fn a_push_adds_to_the_base_velocity() {
        let (mut pushed, mut still) = (world(None), world(None));
        pushed.push_base([0.8, 0.0, 0.0]);
        pushed.step();
        still.step();
        let dv = pushed.state().lin_vel_w[0] - still.state().lin_vel_w[0];
        assert!(dv > 0.4 && dv < 0.9, "{dv}");
    }

    #[test]
    fn bad_variations_are_errors_naming_the_field() {
        let mut w = world(None);
        for (v, field) in [
            (
                PhysicsVariation {
                    friction: Some(-0.1),
                    ..Default::default()
                },
                "friction",
            ),
            (
                PhysicsVariation {
                    kp_scale: 0.0,
                    ..Default::default()
                },
                "kp_scale",
            ),
            (
                PhysicsVariation {
                    motor_strength: f32::NAN,
                    ..Default::default()
                },
                "motor_strength",
            ),
            (
                PhysicsVariation {
                    base_added_mass_kg: -100.0,
                    ..Default::default()
                },
                "base_added_mass_kg",
            ),
            (
                PhysicsVariation {
                    base_com_offset_m: [0.0, 2.0, 0.0],
                    ..Default::default()
                },
                "base_com_offset_m",
            ),
        ] {
            let e = w.set_variation(v).unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
    }
}
