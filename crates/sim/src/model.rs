//! The Go2 robot model: 13 rigid bodies and 12 revolute joints, built from a URDF.

use std::path::Path;
use std::sync::Arc;

use serde::{Deserialize, Serialize};
use stairdog_terrain::Pose;

use crate::error::ModelError;

/// Number of actuated joints.
pub const NUM_JOINTS: usize = 12;
/// Number of rigid bodies once fixed links are merged: the base and 3 per leg.
pub const NUM_BODIES: usize = 13;
/// Leg prefixes, in the order used by every per-leg array.
pub const LEGS: [&str; 4] = ["FL", "FR", "RL", "RR"];
/// Joint names, in the order used by every per-joint array: per leg, hip, thigh, calf.
pub const JOINT_NAMES: [&str; NUM_JOINTS] = [
    "FL_hip_joint",
    "FL_thigh_joint",
    "FL_calf_joint",
    "FR_hip_joint",
    "FR_thigh_joint",
    "FR_calf_joint",
    "RL_hip_joint",
    "RL_thigh_joint",
    "RL_calf_joint",
    "RR_hip_joint",
    "RR_thigh_joint",
    "RR_calf_joint",
];

/// The Go2 URDF shipped with the project.
const GO2_URDF: &str = include_str!("../../../assets/go2/go2.urdf");

/// The parts of the robot whose contacts with the terrain are told apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum LinkGroup {
    /// The trunk box.
    Base,
    /// The head (cylinder and sphere at the front of the trunk).
    Head,
    /// A hip (abduction motor housing).
    Hip,
    /// A thigh.
    Thigh,
    /// A calf (shank), not counting its foot.
    Calf,
    /// A foot sphere.
    Foot,
}

impl LinkGroup {
    /// Number of groups.
    pub const COUNT: usize = 6;
    /// All groups, in index order.
    pub const ALL: [LinkGroup; LinkGroup::COUNT] = [
        LinkGroup::Base,
        LinkGroup::Head,
        LinkGroup::Hip,
        LinkGroup::Thigh,
        LinkGroup::Calf,
        LinkGroup::Foot,
    ];

    /// Position in [`LinkGroup::ALL`] (and in per-group arrays).
    pub fn index(self) -> usize {
        self as usize
    }
}

/// A collision primitive, in the frame of the body that carries it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Primitive {
    /// A box.
    Box {
        /// Half extents along the local axes, metres.
        half_extents_m: [f32; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius, metres.
        radius_m: f32,
    },
    /// A cylinder along the local z axis (the URDF convention).
    Cylinder {
        /// Radius, metres.
        radius_m: f32,
        /// Half the length, metres.
        half_length_m: f32,
    },
    /// A capsule along the local z axis: a cylinder of this half length with hemispherical caps.
    Capsule {
        /// Radius, metres.
        radius_m: f32,
        /// Half the length of the cylindrical part, metres.
        half_length_m: f32,
    },
}

/// One collision primitive of a merged body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CollisionShape {
    /// Kind and size.
    pub primitive: Primitive,
    /// Placement in the body frame.
    pub pose: Pose,
    /// Which contact group it reports to.
    pub group: LinkGroup,
    /// The leg (index into [`LEGS`]), or `None` for the trunk and head.
    pub leg: Option<usize>,
    /// The URDF link it comes from.
    pub source_link: String,
}

/// One rigid body of the model: a moving URDF link with its fixed descendants merged in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Link {
    /// The URDF link that owns the body frame (`base`, `FL_hip`, ...).
    pub name: String,
    /// Index of the parent body, `None` for the base.
    pub parent: Option<usize>,
    /// Index of the joint that moves this body relative to its parent (`None` for the base).
    pub joint: Option<usize>,
    /// The fixed-joint descendants merged into this body.
    pub merged_links: Vec<String>,
    /// Total mass, kg.
    pub mass_kg: f64,
    /// Centre of mass in the body frame, metres.
    pub com_m: [f64; 3],
    /// Inertia tensor about the centre of mass, body axes, kg m^2 (row-major).
    pub inertia_kg_m2: [[f64; 3]; 3],
    /// Collision primitives.
    pub shapes: Vec<CollisionShape>,
}

/// One revolute joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    /// URDF name.
    pub name: String,
    /// Body the joint hangs from.
    pub parent_body: usize,
    /// Body the joint moves (always `index + 1`).
    pub child_body: usize,
    /// The child body frame in the parent body frame at zero angle.
    pub origin: Pose,
    /// Unit rotation axis in the child body frame; positive angles turn right-handed about it.
    pub axis: [f32; 3],
    /// Position limits `[lower, upper]`, rad.
    pub limits_rad: [f32; 2],
    /// Effort limit, N m.
    pub effort_nm: f32,
    /// Velocity limit, rad/s.
    pub velocity_rad_s: f32,
}

/// A foot: the sphere that touches the ground.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Foot {
    /// Body carrying the foot (the calf).
    pub body: usize,
    /// Sphere centre in that body's frame, metres.
    pub centre_m: [f32; 3],
    /// Sphere radius, metres.
    pub radius_m: f32,
}

/// The Go2 as the simulator sees it: bodies ordered base, then per leg (FL, FR, RL, RR) hip,
/// thigh, calf, so that body `j + 1` is moved by joint `j`.
#[derive(Clone, Debug)]
pub struct RobotModel {
    pub(crate) urdf_text: String,
    pub(crate) links: Vec<Link>,
    pub(crate) joints: Vec<Joint>,
    pub(crate) feet: [Foot; 4],
    pub(crate) joint_names: [String; NUM_JOINTS],
    pub(crate) joint_limits: [[f32; 2]; NUM_JOINTS],
    pub(crate) velocity_limits: [f32; NUM_JOINTS],
    pub(crate) effort_limits: [f32; NUM_JOINTS],
}

impl RobotModel {
    /// The project's Go2 (`assets/go2/go2.urdf`, embedded in the binary).
    pub fn go2() -> Result<Arc<RobotModel>, ModelError> {
        Ok(Arc::new(RobotModel::from_urdf_str(GO2_URDF)?))
    }

    /// Builds the model from URDF text. The URDF must hold the 12 Go2 leg joints (see
    /// [`JOINT_NAMES`]) as revolute joints, a `<leg>_foot` link with one sphere per leg, and
    /// nothing else that moves.
    pub fn from_urdf_str(text: &str) -> Result<RobotModel, ModelError> {
        crate::urdf::build(text)
    }

    /// Reads and builds a URDF file.
    pub fn from_urdf_file(path: &Path) -> Result<RobotModel, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        RobotModel::from_urdf_str(&text)
    }

    /// Joint names, FL, FR, RL, RR x (hip, thigh, calf).
    pub fn joint_names(&self) -> &[String; NUM_JOINTS] {
        &self.joint_names
    }

    /// Joint position limits `[lower, upper]`, rad.
    pub fn joint_limits(&self) -> &[[f32; 2]; NUM_JOINTS] {
        &self.joint_limits
    }

    /// Joint velocity limits from the URDF, rad/s.
    pub fn velocity_limits(&self) -> &[f32; NUM_JOINTS] {
        &self.velocity_limits
    }

    /// Joint effort limits from the URDF, N m.
    pub fn effort_limits(&self) -> &[f32; NUM_JOINTS] {
        &self.effort_limits
    }

    /// The standing pose, rad: hips +0.1 (left) / -0.1 (right), thighs 0.8 front / 1.0 rear,
    /// calves -1.5 (Isaac Lab's Go2 default joint positions).
    pub fn default_pose(&self) -> [f32; NUM_JOINTS] {
        let mut q = [0.0; NUM_JOINTS];
        for (leg, name) in LEGS.iter().enumerate() {
            let left = name.ends_with('L');
            let front = name.starts_with('F');
            q[3 * leg] = if left { 0.1 } else { -0.1 };
            q[3 * leg + 1] = if front { 0.8 } else { 1.0 };
            q[3 * leg + 2] = -1.5;
        }
        q
    }

    /// The URDF text the model was built from (for logging as `/robot_description`).
    pub fn urdf_text(&self) -> &str {
        &self.urdf_text
    }

    /// The merged bodies, base first, then per leg hip, thigh, calf.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// The 12 joints, in [`JOINT_NAMES`] order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The four feet, FL, FR, RL, RR.
    pub fn feet(&self) -> &[Foot; 4] {
        &self.feet
    }

    /// Total mass, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.links.iter().map(|l| l.mass_kg).sum()
    }

    /// The model without the collision shapes of `groups` (the feet always keep theirs), for
    /// measuring what colliders cost. Masses and inertias stay the URDF's; [`Self::urdf_text`]
    /// still returns the whole text.
    pub fn without_colliders(&self, groups: &[LinkGroup]) -> RobotModel {
        let mut m = self.clone();
        for link in &mut m.links {
            link.shapes
                .retain(|s| s.group == LinkGroup::Foot || !groups.contains(&s.group));
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dropping_collider_groups_keeps_feet_and_mass() {
        let full = RobotModel::go2().unwrap();
        let m = full.without_colliders(&[LinkGroup::Hip, LinkGroup::Calf, LinkGroup::Foot]);
        let groups: Vec<LinkGroup> = m
            .links()
            .iter()
            .flat_map(|l| &l.shapes)
            .map(|s| s.group)
            .collect();
        assert!(!groups.contains(&LinkGroup::Hip) && !groups.contains(&LinkGroup::Calf));
        assert_eq!(groups.iter().filter(|g| **g == LinkGroup::Foot).count(), 4);
        assert!(groups.contains(&LinkGroup::Thigh) && groups.contains(&LinkGroup::Base));
        assert_eq!(m.total_mass_kg(), full.total_mass_kg());
    }

    #[test]
    fn default_pose_matches_isaac_lab() {
        let q = RobotModel::go2().unwrap().default_pose();
        assert_eq!(
            q,
            [
                0.1, 0.8, -1.5, -0.1, 0.8, -1.5, 0.1, 1.0, -1.5, -0.1, 1.0, -1.5
            ]
        );
    }

    #[test]
    fn link_groups_index_their_table() {
        for (i, g) in LinkGroup::ALL.iter().enumerate() {
            assert_eq!(g.index(), i);
        }
    }
}
