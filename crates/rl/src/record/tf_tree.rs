//! The robot's transform tree for `/tf`: `world -> base`, then one edge per URDF joint, so that
//! every URDF link has a frame (what a viewer needs to draw the robot from its URDF).
//!
//! Moving edges (revolute joints between simulated bodies) come from the simulated body poses;
//! fixed edges (links the simulator merged into their parent body) are constant, read from the
//! URDF's joint origins.

use stairdog_sim::{Pose, RobotModel};

/// A rigid transform in f64: translation and unit quaternion `[x, y, z, w]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Iso {
    /// Translation, m.
    pub t: [f64; 3],
    /// Rotation.
    pub q: [f64; 4],
}

impl Iso {
    /// The identity.
    pub const IDENTITY: Iso = Iso {
        t: [0.0; 3],
        q: [0.0, 0.0, 0.0, 1.0],
    };

    /// From the simulator's f32 pose.
    pub fn from_pose(p: &Pose) -> Iso {
        Iso {
            t: p.translation.map(f64::from),
            q: p.rotation.map(f64::from),
        }
    }

    /// From a URDF origin: translation and roll-pitch-yaw (fixed axes x, y, z).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Iso {
        let half = |a: f64| (0.5 * a).sin_cos();
        let (sr, cr) = half(rpy[0]);
        let (sp, cp) = half(rpy[1]);
        let (sy, cy) = half(rpy[2]);
        // q = qz(yaw) * qy(pitch) * qx(roll)
        let q = [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ];
        Iso { t: xyz, q }
    }

    /// `self * other`: apply `other`, then `self`.
    pub fn then(&self, other: &Iso) -> Iso {
        let r = rotate(self.q, other.t);
        Iso {
            t: [self.t[0] + r[0], self.t[1] + r[1], self.t[2] + r[2]],
            q: quat_mul(self.q, other.q),
        }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Iso {
        let qc = [-self.q[0], -self.q[1], -self.q[2], self.q[3]];
        let t = rotate(qc, self.t);
        Iso {
            t: [-t[0], -t[1], -t[2]],
            q: qc,
        }
    }

    /// Rotate then translate point `p`.
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let r = rotate(self.q, p);
        [r[0] + self.t[0], r[1] + self.t[1], r[2] + self.t[2]]
    }
}

fn quat_mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    let [ax, ay, az, aw] = a;
    let [bx, by, bz, bw] = b;
    [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]
}

fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    // v' = v + 2 w (u x v) + 2 u x (u x v), u the vector part
    let u = [q[0], q[1], q[2]];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let c1 = cross(u, v);
    let c2 = cross(u, c1);
    [
        v[0] + 2.0 * (q[3] * c1[0] + c2[0]),
        v[1] + 2.0 * (q[3] * c1[1] + c2[1]),
        v[2] + 2.0 * (q[3] * c1[2] + c2[2]),
    ]
}

/// How one edge's transform is obtained.
#[derive(Clone, Debug, PartialEq)]
enum Edge {
    /// `inverse(world pose of body parent) * world pose of body child`.
    Moving { parent: usize, child: usize },
    /// A constant transform.
    Fixed(Iso),
}

/// Frame names and how to compute each parent -> child transform.
#[derive(Clone, Debug)]
pub struct TfTree {
    edges: Vec<(String, String, Edge)>,
}

/// Name of the world frame.
pub const WORLD_FRAME: &str = "world";

impl TfTree {
    /// The tree of `model`: `world -> <base body>`, then its URDF's joints in file order.
    pub fn new(model: &RobotModel) -> Result<TfTree, String> {
        let urdf = urdf_rs::read_from_string(model.urdf_text())
            .map_err(|e| format!("cannot parse the robot's URDF: {e}"))?;
        let body_of = |name: &str| model.links().iter().position(|l| l.name == name);
        let base = &model.links()[0].name;
        let mut edges = vec![(
            WORLD_FRAME.to_string(),
            base.clone(),
            Edge::Moving {
                parent: usize::MAX,
                child: 0,
            },
        )];
        for j in &urdf.joints {
            let (parent, child) = (j.parent.link.clone(), j.child.link.clone());
            let edge = match (body_of(&parent), body_of(&child)) {
                (Some(p), Some(c)) => Edge::Moving {
                    parent: p,
                    child: c,
                },
                (_, None) => Edge::Fixed(Iso::from_xyz_rpy(*j.origin.xyz, *j.origin.rpy)),
                (None, Some(_)) => {
                    return Err(format!(
                        "joint {} moves body {child} relative to {parent}, a link merged into \
                         another body; /tf supports joints between simulated bodies only",
                        j.name
                    ));
                }
            };
            edges.push((parent.to_string(), child.to_string(), edge));
        }
        Ok(TfTree { edges })
    }

    /// Number of transforms per message.
    pub fn len(&self) -> usize {
        self.edges.len()
    }

    /// Whether the tree is empty (never: it has at least `world -> base`).
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }

    /// Every `(parent, child, transform)` given the world pose of each simulated body.
    pub fn transforms<'a>(
        &'a self,
        bodies: &'a [Iso],
    ) -> impl Iterator<Item = (&'a str, &'a str, Iso)> + 'a {
        self.edges.iter().map(move |(p, c, e)| {
            let iso = match e {
                Edge::Moving { parent, child } if *parent == usize::MAX => bodies[*child],
                Edge::Moving { parent, child } => bodies[*parent].inverse().then(&bodies[*child]),
                Edge::Fixed(iso) => *iso,
            };
            (p.as_str(), c.as_str(), iso)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-9)
    }

    #[test]
    fn rpy_composes_yaw_after_pitch_after_roll() {
        use std::f64::consts::FRAC_PI_2;
        // A quarter yaw maps x to y; a quarter pitch maps x to -z.
        let yaw = Iso::from_xyz_rpy([0.0; 3], [0.0, 0.0, FRAC_PI_2]);
        assert!(close(yaw.apply([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
        let pitch = Iso::from_xyz_rpy([0.0; 3], [0.0, FRAC_PI_2, 0.0]);
        assert!(close(pitch.apply([1.0, 0.0, 0.0]), [0.0, 0.0, -1.0]));
        let both = Iso::from_xyz_rpy([1.0, 2.0, 3.0], [0.0, FRAC_PI_2, FRAC_PI_2]);
        let p = [0.3, -0.2, 0.5];
        let r = yaw.then(&pitch).apply(p);
        assert!(close(both.apply(p), [r[0] + 1.0, r[1] + 2.0, r[2] + 3.0]));
        let moved = both.apply(p);
        assert!(close(both.inverse().apply(moved), p));
    }

    #[test]
    fn every_urdf_link_gets_a_frame_and_moving_edges_reproduce_the_bodies() {
        let model = RobotModel::go2().unwrap();
        let tree = TfTree::new(&model).unwrap();
        let urdf = urdf_rs::read_from_string(model.urdf_text()).unwrap();
        assert_eq!(tree.len(), urdf.joints.len() + 1);
        let children: Vec<&str> = tree.edges.iter().map(|(_, c, _)| c.as_str()).collect();
        for l in &urdf.links {
            assert!(
                children.contains(&l.name.as_str()),
                "{} has no frame",
                l.name
            );
        }
        // Arbitrary body poses: chaining parent -> child edges from the world gives them back.
        let bodies: Vec<Iso> = (0..model.links().len())
            .map(|i| {
                Iso::from_xyz_rpy([i as f64, 0.1 * i as f64, 0.3], [0.1 * i as f64, 0.2, -0.3])
            })
            .collect();
        let mut world: std::collections::HashMap<&str, Iso> = Default::default();
        world.insert(WORLD_FRAME, Iso::IDENTITY);
        for (p, c, iso) in tree.transforms(&bodies) {
            let w = world[p].then(&iso);
            world.insert(c, w);
        }
        for (i, l) in model.links().iter().enumerate() {
            let w = world[l.name.as_str()];
            assert!(close(w.t, bodies[i].t), "{}", l.name);
            assert!(close(
                w.apply([1.0, 2.0, 3.0]),
                bodies[i].apply([1.0, 2.0, 3.0])
            ));
        }
    }
}
