//! Pins the terrain interface: every piece kind (cuboid, convex hull, triangle mesh) carries
//! the robot; contacts with `Surface::Wall` pieces are reported as such; changing the terrain
//! keeps the robot's state.

use stairdog_sim::fixtures;
use stairdog_sim::{LinkGroup, ResetState, RobotModel, SimCfg, StepStatus, TerrainShapes, World};
use stairdog_terrain::{ColliderPiece, PieceShape, Pose, Surface};

fn stand_on(pieces: &[ColliderPiece], top_z: f32) -> World {
    let model = RobotModel::go2().unwrap();
    let mut w = World::new(model.clone(), &SimCfg::default());
    w.set_terrain(&TerrainShapes::new(pieces).unwrap());
    let s = fixtures::place_feet(
        &mut w,
        ResetState::standing(&model, [0.0, 0.0, 1.0]),
        |_, _| top_z,
        0.005,
    );
    w.reset(&s);
    for _ in 0..100 {
        assert_eq!(w.step(), StepStatus::Ok);
    }
    w
}

fn assert_standing(w: &World, top_z: f32) {
    let s = w.state();
    assert!(
        s.contact.feet.iter().all(|&f| f) && !s.contact.base,
        "{:?}",
        s.contact
    );
    let h = s.base_pos[2] - top_z;
    assert!((0.25..0.33).contains(&h), "base {h} m above the surface");
}

#[test]
fn convex_hull_floor_carries_the_robot() {
    // A 2 m x 2 m slab as a hull of its 8 corners, top at z = 0.2.
    let points = (0..8)
        .map(|i| {
            [
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { 0.0 } else { 0.2 },
            ]
        })
        .collect();
    let hull = ColliderPiece {
        shape: PieceShape::ConvexHull { points },
        pose: Pose::IDENTITY,
        surface: Surface::Ground,
    };
    assert_standing(&stand_on(&[hull], 0.2), 0.2);
}

#[test]
fn triangle_mesh_floor_carries_the_robot() {
    // A 2 m x 2 m square of two triangles at z = 0.1, turned 30 deg about z.
    let vertices = vec![
        [-1.0, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ];
    let mesh = ColliderPiece {
        shape: PieceShape::TriMesh {
            vertices,
            indices: vec![[0, 1, 2], [0, 2, 3]],
        },
        pose: Pose::from_translation_yaw([0.0, 0.0, 0.1], 0.5),
        surface: Surface::Ground,
    };
    assert_standing(&stand_on(&[mesh], 0.1), 0.1);
}

#[test]
fn touching_a_wall_is_reported() {
    // A wall 6 cm in front of the head.
    let wall = ColliderPiece {
        shape: PieceShape::Cuboid {
            half_extents: [0.05, 1.0, 0.5],
        },
        pose: Pose::from_translation([0.45, 0.0, 0.5]),
        surface: Surface::Wall,
    };
    let mut pieces = fixtures::flat_ground();
    pieces.push(wall);
    let model = RobotModel::go2().unwrap();
    let mut w = World::new(model.clone(), &SimCfg::default());
    w.set_terrain(&TerrainShapes::new(&pieces).unwrap());
    let s = fixtures::place_feet(
        &mut w,
        ResetState::standing(&model, [0.0, 0.0, 1.0]),
        |_, _| 0.0,
        0.005,
    );
    w.reset(&s);
    assert_eq!(w.step(), StepStatus::Ok);
    assert!(
        !w.state().contact.wall && !w.state().contact.head,
        "not yet: {:?}",
        w.state().contact
    );
    // Walk into it: push the base forward.
    w.reset(&ResetState {
        lin_vel_w: [1.0, 0.0, 0.0],
        ..s
    });
    let mut hit = false;
    for _ in 0..25 {
        w.step();
        let c = w.state().contact;
        if c.wall {
            assert!(
                c.any(LinkGroup::Head) || c.base,
                "the wall touched the front of the robot: {c:?}"
            );
            hit = true;
            break;
        }
    }
    assert!(hit, "never reported the wall");
}

#[test]
fn changing_terrain_keeps_the_robot_state() {
    let model = RobotModel::go2().unwrap();
    let mut w = stand_on(&fixtures::flat_ground(), 0.0);
    let before = *w.state();
    let shapes = TerrainShapes::new(&fixtures::TestStairs::default().pieces()).unwrap();
    w.set_terrain(&shapes);
    let after = w.state();
    assert_eq!(
        (after.base_pos, after.base_quat, after.q, after.qd),
        (before.base_pos, before.base_quat, before.q, before.qd)
    );
    assert!(std::sync::Arc::ptr_eq(w.terrain().unwrap(), &shapes));
    assert_eq!(*w.joint_targets(), model.default_pose(), "targets are kept");
    assert_eq!(w.step(), StepStatus::Ok);
}
