//! Writing one observation vector from the robot state, the terrain and the goal.

use super::cfg::ObsCfg;
use super::layout::{FOOT_RING_POINTS, GRID_SIDE};
use crate::geom::{wrap_angle, yaw_of};
use rand::Rng;
use stairdog_sim::RobotState;
use stairdog_terrain::{Pose2, Terrain};

/// Number of values written by [`write_obs`].
pub const OBS_DIM: usize = 80 + GRID_SIDE * GRID_SIDE;

/// What the observation needs besides the robot state.
pub struct ObsInput<'a> {
    /// The robot.
    pub state: &'a RobotState,
    /// The terrain under it.
    pub terrain: &'a Terrain,
    /// The commanded goal pose.
    pub goal: Pose2,
    /// The action just applied (a_{t-1} for the next decision).
    pub last_action: &'a [f32; 12],
    /// The default joint pose, rad.
    pub default_q: &'a [f32; 12],
}

/// Fill `out` (length [`OBS_DIM`], layout of [`super::ObsLayout`]). `noise` adds uniform noise
/// with the half-widths of `cfg` when given.
pub fn write_obs(
    out: &mut [f32],
    inp: &ObsInput,
    cfg: &ObsCfg,
    mut noise: Option<&mut dyn rand::RngCore>,
) {
    debug_assert_eq!(out.len(), OBS_DIM);
    let s = inp.state;
    let mut k = 0;
    let mut put = |v: f32, half: f32, rng: &mut Option<&mut dyn rand::RngCore>| {
        let n = match rng {
            Some(r) if half > 0.0 => r.random_range(-half..=half),
            _ => 0.0,
        };
        out[k] = v + n;
        k += 1;
    };
    for v in s.lin_vel_b {
        put(v * cfg.scale_lin_vel, cfg.noise_lin_vel, &mut noise);
    }
    for v in s.ang_vel_b {
        put(v * cfg.scale_ang_vel, cfg.noise_ang_vel, &mut noise);
    }
    for v in s.gravity_b {
        put(v, cfg.noise_gravity, &mut noise);
    }
    for j in 0..12 {
        put(s.q[j] - inp.default_q[j], cfg.noise_joint_pos, &mut noise);
    }
    for j in 0..12 {
        put(
            s.qd[j] * cfg.scale_joint_vel,
            cfg.noise_joint_vel,
            &mut noise,
        );
    }
    for &a in inp.last_action {
        put(a, 0.0, &mut noise);
    }
    let [bx, by, bz] = s.base_pos;
    let yaw = yaw_of(s.base_quat);
    let (sn, cs) = yaw.sin_cos();
    let (dx, dy) = (inp.goal.x - bx, inp.goal.y - by);
    let gc = cfg.goal_clip_m;
    put((cs * dx + sn * dy).clamp(-gc, gc), 0.0, &mut noise);
    put((-sn * dx + cs * dy).clamp(-gc, gc), 0.0, &mut noise);
    put(wrap_angle(inp.goal.yaw - yaw), 0.0, &mut noise);
    let clip = cfg.height_clip_m;
    for f in &s.foot_pos {
        for i in 0..FOOT_RING_POINTS {
            let a = yaw + i as f32 * (std::f32::consts::TAU / FOOT_RING_POINTS as f32);
            let (x, y) = (
                f[0] + cfg.foot_ring_radius_m * a.cos(),
                f[1] + cfg.foot_ring_radius_m * a.sin(),
            );
            put(
                (f[2] - inp.terrain.height_at(x, y)).clamp(-clip, clip),
                cfg.noise_height,
                &mut noise,
            );
        }
    }
    let half = (GRID_SIDE / 2) as f32;
    let res = cfg.grid_resolution_m;
    for r in 0..GRID_SIDE {
        let lx = (r as f32 - half) * res;
        for c in 0..GRID_SIDE {
            let ly = (c as f32 - half) * res;
            let (x, y) = (bx + cs * lx - sn * ly, by + sn * lx + cs * ly);
            let h = bz - inp.terrain.height_at(x, y) - cfg.grid_height_offset_m;
            put(h.clamp(-clip, clip), cfg.noise_height, &mut noise);
        }
    }
    debug_assert_eq!(k, OBS_DIM);
}
