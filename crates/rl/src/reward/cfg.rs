//! Reward configuration: kernel widths and the weight table.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Reward settings. Weights are per second: each term contributes `weight * value * step_dt`
/// per control step (Isaac Lab's convention, so weights keep their meaning if the control rate
/// changes). The paper leaves its weights to an appendix we do not have: the defaults below are
/// our choice, documented in `configs/` and `docs/training.md`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardCfg {
    /// sigma of the coarse navigation reward, m. Default 5.0 (paper).
    pub sigma_nav_coarse_m: f32,
    /// sigma of the fine navigation reward, m. Default 1.0 (paper).
    pub sigma_nav_fine_m: f32,
    /// sigma of the precise navigation reward `goal_distance_precise_tanh` (ours), m: its pull is
    /// strongest within ~sigma of the goal, where the fine term's is weakest relative to the
    /// penalties. Default 0.25 (the goal tolerance, `task.goal_pos_tolerance_m`).
    pub sigma_nav_precise_m: f32,
    /// Distance over which the heading penalty fades in near the goal, m. Default 1.0.
    pub sigma_heading_m: f32,
    /// sigma of the centering reward (and the path reward's centering factor), m. Default 0.5.
    pub sigma_center_m: f32,
    /// sigma of the path reward, m. Default 2.0.
    pub sigma_path_m: f32,
    /// Soft joint-position limits as a fraction of the URDF range, centred. Default 0.95.
    pub soft_joint_pos_limit: f32,
    /// Soft joint-velocity limits as a fraction of the URDF limit. Default 0.9.
    pub soft_joint_vel_limit: f32,
    /// The approach speeds of `goal_approach_velocity` and `path_approach_velocity` are clipped
    /// to [-approach_max_mps, approach_max_mps], m/s, so the terms pay for walking to the goal,
    /// not sprinting. Must be finite and >= 0. Default 1.0.
    pub approach_max_mps: f32,
    /// Clip the sum of all terms but `termination` at zero each control step, then add the
    /// termination penalty (legged_gym's `only_positive_rewards`). Early in training the
    /// regularisation penalties outweigh the navigation reward, so without the clip an episode
    /// cut short by a fall is worth more than one lived through and PPO learns to fall.
    /// Per-term logs keep the unclipped contributions. Default true (the shipped stage-1
    /// config's value; every default here is `configs/stage1_pyramid.toml`'s).
    pub clip_negative_total: bool,
    /// Terms added after the clip of `clip_negative_total`, so that they always count: a fall,
    /// and (ours) whatever else must never be hidden by the clip, e.g. hard collisions and joint
    /// limits. Each name must be a known term. Ignored without the clip. Default `["termination"]`.
    pub unclipped_terms: Vec<String>,
    /// Per-joint cap on the excess speed that `joint_vel_limit_relu` charges, rad/s (legged_gym
    /// caps it at 1 rad/s so one wild joint cannot dominate the return). Must be > 0; `inf`
    /// (the default) is no cap.
    pub joint_vel_excess_cap_rad_s: f32,
    /// `feet_stumble_count` counts a foot whose horizontal normal force exceeds this many times
    /// its vertical one (legged_gym's rule: 5, i.e. a contact normal more than ~79 degrees from
    /// vertical). Must be finite and > 0. Default 5.0.
    pub stumble_force_ratio: f32,
    /// Base speed above which `base_speed_excess_l2` (ours) charges, m/s: the horizontal speed in
    /// the base frame, so a walk to a goal a few metres away is free and a run at the stairs is
    /// not. Must be finite and >= 0. Default 1.0.
    pub speed_soft_limit_mps: f32,
    /// Path progress below which `stall_count` (ours) counts a step as stalled, m/s: the
    /// remaining path length differenced per second (`path_approach_velocity`'s speed, unclipped).
    /// Must be finite and >= 0. Default 0.1.
    pub stall_speed_mps: f32,
    /// Term name -> weight (per second). Zero weights are skipped; an unknown name is an error.
    /// Default: the stage-1 table of [`RewardCfg::stage1_weights`].
    pub weights: BTreeMap<String, f32>,
}

impl RewardCfg {
    /// Stage-1 weights (pyramid stairs): coarse + fine navigation, heading, the goal-approach
    /// shaping term, regularisation (`configs/stage1_pyramid.toml`'s table).
    pub fn stage1_weights() -> BTreeMap<String, f32> {
        [
            ("goal_distance_coarse_tanh", 1.0),
            ("goal_distance_fine_tanh", 2.0),
            ("heading_error_abs", -1.0),
            ("goal_approach_velocity", 1.0),
            ("joint_power_abs", -2.0e-3),
            ("joint_torque_l2", -1.0e-4),
            ("action_rate_l2", -0.01),
            ("joint_pos_limit_relu", -10.0),
            ("joint_vel_limit_relu", -1.0),
            ("joint_vel_l2", -1.0e-4),
            ("joint_acc_l2", -2.5e-7),
            ("collision_hard_count", -8.0),
            ("collision_calf_count", -0.2),
            ("flying_all_feet", -1.0),
            ("feet_air_count", 0.05),
            ("action_rate_at_goal_l2", -0.1),
            ("termination", -50.0),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect()
    }
}

impl Default for RewardCfg {
    fn default() -> Self {
        RewardCfg {
            sigma_nav_coarse_m: 5.0,
            sigma_nav_fine_m: 1.0,
            sigma_nav_precise_m: 0.25,
            sigma_heading_m: 1.0,
            sigma_center_m: 0.5,
            sigma_path_m: 2.0,
            soft_joint_pos_limit: 0.95,
            soft_joint_vel_limit: 0.9,
            approach_max_mps: 1.0,
            clip_negative_total: true,
            unclipped_terms: vec!["termination".to_string()],
            joint_vel_excess_cap_rad_s: f32::INFINITY,
            stumble_force_ratio: 5.0,
            speed_soft_limit_mps: 1.0,
            stall_speed_mps: 0.1,
            weights: Self::stage1_weights(),
        }
    }
}
