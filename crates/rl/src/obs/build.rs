//! Writing one observation vector from the robot state, the terrain and the goal.

use super::cfg::ObsCfg;
use super::layout::{FOOT_RING_POINTS, GRID_SIDE, SEGMENTS, segment_end, segment_index};
use crate::geom::{wrap_angle, yaw_of};
use rand::Rng;
use stairdog_sim::RobotState;
use stairdog_terrain::{Pose2, Terrain};

pub use super::layout::OBS_DIM;

// The sizes the builder writes, checked against the declared layout at compile time.
const _: () = {
    assert!(SEGMENTS[segment_index("joint_pos")].1 == 12);
    assert!(SEGMENTS[segment_index("foot_heights")].1 == 4 * FOOT_RING_POINTS);
    assert!(SEGMENTS[segment_index("height_grid")].1 == GRID_SIDE * GRID_SIDE);
};

/// Writes values in order and checks, at each segment's end, that it is where the layout
/// ([`SEGMENTS`]) puts that end.
struct Writer<'a, 'r> {
    out: &'a mut [f32],
    k: usize,
    noise: Option<&'r mut dyn rand::RngCore>,
}

impl Writer<'_, '_> {
    #[inline]
    fn put(&mut self, v: f32, half: f32) {
        let n = match &mut self.noise {
            Some(r) if half > 0.0 => r.random_range(-half..=half),
            _ => 0.0,
        };
        self.out[self.k] = v + n;
        self.k += 1;
    }

    /// The segment `name` is complete: `end` is where the layout puts its end (a constant).
    #[inline]
    fn end(&self, name: &str, end: usize) {
        assert_eq!(
            self.k, end,
            "observation segment {name} ends at {} but the layout says {end}",
            self.k
        );
    }
}

/// `w.end` with the segment's end evaluated at compile time (an unknown name fails to compile).
macro_rules! end_of {
    ($w:ident, $name:literal) => {
        $w.end($name, const { segment_end(segment_index($name)) })
    };
}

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
    noise: Option<&mut dyn rand::RngCore>,
) {
    assert_eq!(out.len(), OBS_DIM, "observation buffer length");
    let s = inp.state;
    let mut w = Writer { out, k: 0, noise };
    for v in s.lin_vel_b {
        w.put(v * cfg.scale_lin_vel, cfg.noise_lin_vel);
    }
    end_of!(w, "base_lin_vel");
    for v in s.ang_vel_b {
        w.put(v * cfg.scale_ang_vel, cfg.noise_ang_vel);
    }
    end_of!(w, "base_ang_vel");
    for v in s.gravity_b {
        w.put(v, cfg.noise_gravity);
    }
    end_of!(w, "projected_gravity");
    for j in 0..12 {
        w.put(s.q[j] - inp.default_q[j], cfg.noise_joint_pos);
    }
    end_of!(w, "joint_pos");
    for j in 0..12 {
        w.put(s.qd[j] * cfg.scale_joint_vel, cfg.noise_joint_vel);
    }
    end_of!(w, "joint_vel");
    for &a in inp.last_action {
        w.put(a, 0.0);
    }
    end_of!(w, "last_action");
    let [bx, by, bz] = s.base_pos;
    let yaw = yaw_of(s.base_quat);
    let (sn, cs) = yaw.sin_cos();
    let (dx, dy) = (inp.goal.x - bx, inp.goal.y - by);
    let gc = cfg.goal_clip_m;
    w.put((cs * dx + sn * dy).clamp(-gc, gc), 0.0);
    w.put((-sn * dx + cs * dy).clamp(-gc, gc), 0.0);
    w.put(wrap_angle(inp.goal.yaw - yaw), 0.0);
    end_of!(w, "goal");
    let clip = cfg.height_clip_m;
    for f in &s.foot_pos {
        for i in 0..FOOT_RING_POINTS {
            let a = yaw + i as f32 * (std::f32::consts::TAU / FOOT_RING_POINTS as f32);
            let (x, y) = (
                f[0] + cfg.foot_ring_radius_m * a.cos(),
                f[1] + cfg.foot_ring_radius_m * a.sin(),
            );
            w.put(
                (f[2] - inp.terrain.height_at(x, y)).clamp(-clip, clip),
                cfg.noise_height,
            );
        }
    }
    end_of!(w, "foot_heights");
    let half = (GRID_SIDE / 2) as f32;
    let res = cfg.grid_resolution_m;
    for r in 0..GRID_SIDE {
        let lx = (r as f32 - half) * res;
        for c in 0..GRID_SIDE {
            let ly = (c as f32 - half) * res;
            let (x, y) = (bx + cs * lx - sn * ly, by + sn * lx + cs * ly);
            let h = bz - inp.terrain.height_at(x, y) - cfg.grid_height_offset_m;
            w.put(h.clamp(-clip, clip), cfg.noise_height);
        }
    }
    end_of!(w, "height_grid");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obs::ObsLayout;
    use stairdog_terrain::{LevelSpec, TerrainCfg, TerrainKind, generate};

    #[test]
    fn each_segment_is_written_where_the_declared_layout_puts_it() {
        let terrain = generate(
            TerrainKind::Straight,
            LevelSpec::Test { level: 1 },
            &TerrainCfg::default(),
            3,
        )
        .unwrap();
        let mut s = RobotState {
            base_pos: [0.1, -0.2, 0.4],
            base_quat: [0.0, 0.0, 0.0, 1.0],
            ..RobotState::default()
        };
        s.lin_vel_b = [1.0, 2.0, 3.0];
        s.ang_vel_b = [4.0, 5.0, 6.0];
        s.gravity_b = [0.0, 0.0, -1.0];
        s.q = std::array::from_fn(|j| 0.5 + j as f32);
        s.qd = std::array::from_fn(|j| -(j as f32));
        let last: [f32; 12] = std::array::from_fn(|j| 0.01 * j as f32);
        let default_q = [0.5; 12];
        let cfg = ObsCfg {
            scale_lin_vel: 1.0,
            scale_ang_vel: 1.0,
            scale_joint_vel: 1.0,
            ..ObsCfg::default()
        };
        let inp = ObsInput {
            state: &s,
            terrain: &terrain,
            goal: Pose2 {
                x: 1.1,
                y: -0.2,
                yaw: 0.3,
            },
            last_action: &last,
            default_q: &default_q,
        };
        let layout = ObsLayout::default();
        let mut out = vec![f32::NAN; layout.dim()];
        write_obs(&mut out, &inp, &cfg, None);
        let seg = |name: &str| {
            let g = layout.get(name).unwrap();
            out[g.offset..g.offset + g.size].to_vec()
        };
        assert_eq!(seg("base_lin_vel"), [1.0, 2.0, 3.0]);
        assert_eq!(seg("base_ang_vel"), [4.0, 5.0, 6.0]);
        assert_eq!(seg("projected_gravity"), [0.0, 0.0, -1.0]);
        let want_q: Vec<f32> = (0..12).map(|j| j as f32).collect();
        assert_eq!(seg("joint_pos"), want_q);
        let want_qd: Vec<f32> = (0..12).map(|j| -(j as f32)).collect();
        assert_eq!(seg("joint_vel"), want_qd);
        assert_eq!(seg("last_action"), last.to_vec());
        let goal = seg("goal");
        assert!(
            (goal[0] - 1.0).abs() < 1e-6 && goal[1].abs() < 1e-6 && (goal[2] - 0.3).abs() < 1e-6
        );
        let grid = layout.get("height_grid").unwrap();
        let centre = grid.offset + (GRID_SIDE / 2) * GRID_SIDE + GRID_SIDE / 2;
        let h = 0.4 - terrain.height_at(0.1, -0.2) - cfg.grid_height_offset_m;
        assert!((out[centre] - h.clamp(-cfg.height_clip_m, cfg.height_clip_m)).abs() < 1e-6);
        assert!(out.iter().all(|v| v.is_finite()), "every value written");
        assert_eq!(layout.dim(), OBS_DIM);
    }
}
