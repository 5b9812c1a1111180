//! The Rapier side of one world: the robot as a reduced-coordinates multibody with a free
//! base, the terrain colliders, and raw reads and writes of the generalised coordinates.

use rapier3d::math::{Pose as RPose, Rotation, Vector};
use rapier3d::prelude::*;

use crate::actuator::{Drive, Spring};
use crate::cfg::{PdMode, SimCfg};
use crate::contacts::ColliderTag;
use crate::frames::{quat_from_matrix, to_rapier};
use crate::inertia::symmetric_eigen;
use crate::model::{Link, NUM_BODIES, NUM_JOINTS, Primitive, RobotModel};
use crate::state::ResetState;
use crate::terrain_shapes::TerrainShapes;

/// Number of generalised velocities: 6 for the free base, one per joint.
pub(crate) const NUM_DOFS: usize = 6 + NUM_JOINTS;

const ROBOT_GROUP: Group = Group::GROUP_1;
const TERRAIN_GROUP: Group = Group::GROUP_2;

/// A Rapier world holding one Go2 and, optionally, a terrain.
pub(crate) struct Physics {
    pub world: PhysicsWorld,
    bodies: [RigidBodyHandle; NUM_BODIES],
    multibody: MultibodyIndex,
    /// Multibody link id of each body.
    body_link: [usize; NUM_BODIES],
    /// Index of each joint in the generalised velocity vector.
    joint_dof: [usize; NUM_JOINTS],
    /// Joint axes in the child body frames.
    joint_axis: [Vector; NUM_JOINTS],
    /// Parent body of each joint.
    joint_parent: [usize; NUM_JOINTS],
    /// Joint position limits, rad, and whether they are enforced at all.
    limits: Option<[[f32; 2]; NUM_JOINTS]>,
    /// Whether each joint's limit constraint is currently in Rapier's joint data.
    limit_active: [bool; NUM_JOINTS],
}

impl Physics {
    /// A fresh world: the robot at zero joint angles with its base at the origin, at rest.
    /// `base_mass` changes the base link's mass (added kg) and centre of mass (offset, m).
    pub fn new(
        model: &RobotModel,
        cfg: &SimCfg,
        terrain: Option<&TerrainShapes>,
        base_mass: (f32, [f32; 3]),
    ) -> Physics {
        let mut world = PhysicsWorld {
            gravity: Vector::new(0.0, 0.0, -cfg.gravity_m_s2),
            ..Default::default()
        };
        let p = &mut world.integration_parameters;
        p.dt = cfg.dt_s;
        p.num_solver_iterations = cfg.solver_iterations;
        p.num_internal_pgs_iterations = cfg.pgs_iterations;
        p.num_internal_stabilization_iterations = cfg.stabilization_iterations;
        p.max_ccd_substeps = cfg.ccd_substeps;

        if let Some(t) = terrain {
            for piece in t.shapes() {
                let wall = piece.surface == stairdog_terrain::Surface::Wall;
                let collider = ColliderBuilder::new(piece.shape.clone())
                    .position(piece.pose)
                    .friction(cfg.friction)
                    .collision_groups(InteractionGroups::new(
                        TERRAIN_GROUP,
                        ROBOT_GROUP,
                        InteractionTestMode::And,
                    ))
                    .user_data(ColliderTag::Terrain { wall }.encode());
                world.insert_collider(collider, None);
            }
        }

        // Bodies at zero joint angles; the multibody recomputes these poses from its coordinates.
        let links = model.links();
        let mut poses = [RPose::IDENTITY; NUM_BODIES];
        let mut bodies = [RigidBodyHandle::invalid(); NUM_BODIES];
        for (b, link) in links.iter().enumerate() {
            if let Some(j) = link.joint {
                let joint = &model.joints()[j];
                poses[b] = poses[joint.parent_body] * to_rapier(&joint.origin);
            }
            let props = if b == 0 {
                varied_mass_properties(link, base_mass.0, base_mass.1)
            } else {
                mass_properties(link)
            };
            let body = RigidBodyBuilder::dynamic()
                .pose(poses[b])
                .additional_mass_properties(props)
                .can_sleep(false);
            bodies[b] = world.insert_body(body);
            for shape in &link.shapes {
                let (geometry, pose) = shared_shape(&shape.primitive, &to_rapier(&shape.pose));
                let leg = shape.leg.unwrap_or(0);
                let collider = ColliderBuilder::new(geometry)
                    .position(pose)
                    .density(0.0)
                    .friction(cfg.friction)
                    .collision_groups(InteractionGroups::new(
                        ROBOT_GROUP,
                        TERRAIN_GROUP,
                        InteractionTestMode::And,
                    ))
                    .user_data(
                        ColliderTag::Robot {
                            group: shape.group,
                            leg,
                        }
                        .encode(),
                    );
                world.insert_collider(collider, Some(bodies[b]));
            }
        }

        // Rapier folds the additional mass properties in at the first step; do it now so the
        // mass matrix is right before any step (for `joint_inverse_inertia`).
        for h in bodies {
            let body = &mut world.bodies[h];
            body.recompute_mass_properties_from_colliders(&world.colliders);
        }

        // Revolute joints about their frames' x axis, aligned with the URDF axis.
        let mut joint_axis = [Vector::X; NUM_JOINTS];
        let mut joint_parent = [0; NUM_JOINTS];
        for (j, joint) in model.joints().iter().enumerate() {
            let axis = Vector::from(joint.axis);
            let align = RPose::from_rotation(Rotation::from_rotation_arc(Vector::X, axis));
            // No limits yet: `update_limit_constraints` adds them while they matter.
            let mut builder = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(to_rapier(&joint.origin) * align)
                .local_frame2(align)
                .contacts_enabled(false);
            if cfg.pd_mode == PdMode::Implicit {
                // Force-based: the gains are N m/rad and N m s/rad (acceleration-based would
                // scale them by the joint's effective mass). Target and torque bound are set
                // before every step (`set_drives`); until then the motor applies nothing.
                builder = builder
                    .motor_model(JointAxis::AngX, MotorModel::ForceBased)
                    .motor_position(JointAxis::AngX, 0.0, cfg.kp, cfg.kd)
                    .motor_max_force(JointAxis::AngX, 0.0);
            }
            world
                .multibody_joints
                .insert(
                    bodies[joint.parent_body],
                    bodies[joint.child_body],
                    builder.build(),
                    true,
                )
                .expect("a Go2 leg joint always extends the tree");
            joint_axis[j] = axis;
            joint_parent[j] = joint.parent_body;
        }

        let root = *world
            .multibody_joints
            .rigid_body_link(bodies[0])
            .expect("the base is in the multibody");
        let body_link = bodies.map(|h| {
            world
                .multibody_joints
                .rigid_body_link(h)
                .expect("every body is a link")
                .id
        });
        let mb = world
            .multibody_joints
            .get_multibody_mut(root.multibody)
            .expect("the multibody exists");
        // The first forward kinematics gives the dynamic root its 6 free DoFs, which shifts the
        // joints' assembly ids: read them only after it.
        mb.forward_kinematics(&world.bodies, true);
        let joint_dof =
            std::array::from_fn(|j| mb.link(body_link[j + 1]).expect("joint link").assembly_id());
        assert_eq!(mb.ndofs(), NUM_DOFS, "a free base and 12 revolute joints");
        // Rapier damps every multibody DoF (the free base too) by default: the model has none.
        mb.damping_mut().fill(0.0);
        mb.set_self_contacts_enabled(false);
        mb.update_rigid_bodies(&mut world.bodies, true);

        let limits = cfg
            .joint_limits
            .then(|| std::array::from_fn(|j| model.joints()[j].limits_rad));
        Physics {
            world,
            bodies,
            multibody: root.multibody,
            body_link,
            joint_dof,
            joint_axis,
            joint_parent,
            limits,
            limit_active: [false; NUM_JOINTS],
        }
    }

    /// Sets the state of a fresh world (one whose coordinates are all zero), exactly.
    pub fn set_state(&mut self, s: &ResetState) {
        let mut displacement = [0.0; NUM_DOFS];
        for j in 0..NUM_JOINTS {
            displacement[self.joint_dof[j]] = s.q[j];
        }
        let [x, y, z, w] = s.base_quat;
        let base = RPose::from_parts(Vector::from(s.base_pos), Rotation::from_xyzw(x, y, z, w));
        self.world.bodies[self.bodies[0]].set_position(base, false);
        let mb = self
            .world
            .multibody_joints
            .get_multibody_mut(self.multibody)
            .expect("the multibody exists");
        // 0 + q is q exactly; the free root's pose is then taken from the base body as given.
        mb.apply_displacements(&displacement);
        mb.forward_kinematics(&self.world.bodies, true);
        let mut v = mb.generalized_velocity_mut();
        for i in 0..3 {
            v[i] = s.lin_vel_w[i];
            v[3 + i] = s.ang_vel_w[i];
        }
        for j in 0..NUM_JOINTS {
            v[self.joint_dof[j]] = s.qd[j];
        }
        mb.update_rigid_bodies(&mut self.world.bodies, true);
    }

    pub fn multibody(&self) -> &Multibody {
        self.world
            .multibody_joints
            .get_multibody(self.multibody)
            .expect("the multibody exists")
    }

    /// The robot's multibody, mutable, with the link index of every body (borrowed apart).
    fn multibody_mut(&mut self) -> (&mut Multibody, &[usize]) {
        let mb = self
            .world
            .multibody_joints
            .get_multibody_mut(self.multibody)
            .expect("the multibody exists");
        (mb, &self.body_link)
    }

    /// Joint positions (rad) and velocities (rad/s).
    pub fn read_joints(&self, q: &mut [f32; NUM_JOINTS], qd: &mut [f32; NUM_JOINTS]) {
        let mb = self.multibody();
        let v = mb.generalized_velocity();
        for j in 0..NUM_JOINTS {
            q[j] = mb
                .link(self.body_link[j + 1])
                .expect("joint link")
                .joint
                .coords()[3];
            qd[j] = v[self.joint_dof[j]];
        }
    }

    /// The body torques (world frame) equivalent to joint torques `tau`: equal and opposite
    /// torques on each joint's child and parent along its axis are exactly a generalised force
    /// `tau[j]` on joint `j` (pure torques do no work on the other coordinates).
    pub fn body_torques(&self, tau: &[f32; NUM_JOINTS], torque: &mut [Vector; NUM_BODIES]) {
        let mb = self.multibody();
        torque.fill(Vector::ZERO);
        for j in 0..NUM_JOINTS {
            let child = mb
                .link(self.body_link[j + 1])
                .expect("joint link")
                .local_to_world();
            let t = child.rotation * self.joint_axis[j] * tau[j];
            torque[j + 1] += t;
            torque[self.joint_parent[j]] -= t;
        }
    }

    /// Sets the torque every body receives in the next physics steps, N m, world frame.
    /// (Rapier records each touched body in a change list it drops every step, so this makes
    /// Rapier allocate that list again: three small allocations per physics step.)
    pub fn set_body_torques(&mut self, torque: &[Vector; NUM_BODIES]) {
        for (b, t) in torque.iter().enumerate() {
            let body = &mut self.world.bodies[self.bodies[b]];
            body.reset_torques(false);
            body.add_torque(*t, false);
        }
    }

    /// Sets each joint motor's target and torque bound for the next physics step (worlds with
    /// [`PdMode::Implicit`] only: others have no motors, and this changes nothing there).
    pub fn set_drives(&mut self, drives: &[Drive; NUM_JOINTS]) {
        let (mb, links) = self.multibody_mut();
        for (j, d) in drives.iter().enumerate() {
            let joint = &mut mb.link_mut(links[j + 1]).expect("joint link").joint;
            let motor = &mut joint.data.motors[JointAxis::AngX as usize];
            motor.target_pos = d.target_rad;
            motor.max_force = d.half_range_nm;
        }
    }

    /// Sets each joint's implicit spring (stiffness `kp`, rest angle) and damping `kd` for the next
    /// physics step, or neither where `springs` says off ([`PdMode::ImplicitSpring`]).
    pub fn set_springs(&mut self, springs: &[Spring; NUM_JOINTS], kp: f32, kd: f32) {
        let joint_dof = self.joint_dof;
        let (mb, links) = self.multibody_mut();
        for (j, s) in springs.iter().enumerate() {
            let (k, d) = if s.active { (kp, kd) } else { (0.0, 0.0) };
            mb.damping_mut()[joint_dof[j]] = d;
            mb.link_mut(links[j + 1])
                .expect("joint link")
                .joint
                .set_spring(JointAxis::AngX as usize, k, s.rest_rad);
        }
    }

    /// Gives Rapier the limit constraint of exactly the joints that are past a limit at `q`.
    /// Rapier's multibody limit only pushes back once a joint is beyond it (a correction after
    /// the fact), yet costs a mass-matrix solve in every step it exists; leaving it out while
    /// the joint is inside its range changes nothing but the cost.
    pub fn update_limit_constraints(&mut self, q: &[f32; NUM_JOINTS]) {
        let Some(limits) = self.limits else { return };
        let mb = self
            .world
            .multibody_joints
            .get_multibody_mut(self.multibody)
            .expect("the multibody exists");
        for j in 0..NUM_JOINTS {
            let [lo, hi] = limits[j];
            let active = q[j] < lo || q[j] > hi;
            if active != self.limit_active[j] {
                let data = &mut mb
                    .link_mut(self.body_link[j + 1])
                    .expect("joint link")
                    .joint
                    .data;
                if active {
                    data.set_limits(JointAxis::AngX, [lo, hi]);
                } else {
                    data.limit_axes.remove(JointAxesMask::ANG_X);
                }
                self.limit_active[j] = active;
            }
        }
    }

    /// Whether the generalised coordinates and velocities are finite and Rapier quarantined
    /// nothing in the last step.
    pub fn is_finite(&self) -> bool {
        let mb = self.multibody();
        let base = self.base_pose();
        self.world.quarantine().is_empty()
            && mb.generalized_velocity().iter().all(|v| v.is_finite())
            && base.translation.is_finite()
            && base.rotation.is_finite()
            && (0..NUM_JOINTS).all(|j| {
                mb.link(self.body_link[j + 1])
                    .expect("joint link")
                    .joint
                    .coords()[3]
                    .is_finite()
            })
    }

    /// World pose of body `b` (from the multibody, which is always current).
    pub fn body_pose(&self, b: usize) -> RPose {
        *self
            .multibody()
            .link(self.body_link[b])
            .expect("body link")
            .local_to_world()
    }

    pub fn base_pose(&self) -> RPose {
        self.body_pose(0)
    }

    /// Base frame origin velocity and base angular velocity, world frame. Read from the
    /// generalised velocity: the links' rigid-body velocities lag one step.
    pub fn base_velocity(&self) -> (Vector, Vector) {
        let v = self.multibody().generalized_velocity();
        (Vector::new(v[0], v[1], v[2]), Vector::new(v[3], v[4], v[5]))
    }

    /// Adds `dv` (m/s, world frame) to the base's linear velocity: a push.
    pub fn add_base_velocity(&mut self, dv: [f32; 3]) {
        let mb = self
            .world
            .multibody_joints
            .get_multibody_mut(self.multibody)
            .expect("the multibody exists");
        let mut v = mb.generalized_velocity_mut();
        for i in 0..3 {
            v[i] += dv[i];
        }
        mb.update_rigid_bodies(&mut self.world.bodies, true);
    }

    /// Total mass of the robot's bodies, kg.
    pub fn total_mass_kg(&self) -> f32 {
        self.bodies
            .iter()
            .map(|&h| self.world.bodies[h].mass())
            .sum()
    }

    /// Friction coefficients of every collider in the world (robot and terrain).
    #[cfg(test)]
    pub fn frictions(&self) -> Vec<f32> {
        self.world
            .colliders
            .iter()
            .map(|(_, c)| c.friction())
            .collect()
    }

    /// `diag(M^-1)` of the 12 joints at the current configuration, 1/(kg m^2), with the base
    /// free: the joint acceleration a unit torque on that joint alone produces.
    pub fn joint_inverse_inertia(&mut self) -> [f32; NUM_JOINTS] {
        let mb = self
            .world
            .multibody_joints
            .get_multibody_mut(self.multibody)
            .expect("the multibody exists");
        let diag = mb.dof_inverse_inertia(&self.world.bodies);
        std::array::from_fn(|j| diag[self.joint_dof[j]])
    }
}

/// The Rapier mass properties of a merged body, principal axes from the exact f64 tensor.
fn mass_properties(link: &Link) -> MassProperties {
    let (principal, axes) = symmetric_eigen(&link.inertia_kg_m2);
    let [x, y, z, w] = quat_from_matrix(&axes).map(|v| v as f32);
    MassProperties::with_principal_inertia_frame(
        Vector::from(link.com_m.map(|v| v as f32)),
        link.mass_kg as f32,
        Vector::from(principal.map(|v| v as f32)),
        Rotation::from_xyzw(x, y, z, w),
    )
}

/// `mass_properties(link)` with `added_kg` more mass (parry scales the inertia in proportion)
/// and the centre of mass moved by `com_offset_m` (body frame); (0, zero) leaves it untouched.
fn varied_mass_properties(link: &Link, added_kg: f32, com_offset_m: [f32; 3]) -> MassProperties {
    let mut p = mass_properties(link);
    if added_kg != 0.0 {
        p.set_mass(p.mass() + added_kg, true);
    }
    if com_offset_m != [0.0; 3] {
        p.local_com += Vector::from(com_offset_m);
    }
    p
}

/// A parry shape and its pose in the body frame. Parry cylinders and capsules run along their
/// local y axis, URDF ones along z: turn them by +90 deg about x (y -> z).
fn shared_shape(p: &Primitive, pose: &RPose) -> (SharedShape, RPose) {
    let y_to_z = RPose::from_rotation(Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2));
    match *p {
        Primitive::Box {
            half_extents_m: [x, y, z],
        } => (SharedShape::cuboid(x, y, z), *pose),
        Primitive::Sphere { radius_m } => (SharedShape::ball(radius_m), *pose),
        Primitive::Cylinder {
            radius_m,
            half_length_m,
        } => (
            SharedShape::cylinder(half_length_m, radius_m),
            *pose * y_to_z,
        ),
        Primitive::Capsule {
            radius_m,
            half_length_m,
        } => (
            SharedShape::capsule_y(half_length_m, radius_m),
            *pose * y_to_z,
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rapier_mass_properties_reproduce_the_merged_tensor() {
        let model = RobotModel::go2().unwrap();
        for link in model.links() {
            let mp = mass_properties(link);
            let back = mp.reconstruct_inertia_matrix();
            for r in 0..3 {
                for c in 0..3 {
                    let want = link.inertia_kg_m2[r][c];
                    assert!(
                        (back.col(c)[r] as f64 - want).abs() < 1e-7 + 1e-5 * want.abs(),
                        "{} [{r}][{c}]",
                        link.name
                    );
                }
            }
            assert!((mp.mass() as f64 - link.mass_kg).abs() < 1e-6);
        }
    }

    #[test]
    fn urdf_cylinders_stand_along_z() {
        let (shape, pose) = shared_shape(
            &Primitive::Cylinder {
                radius_m: 0.01,
                half_length_m: 0.5,
            },
            &RPose::IDENTITY,
        );
        let aabb = shape.compute_aabb(&pose);
        assert!((aabb.maxs.z - 0.5).abs() < 1e-6 && (aabb.maxs.y - 0.01).abs() < 1e-6);
    }

    #[test]
    fn fresh_world_has_18_dofs_and_exact_state() {
        let model = RobotModel::go2().unwrap();
        let mut p = Physics::new(&model, &SimCfg::default(), None, (0.0, [0.0; 3]));
        let mut s = ResetState::standing(&model, [0.1, -0.2, 0.5]);
        s.qd[4] = 0.7;
        s.lin_vel_w = [0.3, 0.0, -0.1];
        p.set_state(&s);
        let (mut q, mut qd) = ([0.0; NUM_JOINTS], [0.0; NUM_JOINTS]);
        p.read_joints(&mut q, &mut qd);
        assert_eq!((q, qd), (s.q, s.qd));
        assert_eq!(p.base_pose().translation, Vector::from(s.base_pos));
        assert_eq!(p.base_velocity().0, Vector::from(s.lin_vel_w));
        assert!(p.multibody().damping().iter().all(|d| *d == 0.0));
    }

    /// Explicit PD leaves Rapier's joints as they were (no motor, spring or damping); the motor
    /// PD gives every joint a force-based motor with the PD gains, the mass-matrix PD springs
    /// and damping on exactly the joints whose spring is on.
    #[test]
    fn pd_modes_set_up_the_joints() {
        let model = RobotModel::go2().unwrap();
        let joint = |p: &Physics, j: usize| p.multibody().link(p.body_link[j + 1]).unwrap().joint;
        let explicit = Physics::new(&model, &SimCfg::default(), None, (0.0, [0.0; 3]));
        for j in 0..NUM_JOINTS {
            let jt = joint(&explicit, j);
            assert!(jt.data.motor_axes.is_empty());
            assert_eq!(jt.spring(JointAxis::AngX as usize), (0.0, 0.0));
        }
        let cfg = SimCfg {
            pd_mode: PdMode::Implicit,
            ..SimCfg::default()
        };
        let mut motors = Physics::new(&model, &cfg, None, (0.0, [0.0; 3]));
        let drives = std::array::from_fn(|j| Drive {
            target_rad: j as f32,
            half_range_nm: 2.0,
            offset_nm: 0.0,
        });
        motors.set_drives(&drives);
        for j in 0..NUM_JOINTS {
            let m = *joint(&motors, j).data.motor(JointAxis::AngX).unwrap();
            assert_eq!(m.model, MotorModel::ForceBased);
            assert_eq!((m.stiffness, m.damping), (cfg.kp, cfg.kd));
            assert_eq!((m.target_pos, m.max_force), (j as f32, 2.0));
        }
        let cfg = SimCfg {
            pd_mode: PdMode::ImplicitSpring,
            ..SimCfg::default()
        };
        let mut springs = Physics::new(&model, &cfg, None, (0.0, [0.0; 3]));
        let on = std::array::from_fn(|j| Spring {
            active: j % 2 == 0,
            rest_rad: 0.5,
            torque_nm: 0.0,
        });
        springs.set_springs(&on, cfg.kp, cfg.kd);
        for j in 0..NUM_JOINTS {
            let (k, d) = if j % 2 == 0 {
                (cfg.kp, cfg.kd)
            } else {
                (0.0, 0.0)
            };
            assert_eq!(
                joint(&springs, j).spring(JointAxis::AngX as usize),
                (k, 0.5)
            );
            assert_eq!(springs.multibody().damping()[springs.joint_dof[j]], d);
            assert!(joint(&springs, j).data.motor_axes.is_empty());
        }
    }
}
