//! Observation settings: sampling geometry, scales, clipping and noise.

use serde::{Deserialize, Serialize};

/// Observation configuration. Noise magnitudes follow Isaac Lab's locomotion configs
/// (uniform noise, half-widths below); scales default to 1 as there.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObsCfg {
    /// Add uniform noise (training). Evaluation always turns it off. Default true.
    pub noise: bool,
    /// Noise half-width of the body linear velocity, m/s. Default 0.1.
    pub noise_lin_vel: f32,
    /// Noise half-width of the body angular velocity, rad/s. Default 0.2.
    pub noise_ang_vel: f32,
    /// Noise half-width of the projected gravity (unit vector). Default 0.05.
    pub noise_gravity: f32,
    /// Noise half-width of the joint positions, rad. Default 0.01.
    pub noise_joint_pos: f32,
    /// Noise half-width of the joint velocities, rad/s. Default 1.5.
    pub noise_joint_vel: f32,
    /// Noise half-width of every height sample, m. Default 0.1.
    pub noise_height: f32,
    /// Scale of the body linear velocity. Default 1.
    pub scale_lin_vel: f32,
    /// Scale of the body angular velocity. Default 1.
    pub scale_ang_vel: f32,
    /// Scale of the joint velocities. Default 1.
    pub scale_joint_vel: f32,
    /// Height grid spacing, m. Default 0.2 (paper).
    pub grid_resolution_m: f32,
    /// Radius of the ring of 8 samples around each foot, m. Default 0.08.
    pub foot_ring_radius_m: f32,
    /// Offset subtracted from (base height - terrain height) in the grid, m; centres the
    /// standing robot near 0. Default 0.3 (the Go2's nominal base height).
    pub grid_height_offset_m: f32,
    /// Height samples (grid and feet) are clipped to +-this, m. Default 1.0.
    pub height_clip_m: f32,
    /// The goal position (robot yaw frame) is clipped to +-this per axis, m. Default 10.
    pub goal_clip_m: f32,
    /// Observe a waypoint on the stair centerline this far ahead of the robot, m, instead of the
    /// goal, for as long as the goal's own place on the centerline is farther than that (ours:
    /// the paper observes the goal; a goal half a spiral turn away points through the column).
    /// The waypoint's heading is the centerline's direction of travel there. Rewards and
    /// success still use the goal. 0 observes the goal throughout. Default 0.
    pub goal_lookahead_m: f32,
}

impl Default for ObsCfg {
    fn default() -> Self {
        ObsCfg {
            noise: true,
            noise_lin_vel: 0.1,
            noise_ang_vel: 0.2,
            noise_gravity: 0.05,
            noise_joint_pos: 0.01,
            noise_joint_vel: 1.5,
            noise_height: 0.1,
            scale_lin_vel: 1.0,
            scale_ang_vel: 1.0,
            scale_joint_vel: 1.0,
            grid_resolution_m: 0.2,
            foot_ring_radius_m: 0.08,
            grid_height_offset_m: 0.3,
            height_clip_m: 1.0,
            goal_clip_m: 10.0,
            goal_lookahead_m: 0.0,
        }
    }
}
