//! Rewards: one table of (name, term) pairs driven by the weights of [`RewardCfg`].

pub mod cfg;
pub mod ctx;
pub mod terms;

pub use cfg::RewardCfg;
pub use ctx::RewardCtx;

use crate::error::ConfigError;
use terms::*;

/// A reward term: an unsigned kernel of the context.
pub type TermFn = fn(&RewardCtx, &RewardCfg) -> f32;

/// Every term the environment knows, by name.
pub const TERMS: &[(&str, TermFn)] = &[
    ("goal_distance_coarse_tanh", goal_distance_coarse_tanh),
    ("goal_distance_fine_tanh", goal_distance_fine_tanh),
    ("goal_distance_precise_tanh", goal_distance_precise_tanh),
    ("heading_error_abs", heading_error_abs),
    ("centerline_distance_tanh", centerline_distance_tanh),
    ("path_progress_tanh", path_progress_tanh),
    ("goal_approach_velocity", goal_approach_velocity),
    ("path_approach_velocity", path_approach_velocity),
    ("base_lin_vel_z_l2", base_lin_vel_z_l2),
    ("base_ang_vel_xy_l2", base_ang_vel_xy_l2),
    ("base_speed_excess_l2", base_speed_excess_l2),
    ("joint_power_abs", joint_power_abs),
    ("joint_torque_l2", joint_torque_l2),
    ("action_rate_l2", action_rate_l2),
    ("joint_pos_limit_relu", joint_pos_limit_relu),
    ("joint_vel_limit_relu", joint_vel_limit_relu),
    ("joint_vel_l2", joint_vel_l2),
    ("joint_acc_l2", joint_acc_l2),
    ("collision_hard_count", collision_hard_count),
    ("collision_calf_count", collision_calf_count),
    ("feet_stumble_count", feet_stumble_count),
    ("flying_all_feet", flying_all_feet),
    ("feet_air_count", feet_air_count),
    ("gait_diagonal_mismatch_count", gait_diagonal_mismatch_count),
    ("gait_trot_support", gait_trot_support),
    ("stall_count", stall_count),
    ("action_rate_at_goal_l2", action_rate_at_goal_l2),
    ("termination", termination),
];

/// The lower bound a finite reward setting must respect.
#[derive(Clone, Copy)]
enum Bound {
    AtLeastZero,
    AboveZero,
}

/// `Ok` if `value` (the setting `reward.<name>`) is finite and within `bound`, else an error
/// naming the setting.
fn finite_bound(name: &str, value: f32, bound: Bound) -> Result<(), ConfigError> {
    let (ok, rule) = match bound {
        Bound::AtLeastZero => (value >= 0.0, ">= 0"),
        Bound::AboveZero => (value > 0.0, "> 0"),
    };
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(ConfigError::Invalid(format!(
            "reward.{name} = {value} must be finite and {rule}"
        )))
    }
}

/// The active (non-zero weight) terms of a config, resolved once at start-up.
#[derive(Clone, Debug)]
pub struct RewardTable {
    names: Vec<&'static str>,
    fns: Vec<TermFn>,
    weights: Vec<f32>,
    /// Per active term: added after the clip (`RewardCfg::unclipped_terms`).
    unclipped: Vec<bool>,
    cfg: RewardCfg,
}

impl RewardTable {
    /// Resolve the weight table; an unknown term name is an error naming it.
    pub fn new(cfg: &RewardCfg) -> Result<Self, ConfigError> {
        // f32::clamp panics on a negative or NaN bound: refuse it here, once.
        finite_bound("approach_max_mps", cfg.approach_max_mps, Bound::AtLeastZero)?;
        finite_bound(
            "stumble_force_ratio",
            cfg.stumble_force_ratio,
            Bound::AboveZero,
        )?;
        finite_bound(
            "speed_soft_limit_mps",
            cfg.speed_soft_limit_mps,
            Bound::AtLeastZero,
        )?;
        finite_bound("stall_speed_mps", cfg.stall_speed_mps, Bound::AtLeastZero)?;
        let cap = cfg.joint_vel_excess_cap_rad_s;
        if cap.is_nan() || cap <= 0.0 {
            return Err(ConfigError::Invalid(format!(
                "reward.joint_vel_excess_cap_rad_s = {} must be > 0 (inf: no cap)",
                cfg.joint_vel_excess_cap_rad_s
            )));
        }
        let known = || TERMS.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ");
        for name in &cfg.unclipped_terms {
            if !TERMS.iter().any(|(n, _)| n == name) {
                return Err(ConfigError::Invalid(format!(
                    "reward.unclipped_terms names unknown term {name:?} (known: {})",
                    known()
                )));
            }
        }
        let mut t = RewardTable {
            names: vec![],
            fns: vec![],
            weights: vec![],
            unclipped: vec![],
            cfg: cfg.clone(),
        };
        for (name, &w) in &cfg.weights {
            let Some(&(n, f)) = TERMS.iter().find(|(n, _)| n == name) else {
                return Err(ConfigError::UnknownRewardTerm {
                    name: name.clone(),
                    known: known(),
                });
            };
            if !w.is_finite() {
                return Err(ConfigError::Invalid(format!(
                    "reward weight {name} = {w} is not finite"
                )));
            }
            if w != 0.0 {
                t.unclipped.push(cfg.unclipped_terms.iter().any(|u| u == n));
                t.names.push(n);
                t.fns.push(f);
                t.weights.push(w);
            }
        }
        Ok(t)
    }

    /// Names of the active terms, in table order.
    pub fn names(&self) -> &[&'static str] {
        &self.names
    }

    /// Number of active terms.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// True when no term is active.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Total reward of one control step of `dt_s` seconds; writes each term's weighted
    /// contribution into `per_term` (same order as [`Self::names`]). With
    /// [`RewardCfg::clip_negative_total`] the sum of all terms but the
    /// [`RewardCfg::unclipped_terms`] is clipped at zero before those are added; `per_term`
    /// stays unclipped.
    pub fn compute(&self, ctx: &RewardCtx, dt_s: f32, per_term: &mut [f32]) -> f32 {
        let (mut clipped, mut always) = (0.0, 0.0);
        for (i, (f, w)) in self.fns.iter().zip(self.weights.iter()).enumerate() {
            let r = w * f(ctx, &self.cfg) * dt_s;
            per_term[i] = r;
            if self.unclipped[i] {
                always += r;
            } else {
                clipped += r;
            }
        }
        if !self.cfg.clip_negative_total {
            return clipped + always;
        }
        f32::max(clipped, 0.0) + always
    }
}

#[cfg(test)]
mod tests;
