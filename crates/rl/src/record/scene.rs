//! The 3D scene of a recorded episode as Foxglove `SceneUpdate`s: the staircase mesh, the robot's
//! collision primitives locked to their body frames, the goal, the centerline and the waypoint the
//! policy observes instead of a far goal.

use super::tf_tree::WORLD_FRAME;
use foxglove::messages::{
    ArrowPrimitive, Color, CubePrimitive, CylinderPrimitive, Duration, LinePrimitive, Point3, Pose,
    Quaternion, SceneEntity, SceneEntityDeletion, SceneUpdate, SpherePrimitive, Timestamp,
    TriangleListPrimitive, Vector3, line_primitive, scene_entity_deletion,
};
use stairdog_sim::{LinkGroup, Primitive, RobotModel};
use stairdog_terrain::{Pose2, Terrain};

/// Nanoseconds to a Foxglove timestamp.
pub fn stamp(ns: u64) -> Timestamp {
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

fn v3(v: [f64; 3]) -> Vector3 {
    Vector3 {
        x: v[0],
        y: v[1],
        z: v[2],
    }
}

fn pose(t: [f64; 3], q: [f64; 4]) -> Pose {
    Pose {
        position: Some(v3(t)),
        orientation: Some(Quaternion {
            x: q[0],
            y: q[1],
            z: q[2],
            w: q[3],
        }),
    }
}

fn rgba(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

fn yaw_quat(yaw: f32) -> [f64; 4] {
    let (s, c) = (0.5 * yaw as f64).sin_cos();
    [0.0, 0.0, s, c]
}

fn entity(ns: u64, frame_id: &str, id: &str) -> SceneEntity {
    SceneEntity {
        timestamp: Some(stamp(ns)),
        frame_id: frame_id.into(),
        id: id.into(),
        // zero lifetime: shown until replaced or deleted
        lifetime: Some(Duration::new(0, 0)),
        ..Default::default()
    }
}

/// Colour of a robot part by contact group.
fn group_color(g: LinkGroup) -> Option<Color> {
    match g {
        LinkGroup::Base => rgba(0.20, 0.22, 0.26, 1.0),
        LinkGroup::Head => rgba(0.35, 0.37, 0.42, 1.0),
        LinkGroup::Hip => rgba(0.80, 0.45, 0.10, 1.0),
        LinkGroup::Thigh => rgba(0.85, 0.85, 0.88, 1.0),
        LinkGroup::Calf => rgba(0.55, 0.57, 0.62, 1.0),
        LinkGroup::Foot => rgba(0.10, 0.10, 0.10, 1.0),
    }
}

/// `/scene` at the start of an episode: everything shown before is deleted, then the staircase
/// (world frame) and one entity per robot body holding its collision primitives, locked to the
/// body's `/tf` frame.
pub fn scene(ns: u64, terrain: &Terrain, model: &RobotModel) -> SceneUpdate {
    let mesh = terrain.mesh();
    let mut stairs = entity(ns, WORLD_FRAME, "stairs");
    stairs.triangles.push(TriangleListPrimitive {
        pose: Some(pose([0.0; 3], [0.0, 0.0, 0.0, 1.0])),
        points: mesh
            .vertices
            .iter()
            .map(|v| Point3 {
                x: v[0] as f64,
                y: v[1] as f64,
                z: v[2] as f64,
            })
            .collect(),
        color: rgba(0.72, 0.70, 0.66, 1.0),
        colors: vec![],
        indices: mesh.indices.iter().flatten().copied().collect(),
    });
    let mut entities = vec![stairs];
    for link in model.links() {
        let mut e = entity(ns, &link.name, &format!("robot/{}", link.name));
        e.frame_locked = true;
        for s in &link.shapes {
            let p = pose(
                s.pose.translation.map(f64::from),
                s.pose.rotation.map(f64::from),
            );
            let color = group_color(s.group);
            match s.primitive {
                Primitive::Box { half_extents_m: h } => e.cubes.push(CubePrimitive {
                    pose: Some(p),
                    size: Some(v3(h.map(|x| 2.0 * x as f64))),
                    color,
                }),
                Primitive::Sphere { radius_m: r } => e.spheres.push(SpherePrimitive {
                    pose: Some(p),
                    size: Some(v3([2.0 * r as f64; 3])),
                    color,
                }),
                Primitive::Cylinder {
                    radius_m: r,
                    half_length_m: h,
                } => e.cylinders.push(cylinder(p, r, h, color)),
                Primitive::Capsule {
                    radius_m: r,
                    half_length_m: h,
                } => {
                    e.cylinders.push(cylinder(p, r, h, color));
                    // caps: spheres at +-h along the primitive's z axis
                    for sign in [-1.0f64, 1.0] {
                        let q = s.pose.rotation.map(f64::from);
                        let axis = rotate_z(q, sign * h as f64);
                        let t = s.pose.translation.map(f64::from);
                        e.spheres.push(SpherePrimitive {
                            pose: Some(pose([t[0] + axis[0], t[1] + axis[1], t[2] + axis[2]], q)),
                            size: Some(v3([2.0 * r as f64; 3])),
                            color,
                        });
                    }
                }
            }
        }
        entities.push(e);
    }
    SceneUpdate {
        deletions: vec![SceneEntityDeletion {
            timestamp: Some(stamp(ns)),
            r#type: scene_entity_deletion::Type::All as i32,
            id: String::new(),
        }],
        entities,
    }
}

fn cylinder(p: Pose, r: f32, h: f32, color: Option<Color>) -> CylinderPrimitive {
    CylinderPrimitive {
        pose: Some(p),
        size: Some(v3([2.0 * r as f64, 2.0 * r as f64, 2.0 * h as f64])),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color,
    }
}

/// The rotated z axis of `q`, scaled by `len`.
fn rotate_z(q: [f64; 4], len: f64) -> [f64; 3] {
    let [x, y, z, w] = q;
    [
        2.0 * (x * z + w * y) * len,
        2.0 * (y * z - w * x) * len,
        (1.0 - 2.0 * (x * x + y * y)) * len,
    ]
}

/// `/goal`: an arrow along the goal yaw and a disc of the position tolerance, on the terrain.
pub fn goal(ns: u64, terrain: &Terrain, goal: Pose2, tolerance_m: f32) -> SceneUpdate {
    let z = terrain.height_at(goal.x, goal.y) as f64;
    let (x, y) = (goal.x as f64, goal.y as f64);
    let mut e = entity(ns, WORLD_FRAME, "goal");
    e.arrows.push(arrow_above(
        goal,
        z,
        [0.35, 0.03, 0.12, 0.08],
        rgba(0.10, 0.75, 0.25, 1.0),
    ));
    e.cylinders.push(CylinderPrimitive {
        pose: Some(pose([x, y, z + 0.005], [0.0, 0.0, 0.0, 1.0])),
        size: Some(v3([
            2.0 * tolerance_m as f64,
            2.0 * tolerance_m as f64,
            0.01,
        ])),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: rgba(0.10, 0.75, 0.25, 0.35),
    });
    SceneUpdate {
        deletions: vec![],
        entities: vec![e],
    }
}

/// An arrow along `at`'s yaw, 5 cm above the terrain height `z` under it; `dims`: shaft length
/// and diameter, head length and diameter (m).
fn arrow_above(at: Pose2, z: f64, dims: [f64; 4], color: Option<Color>) -> ArrowPrimitive {
    let [shaft_length, shaft_diameter, head_length, head_diameter] = dims;
    ArrowPrimitive {
        pose: Some(pose([at.x as f64, at.y as f64, z + 0.05], yaw_quat(at.yaw))),
        shaft_length,
        shaft_diameter,
        head_length,
        head_diameter,
        color,
    }
}

/// `/waypoint` while the policy observes a centerline waypoint instead of the goal
/// (`obs.goal_lookahead_m`): an orange arrow along the waypoint's yaw, on the terrain.
pub fn waypoint(ns: u64, terrain: &Terrain, at: Pose2) -> SceneUpdate {
    let z = terrain.height_at(at.x, at.y) as f64;
    let mut e = entity(ns, WORLD_FRAME, WAYPOINT_ID);
    e.arrows.push(arrow_above(
        at,
        z,
        [0.25, 0.025, 0.10, 0.07],
        rgba(0.95, 0.55, 0.10, 1.0),
    ));
    SceneUpdate {
        deletions: vec![],
        entities: vec![e],
    }
}

/// `/waypoint` once the policy observes the goal itself: the waypoint marker removed.
pub fn no_waypoint(ns: u64) -> SceneUpdate {
    SceneUpdate {
        deletions: vec![SceneEntityDeletion {
            timestamp: Some(stamp(ns)),
            r#type: scene_entity_deletion::Type::MatchingId as i32,
            id: WAYPOINT_ID.into(),
        }],
        entities: vec![],
    }
}

/// Entity id of the waypoint marker.
const WAYPOINT_ID: &str = "waypoint";

/// `/centerline`: the stair centerline as a line strip just above the treads.
pub fn centerline(ns: u64, terrain: &Terrain) -> SceneUpdate {
    let mut e = entity(ns, WORLD_FRAME, "centerline");
    e.lines.push(LinePrimitive {
        r#type: line_primitive::Type::LineStrip as i32,
        pose: Some(pose([0.0; 3], [0.0, 0.0, 0.0, 1.0])),
        thickness: 0.02,
        scale_invariant: false,
        points: terrain
            .centerline()
            .points()
            .iter()
            .map(|p| Point3 {
                x: p[0] as f64,
                y: p[1] as f64,
                z: p[2] as f64 + 0.02,
            })
            .collect(),
        color: rgba(0.15, 0.45, 0.95, 1.0),
        colors: vec![],
        indices: vec![],
    });
    SceneUpdate {
        deletions: vec![],
        entities: vec![e],
    }
}
