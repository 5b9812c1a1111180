//! One world: a Go2, a terrain, the PD actuators and the control-step loop.

use std::sync::Arc;

use rapier3d::math::Vector;
use stairdog_terrain::Pose;

use crate::actuator::{Actuator, Drive, Spring};
use crate::cfg::{PdMode, SimCfg};
use crate::contacts::ContactAccumulator;
use crate::error::SimError;
use crate::frames::from_rapier;
use crate::model::{NUM_BODIES, NUM_JOINTS, RobotModel};
use crate::physics::Physics;
use crate::state::{Contacts, ResetState, RobotState, StepStatus};
use crate::terrain_shapes::TerrainShapes;
use crate::variation::PhysicsVariation;

/// Base height of a new world, metres: the default pose's feet hang about 7 cm above z = 0.
const INITIAL_BASE_HEIGHT_M: f32 = 0.4;

/// One robot on one terrain. A new world holds the robot at rest in its default pose, base
/// 0.4 m above the origin, and no terrain: call [`World::set_terrain`] and [`World::reset`].
pub struct World {
    model: Arc<RobotModel>,
    /// The settings the world was made with.
    base_cfg: SimCfg,
    /// `base_cfg` with the variation applied: what the physics runs on.
    cfg: SimCfg,
    variation: PhysicsVariation,
    actuator: Actuator,
    terrain: Option<Arc<TerrainShapes>>,
    physics: Physics,
    /// The targets the PD law tracks in the current physics step.
    targets: [f32; NUM_JOINTS],
    /// The targets of the last `set_joint_targets` call, and of the one before it.
    pending: [f32; NUM_JOINTS],
    previous: [f32; NUM_JOINTS],
    /// Physics steps of each control step that still track `previous` (action latency).
    delay_steps: u32,
    feedforward: [f32; NUM_JOINTS],
    state: RobotState,
    scratch: StepScratch,
}

/// Per-control-step working values, kept so the step loop allocates nothing.
#[derive(Default)]
struct StepScratch {
    q: [f32; NUM_JOINTS],
    qd: [f32; NUM_JOINTS],
    qd_start: [f32; NUM_JOINTS],
    tau: [f32; NUM_JOINTS],
    /// Implicit PD: the joint speeds at the start of the physics step, its motor drives and
    /// their external torque offsets.
    qd_step_start: [f32; NUM_JOINTS],
    drives: [Drive; NUM_JOINTS],
    offset: [f32; NUM_JOINTS],
    /// Mass-matrix implicit PD: each joint's spring for the step.
    springs: [Spring; NUM_JOINTS],
    body_torque: [Vector; NUM_BODIES],
    power_w: f32,
    abs_power_w: f32,
    tau_sq: f32,
    contacts: ContactAccumulator,
}

impl World {
    /// A world with `model` and the settings of `cfg`.
    ///
    /// # Panics
    /// If `cfg` fails [`SimCfg::validate`]: check configs when loading them.
    pub fn new(model: Arc<RobotModel>, cfg: &SimCfg) -> World {
        if let Err(e) = cfg.validate() {
            panic!("World::new: {e}");
        }
        let physics = Physics::new(&model, cfg, None, (0.0, [0.0; 3]));
        let mut world = World {
            actuator: Actuator::new(cfg, model.effort_limits()),
            base_cfg: cfg.clone(),
            cfg: cfg.clone(),
            variation: PhysicsVariation::default(),
            terrain: None,
            physics,
            targets: model.default_pose(),
            pending: model.default_pose(),
            previous: model.default_pose(),
            delay_steps: 0,
            feedforward: [0.0; NUM_JOINTS],
            state: RobotState::default(),
            scratch: StepScratch::default(),
            model,
        };
        let start = ResetState::standing(&world.model, [0.0, 0.0, INITIAL_BASE_HEIGHT_M]);
        world.reset(&start);
        world
    }

    /// Replaces all static colliders with `terrain`'s (shared, not copied). The robot keeps its
    /// pose, velocities and targets (a world stopped on a non-finite value is put back in its
    /// initial pose instead); contact history starts afresh. Allocates: call it at episode reset.
    pub fn set_terrain(&mut self, terrain: &Arc<TerrainShapes>) {
        self.terrain = Some(terrain.clone());
        let keep = if self.state.non_finite {
            ResetState::standing(&self.model, [0.0, 0.0, INITIAL_BASE_HEIGHT_M])
        } else {
            ResetState::from(&self.state)
        };
        self.rebuild(&keep);
    }

    /// Puts the robot exactly in state `s`: reading the state back gives these numbers
    /// (a quaternion more than 1e-6 from unit length is normalised first). The joint targets
    /// become `s.q`, feed-forward torques zero, and the non-finite flag is cleared. The Rapier
    /// world is rebuilt, so no contact or solver history survives: a reset world evolves
    /// exactly like a new one reset to the same state. A non-finite `s` leaves the world
    /// flagged non-finite instead.
    pub fn reset(&mut self, s: &ResetState) {
        if !s.is_finite() {
            self.state.non_finite = true;
            return;
        }
        let mut s = *s;
        let norm_sq: f32 = s.base_quat.iter().map(|v| v * v).sum();
        if (norm_sq.sqrt() - 1.0).abs() > 1e-6 {
            let n = norm_sq.sqrt();
            s.base_quat = s.base_quat.map(|v| v / n);
        }
        self.targets = s.q;
        self.pending = s.q;
        self.previous = s.q;
        self.feedforward = [0.0; NUM_JOINTS];
        self.rebuild(&s);
    }

    /// Sets the PD position targets, rad, in [`JOINT_NAMES`](crate::JOINT_NAMES) order, for
    /// the next control step (after the action delay, see [`World::set_action_delay`]). A
    /// non-finite target stops the world at the next step.
    pub fn set_joint_targets(&mut self, q: &[f32; NUM_JOINTS]) {
        self.previous = self.pending;
        self.pending = *q;
    }

    /// Action latency: the first `steps` physics steps of every control step keep tracking the
    /// targets set before the last ones (`steps` = decimation delays a whole control step).
    /// Applies from the next step; 0 (the default) is no delay.
    pub fn set_action_delay(&mut self, steps: u32) -> Result<(), SimError> {
        if steps > self.cfg.decimation {
            return Err(SimError::Config(format!(
                "action delay of {steps} physics steps exceeds decimation {}",
                self.cfg.decimation
            )));
        }
        self.delay_steps = steps;
        Ok(())
    }

    /// Physical parameters that differ from the config and model (domain randomization),
    /// from the next [`World::reset`] or [`World::set_terrain`] on.
    pub fn set_variation(&mut self, v: PhysicsVariation) -> Result<(), SimError> {
        v.validate(Some(self.model.links()[0].mass_kg as f32))?;
        self.variation = v;
        Ok(())
    }

    /// Action latency, physics steps (see [`World::set_action_delay`]).
    pub fn action_delay(&self) -> u32 {
        self.delay_steps
    }

    /// The variation in force (since the last reset).
    pub fn variation(&self) -> &PhysicsVariation {
        &self.variation
    }

    /// Adds `dv` (m/s, world frame) to the base's linear velocity now: a push.
    pub fn push_base(&mut self, dv: [f32; 3]) {
        self.physics.add_base_velocity(dv);
    }

    /// Friction coefficient of every collider of the world (robot and terrain), for tests.
    #[cfg(test)]
    pub(crate) fn collider_frictions(&self) -> Vec<f32> {
        self.physics.frictions()
    }

    /// Total mass of the robot as simulated, kg (the model's plus any added base mass).
    pub fn total_mass_kg(&self) -> f32 {
        self.physics.total_mass_kg()
    }

    /// Sets torques (N m) added to the PD torque before the motor limits; zero after a reset.
    pub fn set_feedforward_torques(&mut self, tau: &[f32; NUM_JOINTS]) {
        self.feedforward = *tau;
    }

    /// The PD position targets, rad.
    pub fn joint_targets(&self) -> &[f32; NUM_JOINTS] {
        &self.pending
    }

    /// One control step: `decimation` physics steps, each evaluating the PD law on the current
    /// joint state and applying the clipped torques (with [`PdMode::Implicit`], setting the
    /// joint motors that solve it against the end-of-step velocity). Allocates nothing of its
    /// own.
    pub fn step(&mut self) -> StepStatus {
        if !self.begin_control_step() {
            return StepStatus::NonFinite;
        }
        for i in 0..self.cfg.decimation {
            self.targets = if i < self.delay_steps {
                self.previous
            } else {
                self.pending
            };
            self.apply_torques();
            self.physics.world.step();
            if !self.end_physics_step() {
                return StepStatus::NonFinite;
            }
        }
        self.end_control_step();
        StepStatus::Ok
    }

    /// The state after the last step or reset.
    pub fn state(&self) -> &RobotState {
        &self.state
    }

    /// World pose of every simulated body, in `RobotModel::links()` order (base first).
    pub fn body_poses(&self) -> [Pose; NUM_BODIES] {
        let mut out = [Pose::IDENTITY; NUM_BODIES];
        for (b, (_, pose)) in out.iter_mut().zip(self.link_poses()) {
            *b = pose;
        }
        out
    }

    /// World pose of every merged body, named after its URDF link, base first.
    pub fn link_poses(&self) -> impl Iterator<Item = (&str, Pose)> {
        self.model
            .links()
            .iter()
            .enumerate()
            .map(|(b, l)| (l.name.as_str(), from_rapier(&self.physics.body_pose(b))))
    }

    /// `diag(M^-1)` of the 12 joints at the current configuration, 1/(kg m^2): the joint
    /// acceleration per N m of torque on that joint alone, base free. For choosing gains:
    /// explicit PD chatters once `kd * dt_s * diag(M^-1)` exceeds 1 (see [`SimCfg::kd`]).
    pub fn joint_inverse_inertia(&mut self) -> [f32; NUM_JOINTS] {
        self.physics.joint_inverse_inertia()
    }

    /// The robot model.
    pub fn model(&self) -> &Arc<RobotModel> {
        &self.model
    }

    /// The settings this world runs on: its config with the variation applied.
    pub fn cfg(&self) -> &SimCfg {
        &self.cfg
    }

    /// The actuator model (PD law and torque limits).
    pub fn actuator(&self) -> &Actuator {
        &self.actuator
    }

    /// The terrain, if one was set.
    pub fn terrain(&self) -> Option<&Arc<TerrainShapes>> {
        self.terrain.as_ref()
    }

    /// A fresh Rapier world in state `s` (finite), with the state fields refreshed.
    fn rebuild(&mut self, s: &ResetState) {
        let v = self.variation;
        self.cfg = v.apply(&self.base_cfg);
        let effort = self.model.effort_limits().map(|e| e * v.motor_strength);
        self.actuator = Actuator::new(&self.cfg, &effort);
        let mass = (v.base_added_mass_kg, v.base_com_offset_m);
        self.physics = Physics::new(&self.model, &self.cfg, self.terrain.as_deref(), mass);
        self.physics.set_state(s);
        self.state = RobotState {
            q: s.q,
            qd: s.qd,
            contact: Contacts::default(),
            ..RobotState::default()
        };
        self.refresh_kinematics();
    }

    /// Starts a control step; false (and nothing done) if the world is stopped or an input is
    /// not finite.
    fn begin_control_step(&mut self) -> bool {
        if self.state.non_finite {
            return false;
        }
        if !self
            .pending
            .iter()
            .chain(&self.previous)
            .chain(&self.feedforward)
            .all(|v| v.is_finite())
        {
            self.state.non_finite = true;
            return false;
        }
        let s = &mut self.scratch;
        self.physics.read_joints(&mut s.q, &mut s.qd);
        s.qd_start = s.qd;
        s.power_w = 0.0;
        s.abs_power_w = 0.0;
        s.tau_sq = 0.0;
        s.contacts.clear();
        true
    }

    /// PD torques from the current joint state (or the implicit PD motors), applied for the next
    /// physics step, and the joint limits that apply to it.
    fn apply_torques(&mut self) {
        match self.cfg.pd_mode {
            PdMode::Explicit => self.compute_torques(),
            PdMode::Implicit => self.compute_drives(),
            PdMode::ImplicitSpring | PdMode::ImplicitMidpoint => self.compute_springs(),
        }
        self.physics.update_limit_constraints(&self.scratch.q);
        self.physics.set_body_torques(&self.scratch.body_torque);
    }

    fn compute_torques(&mut self) {
        let s = &mut self.scratch;
        for j in 0..NUM_JOINTS {
            s.tau[j] =
                self.actuator
                    .torque(j, self.targets[j], s.q[j], s.qd[j], self.feedforward[j]);
        }
        self.physics.body_torques(&s.tau, &mut s.body_torque);
    }

    /// The implicit PD motors for the next physics step and their external torque offsets.
    fn compute_drives(&mut self) {
        let s = &mut self.scratch;
        for j in 0..NUM_JOINTS {
            s.drives[j] = self
                .actuator
                .drive(j, self.targets[j], s.qd[j], self.feedforward[j]);
            s.offset[j] = s.drives[j].offset_nm;
        }
        s.qd_step_start = s.qd;
        self.physics.body_torques(&s.offset, &mut s.body_torque);
        self.physics.set_drives(&s.drives);
    }

    /// The implicit springs for the next physics step and the held torques of the joints whose
    /// spring is off.
    fn compute_springs(&mut self) {
        let back_s = self.spring_back_s();
        let s = &mut self.scratch;
        for j in 0..NUM_JOINTS {
            s.springs[j] =
                self.actuator
                    .spring(j, self.targets[j], s.q[j], s.qd[j], self.feedforward[j]);
            s.offset[j] = s.springs[j].torque_nm;
        }
        self.physics.body_torques(&s.offset, &mut s.body_torque);
        let (kp, kd) = (self.actuator.kp(), self.actuator.kd());
        let kd = kd - kp * back_s;
        self.physics.set_springs(&s.springs, kp, kd);
    }

    /// How far back along the step's motion the implicit spring pulls from, seconds: 0 for
    /// backward Euler (the end of the step), dt / 2 for the midpoint spring.
    fn spring_back_s(&self) -> f32 {
        match self.cfg.pd_mode {
            PdMode::ImplicitMidpoint => 0.5 * self.cfg.dt_s,
            _ => 0.0,
        }
    }

    /// Reads the joint state a physics step produced and accumulates power and contacts;
    /// false (world stopped) if the state is no longer finite.
    fn end_physics_step(&mut self) -> bool {
        if !self.physics.is_finite() {
            self.state.non_finite = true;
            return false;
        }
        let back_s = self.spring_back_s();
        let s = &mut self.scratch;
        self.physics.read_joints(&mut s.q, &mut s.qd);
        match self.cfg.pd_mode {
            PdMode::Explicit => {}
            PdMode::Implicit => {
                for j in 0..NUM_JOINTS {
                    s.tau[j] = self.actuator.implicit_torque(
                        j,
                        self.targets[j],
                        s.q[j],
                        s.qd[j],
                        self.feedforward[j],
                        s.qd_step_start[j],
                    );
                }
            }
            PdMode::ImplicitSpring | PdMode::ImplicitMidpoint => {
                for j in 0..NUM_JOINTS {
                    s.tau[j] = self.actuator.spring_torque(
                        &s.springs[j],
                        self.targets[j],
                        s.q[j],
                        s.qd[j],
                        self.feedforward[j],
                        back_s,
                    );
                }
            }
        }
        for j in 0..NUM_JOINTS {
            let p = s.tau[j] * s.qd[j];
            s.power_w += p;
            s.abs_power_w += p.abs();
            s.tau_sq += s.tau[j] * s.tau[j];
        }
        let w = &self.physics.world;
        s.contacts
            .add_step(&w.narrow_phase, &w.colliders, self.cfg.dt_s);
        true
    }

    fn end_control_step(&mut self) {
        let s = &self.scratch;
        let n = self.cfg.decimation as f32;
        let control_dt = self.cfg.control_dt_s();
        self.state.q = s.q;
        self.state.qd = s.qd;
        self.state.tau = s.tau;
        self.state.qdd = std::array::from_fn(|j| (s.qd[j] - s.qd_start[j]) / control_dt);
        self.state.power_w = s.power_w / n;
        self.state.abs_power_w = s.abs_power_w / n;
        self.state.tau_sq = s.tau_sq / n;
        self.state.contact = s.contacts.mean();
        self.refresh_kinematics();
    }

    /// Base pose and velocities, gravity direction and feet from the physics state.
    fn refresh_kinematics(&mut self) {
        let base = self.physics.base_pose();
        let (lin, ang) = self.physics.base_velocity();
        let st = &mut self.state;
        st.base_pos = base.translation.into();
        st.base_quat = base.rotation.to_array();
        st.lin_vel_w = lin.into();
        st.ang_vel_w = ang.into();
        st.derive_base_frame();
        for (leg, foot) in self.model.feet().iter().enumerate() {
            st.foot_pos[leg] = self
                .physics
                .body_pose(foot.body)
                .transform_point(Vector::from(foot.centre_m))
                .into();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::alloc_count;
    use crate::fixtures;

    fn standing_world() -> World {
        let model = RobotModel::go2().unwrap();
        let mut w = World::new(model.clone(), &SimCfg::default());
        w.set_terrain(&TerrainShapes::new(&fixtures::flat_ground()).unwrap());
        w.reset(&ResetState::standing(&model, [0.0, 0.0, 0.34]));
        w
    }

    /// The step loop allocates nothing of its own. Rapier does, and is left out of the count:
    /// `PhysicsWorld::step` (multibody LU factorisations, solver workspaces) and its change list
    /// of the bodies whose torques are set.
    #[test]
    fn step_loop_allocates_nothing_outside_rapier() {
        let mut w = standing_world();
        let mut twin = standing_world();
        for _ in 0..10 {
            w.step();
            twin.step();
        }
        let (mut ours, mut rapier) = (0, 0);
        for _ in 0..10 {
            ours += alloc_count::count(|| assert!(w.begin_control_step()));
            for _ in 0..w.cfg.decimation {
                ours += alloc_count::count(|| w.compute_torques());
                ours += alloc_count::count(|| w.physics.update_limit_constraints(&w.scratch.q));
                rapier += alloc_count::count(|| w.physics.set_body_torques(&w.scratch.body_torque));
                rapier += alloc_count::count(|| w.physics.world.step());
                ours += alloc_count::count(|| assert!(w.end_physics_step()));
            }
            ours += alloc_count::count(|| w.end_control_step());
            assert_eq!(twin.step(), StepStatus::Ok);
        }
        assert_eq!(ours, 0);
        eprintln!(
            "Rapier allocations per physics step: {}",
            rapier as f32 / 40.0
        );
        // The manual loop above is exactly `step`.
        assert_eq!(w.state(), twin.state());
    }

    #[test]
    fn terrain_shapes_are_shared_not_copied() {
        let shapes = TerrainShapes::new(&fixtures::TestStairs::default().pieces()).unwrap();
        let model = RobotModel::go2().unwrap();
        let worlds: Vec<World> = (0..3)
            .map(|_| {
                let mut w = World::new(model.clone(), &SimCfg::default());
                w.set_terrain(&shapes);
                w
            })
            .collect();
        // One reference held by `shapes`, one by each world's collider.
        for piece in shapes.shapes() {
            assert_eq!(Arc::strong_count(&piece.shape.0), 1 + worlds.len());
        }
    }

    #[test]
    fn nan_target_stops_the_world_until_reset() {
        let mut w = standing_world();
        let mut q = w.model().default_pose();
        q[4] = f32::NAN;
        w.set_joint_targets(&q);
        assert_eq!(w.step(), StepStatus::NonFinite);
        assert!(w.state().non_finite);
        w.set_joint_targets(&w.model().default_pose());
        assert_eq!(w.step(), StepStatus::NonFinite, "stays stopped until reset");
        let model = w.model().clone();
        w.reset(&ResetState::standing(&model, [0.0, 0.0, 0.34]));
        assert!(!w.state().non_finite);
        assert_eq!(w.step(), StepStatus::Ok);
    }
}
