//! URDF -> [`RobotModel`]: validation, and the merge of fixed links into their moving parent.

use std::collections::HashMap;

use crate::error::ModelError;
use crate::frames::Frame;
use crate::inertia::{self, MassProps};
use crate::model::{
    CollisionShape, Foot, JOINT_NAMES, Joint, LEGS, Link, LinkGroup, NUM_BODIES, NUM_JOINTS,
    Primitive, RobotModel,
};

/// Parses, validates and merges. See [`RobotModel::from_urdf_str`] for what is required.
pub(crate) fn build(text: &str) -> Result<RobotModel, ModelError> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Parse(e.to_string()))?;
    let tree = Tree::new(&robot)?;

    // Every moving joint must be one of the 12 leg joints, and all 12 must be there.
    let mut joint_index: HashMap<&str, usize> = HashMap::new();
    for j in &robot.joints {
        match j.joint_type {
            urdf_rs::JointType::Fixed => {}
            urdf_rs::JointType::Revolute => match JOINT_NAMES.iter().position(|n| *n == j.name) {
                Some(i) => {
                    joint_index.insert(j.name.as_str(), i);
                }
                None => {
                    return Err(bad_joint(
                        j,
                        "moves, but is not one of the 12 Go2 leg joints",
                    ));
                }
            },
            ref other => {
                return Err(bad_joint(
                    j,
                    &format!("has type {other:?}; only revolute and fixed are supported"),
                ));
            }
        }
    }
    let urdf_joints: Vec<&urdf_rs::Joint> = JOINT_NAMES
        .iter()
        .map(|name| {
            robot
                .joints
                .iter()
                .find(|j| j.name == *name)
                .ok_or_else(|| ModelError::MissingJoint(name.to_string()))
        })
        .collect::<Result<_, _>>()?;

    // Walk the tree from the root: each link lands in the body of its nearest moving ancestor
    // (itself if a leg joint moves it), with its frame expressed in that body's frame.
    let mut placement: HashMap<&str, (usize, Frame)> = HashMap::new();
    let mut stack = vec![(tree.root, 0usize, Frame::IDENTITY)];
    while let Some((link, body, frame)) = stack.pop() {
        placement.insert(link, (body, frame));
        for j in tree.children.get(link).into_iter().flatten() {
            let child = j.child.link.as_str();
            match joint_index.get(j.name.as_str()) {
                Some(&i) => stack.push((child, i + 1, Frame::IDENTITY)),
                None => stack.push((child, body, frame.then(&Frame::from_urdf(&j.origin)))),
            }
        }
    }

    // The leg chains: hip on the base, thigh on the hip, calf on the thigh.
    let mut joints = Vec::with_capacity(NUM_JOINTS);
    for (i, j) in urdf_joints.iter().enumerate() {
        let (parent_body, parent_frame) = placement[j.parent.link.as_str()];
        let expected_parent = if i % 3 == 0 { 0 } else { i };
        if parent_body != expected_parent {
            let want = if expected_parent == 0 {
                "the base".to_string()
            } else {
                format!("`{}`", JOINT_NAMES[i - 1])
            };
            return Err(bad_joint(
                j,
                &format!("must hang from the body moved by {want}"),
            ));
        }
        joints.push(joint_spec(j, parent_body, i + 1, parent_frame)?);
    }

    // Bodies: mass properties and collision shapes of every link, in its body's frame.
    let mut links: Vec<Link> = (0..NUM_BODIES)
        .map(|b| Link {
            name: if b == 0 {
                tree.root.to_string()
            } else {
                urdf_joints[b - 1].child.link.clone()
            },
            parent: (b > 0).then(|| joints[b - 1].parent_body),
            joint: (b > 0).then(|| b - 1),
            merged_links: Vec::new(),
            mass_kg: 0.0,
            com_m: [0.0; 3],
            inertia_kg_m2: [[0.0; 3]; 3],
            shapes: Vec::new(),
        })
        .collect();
    let mut mass = [MassProps::ZERO; NUM_BODIES];
    for l in &robot.links {
        let (body, frame) = placement[l.name.as_str()];
        check_inertial(l)?;
        if l.inertial.mass.value > 0.0 {
            mass[body] =
                mass[body].combined(&MassProps::from_urdf(&l.inertial).transformed(&frame));
        }
        if l.name != links[body].name {
            links[body].merged_links.push(l.name.clone());
        }
        let (group, leg) = group_of(l.name.as_str(), body);
        for c in &l.collision {
            links[body].shapes.push(CollisionShape {
                primitive: primitive(l, &c.geometry)?,
                pose: frame.then(&Frame::from_urdf(&c.origin)).to_pose(),
                group,
                leg,
                source_link: l.name.clone(),
            });
        }
    }
    for (link, m) in links.iter_mut().zip(&mass) {
        let (principal, _) = inertia::symmetric_eigen(&m.inertia);
        if m.mass <= 0.0 || principal.iter().any(|v| *v <= 0.0) {
            return Err(ModelError::BadLink {
                link: link.name.clone(),
                what: "the merged body needs a positive mass and a positive-definite inertia"
                    .into(),
            });
        }
        link.mass_kg = m.mass;
        link.com_m = m.com;
        link.inertia_kg_m2 = m.inertia;
    }

    let feet = [
        foot(&robot, &placement, 0)?,
        foot(&robot, &placement, 1)?,
        foot(&robot, &placement, 2)?,
        foot(&robot, &placement, 3)?,
    ];
    Ok(RobotModel {
        urdf_text: text.to_string(),
        joint_names: JOINT_NAMES.map(String::from),
        joint_limits: std::array::from_fn(|i| joints[i].limits_rad),
        velocity_limits: std::array::from_fn(|i| joints[i].velocity_rad_s),
        effort_limits: std::array::from_fn(|i| joints[i].effort_nm),
        links,
        joints,
        feet,
    })
}

/// The link/joint graph, checked to be one tree.
struct Tree<'a> {
    root: &'a str,
    children: HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
}

impl<'a> Tree<'a> {
    fn new(robot: &'a urdf_rs::Robot) -> Result<Tree<'a>, ModelError> {
        let mut links: HashMap<&str, &urdf_rs::Link> = HashMap::new();
        for l in &robot.links {
            if links.insert(l.name.as_str(), l).is_some() {
                return Err(ModelError::Duplicate(format!("link {}", l.name)));
            }
        }
        let mut joint_names: HashMap<&str, ()> = HashMap::new();
        let mut parent_of: HashMap<&str, &str> = HashMap::new();
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &robot.joints {
            if joint_names.insert(j.name.as_str(), ()).is_some() {
                return Err(ModelError::Duplicate(format!("joint {}", j.name)));
            }
            for link in [&j.parent.link, &j.child.link] {
                if !links.contains_key(link.as_str()) {
                    return Err(ModelError::UnknownLink {
                        joint: j.name.clone(),
                        link: link.clone(),
                    });
                }
            }
            if let Some(other) = parent_of.insert(j.child.link.as_str(), j.name.as_str()) {
                return Err(ModelError::NotATree(format!(
                    "link `{}` is the child of both `{other}` and `{}`",
                    j.child.link, j.name
                )));
            }
            children.entry(j.parent.link.as_str()).or_default().push(j);
        }
        let roots: Vec<&str> = robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|n| !parent_of.contains_key(n))
            .collect();
        let [root] = roots[..] else {
            return Err(ModelError::NotATree(format!(
                "expected one root link, found {roots:?}"
            )));
        };
        // With one parent per link, a link not reachable from the root sits on a cycle.
        let mut seen = 0;
        let mut stack = vec![root];
        while let Some(l) = stack.pop() {
            seen += 1;
            stack.extend(
                children
                    .get(l)
                    .into_iter()
                    .flatten()
                    .map(|j| j.child.link.as_str()),
            );
        }
        if seen != links.len() {
            return Err(ModelError::NotATree("some links form a cycle".into()));
        }
        Ok(Tree { root, children })
    }
}

fn bad_joint(j: &urdf_rs::Joint, what: &str) -> ModelError {
    ModelError::BadJoint {
        joint: j.name.clone(),
        what: what.to_string(),
    }
}

fn bad_link(l: &urdf_rs::Link, what: &str) -> ModelError {
    ModelError::BadLink {
        link: l.name.clone(),
        what: what.to_string(),
    }
}

fn joint_spec(
    j: &urdf_rs::Joint,
    parent_body: usize,
    child_body: usize,
    parent_frame: Frame,
) -> Result<Joint, ModelError> {
    let a = j.axis.xyz.0;
    let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    if !(norm.is_finite() && norm > 1e-9) {
        return Err(bad_joint(j, "needs a non-zero rotation axis"));
    }
    let l = &j.limit;
    if !(l.lower.is_finite() && l.upper.is_finite() && l.lower < l.upper) {
        return Err(bad_joint(
            j,
            &format!(
                "needs finite limits with lower < upper, got [{}, {}]",
                l.lower, l.upper
            ),
        ));
    }
    if !(l.effort.is_finite() && l.effort > 0.0 && l.velocity.is_finite() && l.velocity > 0.0) {
        return Err(bad_joint(j, "needs a positive effort and velocity limit"));
    }
    Ok(Joint {
        name: j.name.clone(),
        parent_body,
        child_body,
        origin: parent_frame.then(&Frame::from_urdf(&j.origin)).to_pose(),
        axis: a.map(|v| (v / norm) as f32),
        limits_rad: [l.lower as f32, l.upper as f32],
        effort_nm: l.effort as f32,
        velocity_rad_s: l.velocity as f32,
    })
}

fn check_inertial(l: &urdf_rs::Link) -> Result<(), ModelError> {
    let i = &l.inertial;
    let numbers = [
        i.mass.value,
        i.inertia.ixx,
        i.inertia.ixy,
        i.inertia.ixz,
        i.inertia.iyy,
        i.inertia.iyz,
        i.inertia.izz,
    ];
    if numbers.iter().any(|v| !v.is_finite()) || i.mass.value < 0.0 {
        return Err(bad_link(l, "has a non-finite or negative mass or inertia"));
    }
    Ok(())
}

/// Contact group and leg of a link merged into `body` (Go2 naming: `<leg>_foot`, `Head_*`).
fn group_of(link: &str, body: usize) -> (LinkGroup, Option<usize>) {
    if body == 0 {
        let head = link.to_ascii_lowercase().starts_with("head");
        return (
            if head {
                LinkGroup::Head
            } else {
                LinkGroup::Base
            },
            None,
        );
    }
    let leg = (body - 1) / 3;
    let group = match (body - 1) % 3 {
        0 => LinkGroup::Hip,
        1 => LinkGroup::Thigh,
        _ if link == format!("{}_foot", LEGS[leg]) => LinkGroup::Foot,
        _ => LinkGroup::Calf,
    };
    (group, Some(leg))
}

fn primitive(l: &urdf_rs::Link, g: &urdf_rs::Geometry) -> Result<Primitive, ModelError> {
    let ok = |v: &[f64]| v.iter().all(|x| x.is_finite() && *x > 0.0);
    let p = match g {
        urdf_rs::Geometry::Box { size } if ok(&size.0) => Primitive::Box {
            half_extents_m: size.0.map(|v| (v / 2.0) as f32),
        },
        urdf_rs::Geometry::Sphere { radius } if ok(&[*radius]) => Primitive::Sphere {
            radius_m: *radius as f32,
        },
        urdf_rs::Geometry::Cylinder { radius, length } if ok(&[*radius, *length]) => {
            Primitive::Cylinder {
                radius_m: *radius as f32,
                half_length_m: (*length / 2.0) as f32,
            }
        }
        urdf_rs::Geometry::Capsule { radius, length } if ok(&[*radius, *length]) => {
            Primitive::Capsule {
                radius_m: *radius as f32,
                half_length_m: (*length / 2.0) as f32,
            }
        }
        urdf_rs::Geometry::Mesh { filename, .. } => {
            return Err(bad_link(
                l,
                &format!("mesh collision `{filename}` is not supported; use primitives"),
            ));
        }
        _ => return Err(bad_link(l, "collision primitive sizes must be positive")),
    };
    Ok(p)
}

fn foot(
    robot: &urdf_rs::Robot,
    placement: &HashMap<&str, (usize, Frame)>,
    leg: usize,
) -> Result<Foot, ModelError> {
    let name = format!("{}_foot", LEGS[leg]);
    let link = robot
        .links
        .iter()
        .find(|l| l.name == name)
        .ok_or_else(|| ModelError::MissingLink(name.clone()))?;
    let (body, frame) = placement[name.as_str()];
    let calf = 3 * leg + 3;
    if body != calf {
        return Err(bad_link(
            link,
            &format!(
                "must be fixed to the body moved by `{}`",
                JOINT_NAMES[calf - 1]
            ),
        ));
    }
    match link.collision.as_slice() {
        [c] => match c.geometry {
            urdf_rs::Geometry::Sphere { radius } => Ok(Foot {
                body,
                centre_m: frame
                    .then(&Frame::from_urdf(&c.origin))
                    .pos
                    .map(|v| v as f32),
                radius_m: radius as f32,
            }),
            _ => Err(bad_link(link, "the foot collision must be a sphere")),
        },
        _ => Err(bad_link(
            link,
            "needs exactly one collision (the foot sphere)",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn go2() -> RobotModel {
        build(include_str!("../../../assets/go2/go2.urdf")).unwrap()
    }

    #[test]
    fn go2_merges_into_13_bodies() {
        let m = go2();
        assert_eq!(m.links.len(), NUM_BODIES);
        let names: Vec<&str> = m.links.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(&names[..4], ["base", "FL_hip", "FL_thigh", "FL_calf"]);
        let base = &m.links[0];
        for merged in [
            "Head_upper",
            "Head_lower",
            "imu",
            "FL_hip_rotor",
            "RR_hip_rotor",
        ] {
            assert!(
                base.merged_links.iter().any(|l| l == merged),
                "{merged} not in base"
            );
        }
        let calf = &m.links[3];
        for merged in ["FL_calflower", "FL_calflower1", "FL_foot"] {
            assert!(
                calf.merged_links.iter().any(|l| l == merged),
                "{merged} not in FL_calf"
            );
        }
        assert!(m.links[2].merged_links.iter().any(|l| l == "FL_calf_rotor"));
        assert_eq!(calf.shapes.len(), 4);
        assert_eq!(
            calf.shapes
                .iter()
                .filter(|s| s.group == LinkGroup::Foot)
                .count(),
            1
        );
    }

    #[test]
    fn merged_hip_body_mass_is_exact() {
        // FL_thigh body = thigh (1.152 kg) + calf rotor (0.089 kg); the hip body = hip (0.678)
        // + thigh rotor (0.089).
        let m = go2();
        assert!((m.links[1].mass_kg - 0.767).abs() < 1e-12);
        assert!((m.links[2].mass_kg - 1.241).abs() < 1e-12);
        // The thigh rotor sits on the hip frame's y axis: the merged com moves towards it.
        let com_y = (0.678 * 0.00194 + 0.089 * -0.00015) / 0.767;
        assert!((m.links[1].com_m[1] - com_y).abs() < 1e-12);
    }

    #[test]
    fn feet_hang_below_the_calves() {
        let m = go2();
        for f in m.feet {
            assert_eq!(f.centre_m, [-0.002, 0.0, -0.213]);
            assert_eq!(f.radius_m, 0.022);
        }
        assert_eq!([m.feet[0].body, m.feet[3].body], [3, 12]);
    }
}
