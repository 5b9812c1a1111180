//! The inputs of the reward terms, gathered once per control step.

/// Everything a reward term may look at. Plain numbers, so terms are testable without a world.
#[derive(Clone, Debug, Default)]
pub struct RewardCtx {
    /// Horizontal distance from the base to the goal position, m.
    pub d_goal_m: f32,
    /// Goal yaw minus base yaw, wrapped to [-pi, pi], rad.
    pub yaw_error_rad: f32,
    /// Horizontal distance from the base to the stair centerline, m.
    pub d_center_m: f32,
    /// Distance along the centerline from the base's projection to the goal's, m (>= 0).
    pub d_path_m: f32,
    /// Rate at which `d_goal_m` shrank over this control step, (d_goal_prev - d_goal) / step_dt,
    /// m/s (positive when approaching the goal).
    pub goal_approach_mps: f32,
    /// Rate at which `d_path_m` shrank over this control step, (d_path_prev - d_path) / step_dt,
    /// m/s (positive when progressing along the centerline towards the goal).
    pub path_approach_mps: f32,
    /// The base is inside the goal region (position and yaw tolerance).
    pub in_goal_region: bool,
    /// This step's action.
    pub action: [f32; 12],
    /// The previous step's action.
    pub last_action: [f32; 12],
    /// Base linear velocity in the base frame, m/s.
    pub base_lin_vel_b: [f32; 3],
    /// Base angular velocity in the base frame, rad/s.
    pub base_ang_vel_b: [f32; 3],
    /// Joint positions, rad.
    pub q: [f32; 12],
    /// Joint velocities, rad/s.
    pub qd: [f32; 12],
    /// Joint accelerations over the control step, rad/s^2.
    pub qdd: [f32; 12],
    /// Soft joint position limits `[lower, upper]`, rad.
    pub q_soft_limits: [[f32; 2]; 12],
    /// Soft joint velocity limits, rad/s.
    pub qd_soft_limits: [f32; 12],
    /// Mean over the control step of sum |tau * qd|, W.
    pub abs_power_w: f32,
    /// Mean over the control step of sum tau^2, N^2 m^2.
    pub tau_sq: f32,
    /// Foot contact with the terrain, FL, FR, RL, RR.
    pub feet_contact: [bool; 4],
    /// Number of base, head, hip and thigh links touching the terrain.
    pub hard_contacts: u32,
    /// Number of calves touching the terrain.
    pub calf_contacts: u32,
    /// The terrain's normal force on each foot, world frame, N (zero for a foot in the air).
    pub foot_force_w_n: [[f32; 3]; 4],
    /// The episode ends in a fall at this step.
    pub terminated: bool,
}
