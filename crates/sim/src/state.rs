//! What a world reports after each step, and what a reset takes.

use rapier3d::math::{Rotation, Vector};
use serde::{Deserialize, Serialize};

use crate::model::{LinkGroup, NUM_JOINTS, RobotModel};

/// Outcome of [`World::step`](crate::World::step).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StepStatus {
    /// The state is finite.
    Ok,
    /// A target, torque or the physics state became NaN or infinite. The world stops stepping
    /// (later steps return this again, doing nothing) until it is reset.
    NonFinite,
}

/// Contacts of the robot's parts with the terrain over the last control step. A part is in
/// contact if the solver pushed on it (positive normal impulse) in any physics step of the
/// control step; forces are normal forces averaged over the control step's physics steps.
/// Per-leg arrays are FL, FR, RL, RR. Robot parts never collide with each other.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Contacts {
    /// Foot spheres.
    pub feet: [bool; 4],
    /// Calves (the shank colliders, not the foot).
    pub calves: [bool; 4],
    /// Thighs.
    pub thighs: [bool; 4],
    /// Hips.
    pub hips: [bool; 4],
    /// Trunk.
    pub base: bool,
    /// Head.
    pub head: bool,
    /// Whether any robot part touched a [`Surface::Wall`](stairdog_terrain::Surface::Wall) piece.
    pub wall: bool,
    /// Normal force on each foot, N.
    pub foot_force_n: [f32; 4],
    /// The same forces as world-frame vectors, the terrain pushing on the foot, N (a foot
    /// standing on a tread feels one pointing up; one pressed against a riser face, a
    /// horizontal one).
    pub foot_force_w_n: [[f32; 3]; 4],
    /// Sum of the normal force magnitudes on all parts of each group (index with
    /// [`LinkGroup::index`]; feet summed over the four legs), N.
    pub group_force_n: [f32; LinkGroup::COUNT],
}

impl Contacts {
    /// Whether any part of `group` touched the terrain.
    pub fn any(&self, group: LinkGroup) -> bool {
        match group {
            LinkGroup::Base => self.base,
            LinkGroup::Head => self.head,
            LinkGroup::Hip => self.hips.iter().any(|c| *c),
            LinkGroup::Thigh => self.thighs.iter().any(|c| *c),
            LinkGroup::Calf => self.calves.iter().any(|c| *c),
            LinkGroup::Foot => self.feet.iter().any(|c| *c),
        }
    }

    /// The flag of one part (`leg` is ignored for the base and head).
    pub(crate) fn flag_mut(&mut self, group: LinkGroup, leg: usize) -> &mut bool {
        match group {
            LinkGroup::Base => &mut self.base,
            LinkGroup::Head => &mut self.head,
            LinkGroup::Hip => &mut self.hips[leg],
            LinkGroup::Thigh => &mut self.thighs[leg],
            LinkGroup::Calf => &mut self.calves[leg],
            LinkGroup::Foot => &mut self.feet[leg],
        }
    }
}

/// The robot's state, refreshed after every step and reset. "Base" is the URDF `base` link
/// frame (not its centre of mass); world frame is z up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RobotState {
    /// Base position, world, metres.
    pub base_pos: [f32; 3],
    /// Base orientation, unit quaternion `[x, y, z, w]`.
    pub base_quat: [f32; 4],
    /// Velocity of the base frame origin, world frame, m/s.
    pub lin_vel_w: [f32; 3],
    /// Base angular velocity, world frame, rad/s.
    pub ang_vel_w: [f32; 3],
    /// Velocity of the base frame origin, base frame, m/s.
    pub lin_vel_b: [f32; 3],
    /// Base angular velocity, base frame, rad/s.
    pub ang_vel_b: [f32; 3],
    /// Unit gravity direction in the base frame (`[0, 0, -1]` when level).
    pub gravity_b: [f32; 3],
    /// Joint positions, rad, FL, FR, RL, RR x (hip, thigh, calf).
    pub q: [f32; NUM_JOINTS],
    /// Joint velocities, rad/s.
    pub qd: [f32; NUM_JOINTS],
    /// Torque applied in the last physics step, N m.
    pub tau: [f32; NUM_JOINTS],
    /// Joint acceleration over the control step, `(qd_end - qd_start) / control_dt`, rad/s^2.
    pub qdd: [f32; NUM_JOINTS],
    /// Foot sphere centres, world, metres.
    pub foot_pos: [[f32; 3]; 4],
    /// Contacts with the terrain over the control step.
    pub contact: Contacts,
    /// Mechanical power of the 12 motors, `sum(tau * qd)`, mean over the control step's physics
    /// steps, W. Each physics step counts its torque times the velocity it produced, i.e. the
    /// work `tau * dq` done over the step divided by `dt`.
    pub power_w: f32,
    /// `sum(|tau * qd|)`, mean over the control step, W.
    pub abs_power_w: f32,
    /// `sum(tau^2)`, mean over the control step, N^2 m^2.
    pub tau_sq: f32,
    /// Whether the world stopped on a non-finite value; the other fields then hold the last
    /// finite state.
    pub non_finite: bool,
}

/// Where [`World::reset`](crate::World::reset) puts the robot. The state is set exactly:
/// reading it back gives these numbers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResetState {
    /// Base position, world, metres.
    pub base_pos: [f32; 3],
    /// Base orientation, unit quaternion `[x, y, z, w]`.
    pub base_quat: [f32; 4],
    /// Velocity of the base frame origin, world, m/s.
    pub lin_vel_w: [f32; 3],
    /// Base angular velocity, world, rad/s.
    pub ang_vel_w: [f32; 3],
    /// Joint positions, rad.
    pub q: [f32; NUM_JOINTS],
    /// Joint velocities, rad/s.
    pub qd: [f32; NUM_JOINTS],
}

impl RobotState {
    /// Fill `lin_vel_b`, `ang_vel_b` and `gravity_b` from `base_quat`, `lin_vel_w` and
    /// `ang_vel_w`, with the arithmetic the world uses for its own state (so a state built by
    /// another simulator reads as the world's would).
    pub fn derive_base_frame(&mut self) {
        let to_body = Rotation::from_array(self.base_quat).conjugate();
        self.lin_vel_b = (to_body * Vector::from(self.lin_vel_w)).into();
        self.ang_vel_b = (to_body * Vector::from(self.ang_vel_w)).into();
        self.gravity_b = (to_body * -Vector::Z).into();
    }

    /// Whether every number of the state is finite (the reset part as [`ResetState::is_finite`]).
    pub fn is_finite(&self) -> bool {
        let all = |v: &[f32]| v.iter().all(|x| x.is_finite());
        ResetState::from(self).is_finite()
            && all(&self.lin_vel_b)
            && all(&self.ang_vel_b)
            && all(&self.gravity_b)
            && all(&self.tau)
            && all(&self.qdd)
            && self.foot_pos.iter().all(|p| all(p))
            && [self.power_w, self.abs_power_w, self.tau_sq]
                .iter()
                .all(|x| x.is_finite())
    }
}

impl ResetState {
    /// The robot at rest in its default pose, base level at `base_pos`.
    pub fn standing(model: &RobotModel, base_pos: [f32; 3]) -> ResetState {
        ResetState {
            base_pos,
            base_quat: [0.0, 0.0, 0.0, 1.0],
            lin_vel_w: [0.0; 3],
            ang_vel_w: [0.0; 3],
            q: model.default_pose(),
            qd: [0.0; NUM_JOINTS],
        }
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        let all = |v: &[f32]| v.iter().all(|x| x.is_finite());
        all(&self.base_pos)
            && all(&self.base_quat)
            && all(&self.lin_vel_w)
            && all(&self.ang_vel_w)
            && all(&self.q)
            && all(&self.qd)
    }
}

impl From<&RobotState> for ResetState {
    fn from(s: &RobotState) -> ResetState {
        ResetState {
            base_pos: s.base_pos,
            base_quat: s.base_quat,
            lin_vel_w: s.lin_vel_w,
            ang_vel_w: s.ang_vel_w,
            q: s.q,
            qd: s.qd,
        }
    }
}
