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
    ("heading_error_abs", heading_error_abs),
    ("centerline_distance_tanh", centerline_distance_tanh),
    ("path_progress_tanh", path_progress_tanh),
    ("goal_approach_velocity", goal_approach_velocity),
    ("path_approach_velocity", path_approach_velocity),
    ("joint_power_abs", joint_power_abs),
    ("joint_torque_l2", joint_torque_l2),
    ("action_rate_l2", action_rate_l2),
    ("joint_pos_limit_relu", joint_pos_limit_relu),
    ("joint_vel_limit_relu", joint_vel_limit_relu),
    ("joint_vel_l2", joint_vel_l2),
    ("joint_acc_l2", joint_acc_l2),
    ("collision_hard_count", collision_hard_count),
    ("collision_calf_count", collision_calf_count),
    ("flying_all_feet", flying_all_feet),
    ("feet_air_count", feet_air_count),
    ("action_rate_at_goal_l2", action_rate_at_goal_l2),
    ("termination", termination),
];

/// The active (non-zero weight) terms of a config, resolved once at start-up.
#[derive(Clone, Debug)]
pub struct RewardTable {
    names: Vec<&'static str>,
    fns: Vec<TermFn>,
    weights: Vec<f32>,
    /// Index of the `termination` term among the active ones, if active.
    termination: Option<usize>,
    cfg: RewardCfg,
}

impl RewardTable {
    /// Resolve the weight table; an unknown term name is an error naming it.
    pub fn new(cfg: &RewardCfg) -> Result<Self, ConfigError> {
        // f32::clamp panics on a negative or NaN bound: refuse it here, once.
        if !(cfg.approach_max_mps.is_finite() && cfg.approach_max_mps >= 0.0) {
            return Err(ConfigError::Invalid(format!(
                "reward.approach_max_mps = {} must be finite and >= 0",
                cfg.approach_max_mps
            )));
        }
        let mut t = RewardTable {
            names: vec![],
            fns: vec![],
            weights: vec![],
            termination: None,
            cfg: cfg.clone(),
        };
        for (name, &w) in &cfg.weights {
            let Some(&(n, f)) = TERMS.iter().find(|(n, _)| n == name) else {
                let known: Vec<&str> = TERMS.iter().map(|(n, _)| *n).collect();
                return Err(ConfigError::UnknownRewardTerm {
                    name: name.clone(),
                    known: known.join(", "),
                });
            };
            if !w.is_finite() {
                return Err(ConfigError::Invalid(format!(
                    "reward weight {name} = {w} is not finite"
                )));
            }
            if w != 0.0 {
                if n == "termination" {
                    t.termination = Some(t.names.len());
                }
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
    /// [`RewardCfg::clip_negative_total`] the sum of all terms but `termination` is clipped at
    /// zero before the termination penalty is added; `per_term` stays unclipped.
    pub fn compute(&self, ctx: &RewardCtx, dt_s: f32, per_term: &mut [f32]) -> f32 {
        let mut total = 0.0;
        for (i, (f, w)) in self.fns.iter().zip(self.weights.iter()).enumerate() {
            let r = w * f(ctx, &self.cfg) * dt_s;
            per_term[i] = r;
            total += r;
        }
        if !self.cfg.clip_negative_total {
            return total;
        }
        let fall = self.termination.map_or(0.0, |i| per_term[i]);
        f32::max(total - fall, 0.0) + fall
    }
}

#[cfg(test)]
mod tests;
