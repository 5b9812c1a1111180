//! Simulation settings: time steps, the actuator model and the Rapier solver.

use serde::{Deserialize, Serialize};

use crate::error::SimError;

/// Everything that shapes the physics of one world. Loaded from the `[sim]` table of an env
/// config; unknown keys are an error. Every default below is the value the project trains with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimCfg {
    /// Physics time step, seconds. Default 0.005 (200 Hz), the fidelity reference: 10 ms and
    /// 6.67 ms steps fail its fidelity bar (docs/perf.md, "Physics rate and fidelity").
    pub dt_s: f32,
    /// Physics steps per control step; the PD law runs at every physics step. Default 4
    /// (50 Hz control).
    pub decimation: u32,
    /// PD stiffness, N m/rad. Default 25 (Isaac Lab's Go2 actuator).
    pub kp: f32,
    /// PD damping, N m s/rad. Default 0.5. Explicit PD has a sign-alternating mode once
    /// `kd * dt_s * diag(M^-1)` exceeds 1 (`kd` above about 0.67 at 5 ms for the Go2 calves,
    /// whose `diag(M^-1)` is about 300) and diverges once `(kd dt_s + kp dt_s^2 / 2) diag(M^-1)`
    /// reaches 2 (see `fidelity::StepResponse`).
    pub kd: f32,
    /// DC motor torque at zero speed, N m. Default 23.5. The torque available in the
    /// direction of motion falls linearly to zero at `velocity_limit_rad_s`.
    pub torque_saturation_nm: f32,
    /// DC motor no-load speed, rad/s. Default 30.
    pub velocity_limit_rad_s: f32,
    /// Coulomb friction coefficient of every robot and terrain collider (so also of their
    /// contacts). Default 1.0.
    pub friction: f32,
    /// Rapier substeps per physics step (`IntegrationParameters::num_solver_iterations`); cost
    /// grows linearly with it. Default 1.
    pub solver_iterations: usize,
    /// Rapier PGS iterations per substep. Default 1.
    pub pgs_iterations: usize,
    /// Rapier stabilisation (position correction) iterations per substep. Default 0.
    pub stabilization_iterations: usize,
    /// Rapier CCD substeps; 0 turns continuous collision detection off. Default 0 (CCD costs up
    /// to +45 % on meshes and the robot is never fast enough to tunnel through a step).
    pub ccd_substeps: usize,
    /// Enforce the URDF joint position limits as solver constraints. Default true.
    pub joint_limits: bool,
    /// Magnitude of gravity along -z, m/s^2. Default 9.81.
    pub gravity_m_s2: f32,
    /// How the PD law is discretised in time. Default [`PdMode::Explicit`].
    pub pd_mode: PdMode,
}

/// Time discretisation of the joint PD law (see [`crate::Actuator`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PdMode {
    /// The torque is computed from the joint state at the start of each physics step, clipped
    /// by the torque-speed curve, and held over the step as an external torque (Isaac Lab's
    /// explicit actuator). Damped only while `kd * dt_s * diag(M^-1)` stays below 1.
    #[default]
    Explicit,
    /// The PD law is a Rapier multibody joint motor (force-based, so `kp` and `kd` keep their
    /// N m/rad and N m s/rad meaning) solved in the velocity solve against the end-of-step
    /// velocity: `tau = kp (q* - q - dt qd') - kd qd'` with `qd'` the new velocity, so it stays
    /// damped at any step. The torque-speed clipping uses the limits at the start-of-step speed.
    /// Needs `kp > 0`.
    Implicit,
    /// Backward Euler on the PD law through the whole multibody mass matrix: Rapier's implicit
    /// joint spring (stiffness `kp`, rest at the target) and joint damping `kd`, integrated with
    /// the free velocities, so the contacts are solved against the stiffened joints. Neither
    /// can be bounded, so a joint whose explicit PD torque at the start of the step is outside
    /// the torque-speed limits gets that limit as an external torque for the step instead.
    /// Needs `kp > 0`.
    ImplicitSpring,
    /// As [`PdMode::ImplicitSpring`], but the spring pulls from the middle of the step's
    /// motion, `q + dt qd' / 2`, not its end (Rapier's damping set to `kd - kp dt / 2`, which
    /// with the spring's own `kp dt` gives `kd + kp dt / 2` on `qd'`): backward Euler's spring
    /// damps by an extra `kp dt / 2` against the continuous law, the explicit law by `kp dt / 2`
    /// too little; the midpoint spring has no such first-order error and stays unconditionally
    /// stable. Needs `kp > 0`.
    ImplicitMidpoint,
}

impl Default for SimCfg {
    fn default() -> Self {
        SimCfg {
            dt_s: 0.005,
            decimation: 4,
            kp: 25.0,
            kd: 0.5,
            torque_saturation_nm: 23.5,
            velocity_limit_rad_s: 30.0,
            friction: 1.0,
            solver_iterations: 1,
            pgs_iterations: 1,
            stabilization_iterations: 0,
            ccd_substeps: 0,
            joint_limits: true,
            gravity_m_s2: 9.81,
            pd_mode: PdMode::Explicit,
        }
    }
}

impl SimCfg {
    /// Duration of one control step, seconds (`dt_s * decimation`).
    pub fn control_dt_s(&self) -> f32 {
        self.dt_s * self.decimation as f32
    }

    /// Checks that every value is usable; the error names the first bad field.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |field: &str, why: &str| Err(SimError::Config(format!("{field} {why}")));
        let positive = |v: f32| v.is_finite() && v > 0.0;
        let non_negative = |v: f32| v.is_finite() && v >= 0.0;
        if !positive(self.dt_s) {
            return bad("dt_s", "must be a positive number of seconds");
        }
        // Upper bounds too: a count the config can set runs that many times per step.
        if !(1..=100).contains(&self.decimation) {
            return bad("decimation", "must be in 1..=100");
        }
        if !non_negative(self.kp) {
            return bad("kp", "must be >= 0");
        }
        if !non_negative(self.kd) {
            return bad("kd", "must be >= 0");
        }
        if !positive(self.torque_saturation_nm) {
            return bad("torque_saturation_nm", "must be > 0");
        }
        if !positive(self.velocity_limit_rad_s) {
            return bad("velocity_limit_rad_s", "must be > 0");
        }
        if !non_negative(self.friction) {
            return bad("friction", "must be >= 0");
        }
        if !(1..=64).contains(&self.solver_iterations) {
            return bad("solver_iterations", "must be in 1..=64");
        }
        if !(1..=64).contains(&self.pgs_iterations) {
            return bad("pgs_iterations", "must be in 1..=64");
        }
        if self.stabilization_iterations > 64 {
            return bad("stabilization_iterations", "must be in 0..=64");
        }
        if self.ccd_substeps > 64 {
            return bad("ccd_substeps", "must be in 0..=64");
        }
        if !non_negative(self.gravity_m_s2) {
            return bad("gravity_m_s2", "must be >= 0");
        }
        if self.pd_mode != PdMode::Explicit && self.kp <= 0.0 {
            return bad("kp", "must be > 0 with an implicit pd_mode");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_isaac_lab_go2_values() {
        let c = SimCfg::default();
        assert_eq!((c.dt_s, c.decimation, c.kp, c.kd), (0.005, 4, 25.0, 0.5));
        assert_eq!(
            (c.torque_saturation_nm, c.velocity_limit_rad_s),
            (23.5, 30.0)
        );
        assert!((c.control_dt_s() - 0.02).abs() < 1e-9);
        c.validate().unwrap();
    }

    #[test]
    fn partial_toml_keeps_defaults_and_unknown_keys_fail() {
        let c: SimCfg = toml::from_str("kp = 30.0\ndecimation = 2").unwrap();
        assert_eq!((c.kp, c.decimation, c.kd), (30.0, 2, 0.5));
        let err = toml::from_str::<SimCfg>("kp = 30.0\nstiffness = 1.0").unwrap_err();
        assert!(err.to_string().contains("stiffness"), "{err}");
        let c: SimCfg = toml::from_str("pd_mode = \"implicit\"").unwrap();
        assert_eq!(
            (c.pd_mode, SimCfg::default().pd_mode),
            (PdMode::Implicit, PdMode::Explicit)
        );
    }

    #[test]
    fn validate_names_the_bad_field() {
        let c = SimCfg {
            dt_s: 0.0,
            ..SimCfg::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("dt_s"));
        let c = SimCfg {
            kd: f32::NAN,
            ..SimCfg::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("kd"));
        let c = SimCfg {
            kp: 0.0,
            pd_mode: PdMode::Implicit,
            ..SimCfg::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("kp"));
    }
}
