//! Reward terms: small pure functions of a [`RewardCtx`].
//!
//! Every term but the two approach velocities returns an unsigned kernel; the sign and scale live
//! in the weight table (`RewardCfg::weights`). Each function's doc line says what it measures.

use super::cfg::RewardCfg;
use super::ctx::RewardCtx;
use crate::gait::{DIAGONALS, Support, two_foot_support};

/// Shared kernel: 1 - tanh(d / sigma), 1 at d = 0, falling to 0 far away.
#[inline]
pub fn tanh_kernel(d: f32, sigma: f32) -> f32 {
    1.0 - (d / sigma).tanh()
}

/// Coarse navigation: 1 - tanh(d_goal / sigma_nav_coarse) (paper: sigma = 5 m).
pub fn goal_distance_coarse_tanh(c: &RewardCtx, p: &RewardCfg) -> f32 {
    tanh_kernel(c.d_goal_m, p.sigma_nav_coarse_m)
}

/// Fine navigation: 1 - tanh(d_goal / sigma_nav_fine) (paper: sigma = 1 m).
pub fn goal_distance_fine_tanh(c: &RewardCtx, p: &RewardCfg) -> f32 {
    tanh_kernel(c.d_goal_m, p.sigma_nav_fine_m)
}

/// Precise navigation (ours): 1 - tanh(d_goal / sigma_nav_precise), the fine term's shape at the
/// goal tolerance's scale, so that the last few tenths of a metre pay as much as the first metre.
pub fn goal_distance_precise_tanh(c: &RewardCtx, p: &RewardCfg) -> f32 {
    tanh_kernel(c.d_goal_m, p.sigma_nav_precise_m)
}

/// Heading tracking: |yaw error| to the goal yaw, faded in near the goal by
/// 1 - tanh(d_goal / sigma_heading) so it does not fight turning along the path.
pub fn heading_error_abs(c: &RewardCtx, p: &RewardCfg) -> f32 {
    c.yaw_error_rad.abs() * tanh_kernel(c.d_goal_m, p.sigma_heading_m)
}

/// Centering: 1 - tanh(d_center / sigma_center).
pub fn centerline_distance_tanh(c: &RewardCtx, p: &RewardCfg) -> f32 {
    tanh_kernel(c.d_center_m, p.sigma_center_m)
}

/// Path: (1 - tanh(d_path / sigma_path)) x (1 - tanh(d_center / sigma_center)).
pub fn path_progress_tanh(c: &RewardCtx, p: &RewardCfg) -> f32 {
    tanh_kernel(c.d_path_m, p.sigma_path_m) * tanh_kernel(c.d_center_m, p.sigma_center_m)
}

/// Goal approach: potential-based shaping (Ng et al. 1999) of the navigation reward: the distance
/// to the goal, differenced per second, clipped to +-approach_max, m/s (signed: retreating costs).
pub fn goal_approach_velocity(c: &RewardCtx, p: &RewardCfg) -> f32 {
    c.goal_approach_mps
        .clamp(-p.approach_max_mps, p.approach_max_mps)
}

/// Path approach: d_path differenced per second, clipped to +-approach_max, m/s, gated by
/// 1 - tanh(d_center / sigma_center) like the path reward, so progress pays near the centerline.
pub fn path_approach_velocity(c: &RewardCtx, p: &RewardCfg) -> f32 {
    c.path_approach_mps
        .clamp(-p.approach_max_mps, p.approach_max_mps)
        * tanh_kernel(c.d_center_m, p.sigma_center_m)
}

/// Base vertical bounce (ours, legged_gym's `lin_vel_z`): squared base-frame z velocity, m^2/s^2.
pub fn base_lin_vel_z_l2(c: &RewardCtx, _: &RewardCfg) -> f32 {
    c.base_lin_vel_b[2] * c.base_lin_vel_b[2]
}

/// Base roll and pitch rates (ours, legged_gym's `ang_vel_xy`): squared base-frame x and y
/// angular velocity, rad^2/s^2.
pub fn base_ang_vel_xy_l2(c: &RewardCtx, _: &RewardCfg) -> f32 {
    c.base_ang_vel_b[0] * c.base_ang_vel_b[0] + c.base_ang_vel_b[1] * c.base_ang_vel_b[1]
}

/// Base speed excess (ours): (max(0, |v_xy| - speed_soft_limit))^2 of the base-frame horizontal
/// velocity, m^2/s^2. The navigation terms pay every step, so arriving sooner pays more; this caps
/// what running earns without charging a walk.
pub fn base_speed_excess_l2(c: &RewardCtx, p: &RewardCfg) -> f32 {
    let v = c.base_lin_vel_b[0].hypot(c.base_lin_vel_b[1]);
    let excess = (v - p.speed_soft_limit_mps).max(0.0);
    excess * excess
}

/// Mechanical power: sum |tau * qd| over the 12 joints, W (absolute, so braking earns nothing).
pub fn joint_power_abs(c: &RewardCtx, _: &RewardCfg) -> f32 {
    c.abs_power_w
}

/// Stationary power: sum tau^2, N^2 m^2.
pub fn joint_torque_l2(c: &RewardCtx, _: &RewardCfg) -> f32 {
    c.tau_sq
}

/// Action rate: ||a_t - a_{t-1}||^2.
pub fn action_rate_l2(c: &RewardCtx, _: &RewardCfg) -> f32 {
    sq_diff(&c.action, &c.last_action)
}

/// Joint position limits: sum ReLU(q - q_max) + ReLU(q_min - q) over the soft limits, rad.
pub fn joint_pos_limit_relu(c: &RewardCtx, _: &RewardCfg) -> f32 {
    c.q.iter()
        .zip(c.q_soft_limits.iter())
        .map(|(q, [lo, hi])| (q - hi).max(0.0) + (lo - q).max(0.0))
        .sum()
}

/// Joint velocity limits: sum min(ReLU(|qd| - qd_max), cap) over the soft limits, rad/s
/// (cap: `joint_vel_excess_cap_rad_s`).
pub fn joint_vel_limit_relu(c: &RewardCtx, p: &RewardCfg) -> f32 {
    c.qd.iter()
        .zip(c.qd_soft_limits.iter())
        .map(|(v, m)| (v.abs() - m).clamp(0.0, p.joint_vel_excess_cap_rad_s))
        .sum()
}

/// Joint velocity: ||qd||^2, rad^2/s^2.
pub fn joint_vel_l2(c: &RewardCtx, _: &RewardCfg) -> f32 {
    c.qd.iter().map(|v| v * v).sum()
}

/// Joint acceleration: ||qdd||^2, rad^2/s^4.
pub fn joint_acc_l2(c: &RewardCtx, _: &RewardCfg) -> f32 {
    c.qdd.iter().map(|v| v * v).sum()
}

/// Hard collisions: number of base, head, hip and thigh links touching the terrain.
pub fn collision_hard_count(c: &RewardCtx, _: &RewardCfg) -> f32 {
    c.hard_contacts as f32
}

/// Mild collisions: number of calves touching the terrain.
pub fn collision_calf_count(c: &RewardCtx, _: &RewardCfg) -> f32 {
    c.calf_contacts as f32
}

/// Stumbling (ours, legged_gym's `feet_stumble` rule, per foot): the number of feet whose
/// normal force from the terrain is more than `stumble_force_ratio` times more horizontal than
/// vertical, i.e. feet pushing against a riser face instead of standing on a tread.
pub fn feet_stumble_count(c: &RewardCtx, p: &RewardCfg) -> f32 {
    c.foot_force_w_n
        .iter()
        .filter(|f| f[0].hypot(f[1]) > p.stumble_force_ratio * f[2].abs())
        .count() as f32
}

/// Flying gait: 1 when all four feet are off the ground.
pub fn flying_all_feet(c: &RewardCtx, _: &RewardCfg) -> f32 {
    if c.feet_contact.iter().all(|&f| !f) {
        1.0
    } else {
        0.0
    }
}

/// Diagonal contact mismatch (ours): how many of the two diagonal pairs, (FL, RR) and (FR, RL),
/// have one foot down and the other up. A trot moves each diagonal pair together and scores 0
/// (but for touchdowns out of step); a pace or a bound, whose two-foot supports are lateral or
/// front / rear pairs, scores 2 in them; a one-foot-at-a-time walk 1; standing 0.
pub fn gait_diagonal_mismatch_count(c: &RewardCtx, _: &RewardCfg) -> f32 {
    let f = &c.feet_contact;
    DIAGONALS.iter().filter(|[a, b]| f[*a] != f[*b]).count() as f32
}

/// Trot support (ours): 1 when exactly the two feet of one diagonal pair, (FL, RR) or (FR, RL),
/// are down and the base is outside the goal region; 0 otherwise. It pays for the trot pattern
/// itself, where [`gait_diagonal_mismatch_count`] only charges for other patterns (and is
/// lowered by longer stance as well as by a trot); silent at the goal, so trotting in place
/// there earns nothing.
pub fn gait_trot_support(c: &RewardCtx, _: &RewardCfg) -> f32 {
    let diagonal = two_foot_support(&c.feet_contact) == Some(Support::Diagonal);
    (diagonal && !c.in_goal_region) as u32 as f32
}

/// Step reward: sum over feet of (1 - c_i), the number of feet in the air.
pub fn feet_air_count(c: &RewardCtx, _: &RewardCfg) -> f32 {
    c.feet_contact.iter().filter(|&&f| !f).count() as f32
}

/// Stall (ours): 1 on a step outside the goal region whose path progress (the remaining path
/// length differenced per second) is below `stall_speed_mps`; 0 otherwise. Standing still short of
/// the goal earns the per-step centering and navigation terms with no risk of a fall; this makes it
/// cost. Counted per step, so it charges standing and jittering in place alike, and not the
/// stillness the goal asks for.
pub fn stall_count(c: &RewardCtx, p: &RewardCfg) -> f32 {
    (!c.in_goal_region && c.path_approach_mps < p.stall_speed_mps) as u32 as f32
}

/// Stillness at the goal: ||a_t - a_{t-1}||^2 while inside the goal region.
pub fn action_rate_at_goal_l2(c: &RewardCtx, _: &RewardCfg) -> f32 {
    if c.in_goal_region {
        sq_diff(&c.action, &c.last_action)
    } else {
        0.0
    }
}

/// Termination: 1 on the step the episode ends in a fall.
pub fn termination(c: &RewardCtx, _: &RewardCfg) -> f32 {
    if c.terminated { 1.0 } else { 0.0 }
}

fn sq_diff(a: &[f32; 12], b: &[f32; 12]) -> f32 {
    a.iter().zip(b.iter()).map(|(x, y)| (x - y) * (x - y)).sum()
}
