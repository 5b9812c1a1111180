//! Pins the handling of NaN and infinity: a non-finite target, torque, reset state or blown-up
//! physics flags the world (never a panic), the world stays stopped until reset, and in a
//! batch the other worlds carry on unaffected.

use stairdog_sim::fixtures;
use stairdog_sim::{
    NUM_JOINTS, ResetState, RobotModel, SimCfg, StepStatus, TerrainShapes, World, WorldBatch,
};

fn standing_world() -> World {
    let model = RobotModel::go2().unwrap();
    let mut w = World::new(model.clone(), &SimCfg::default());
    w.set_terrain(&TerrainShapes::new(&fixtures::flat_ground()).unwrap());
    w.reset(&ResetState::standing(&model, [0.0, 0.0, 0.34]));
    w
}

#[test]
fn infinite_feedforward_torque_flags_the_world() {
    let mut w = standing_world();
    let before = *w.state();
    let mut ff = [0.0; NUM_JOINTS];
    ff[7] = f32::INFINITY;
    w.set_feedforward_torques(&ff);
    assert_eq!(w.step(), StepStatus::NonFinite);
    let s = w.state();
    assert!(s.non_finite);
    assert_eq!(
        (s.base_pos, s.q),
        (before.base_pos, before.q),
        "the last finite state is kept"
    );
}

#[test]
fn non_finite_reset_state_flags_the_world() {
    let mut w = standing_world();
    let model = w.model().clone();
    let mut s = ResetState::standing(&model, [0.0, 0.0, 0.34]);
    s.base_quat[3] = f32::NAN;
    w.reset(&s);
    assert!(w.state().non_finite);
    assert_eq!(w.step(), StepStatus::NonFinite);
    w.reset(&ResetState::standing(&model, [0.0, 0.0, 0.34]));
    assert_eq!(w.step(), StepStatus::Ok);
}

#[test]
fn exploding_physics_never_panics_and_recovers_on_reset() {
    let model = RobotModel::go2().unwrap();
    for qd in [1e6_f32, 1e12, 1e30, f32::MAX] {
        let mut w = standing_world();
        w.reset(&ResetState {
            qd: [qd; NUM_JOINTS],
            lin_vel_w: [qd, 0.0, -qd],
            ..ResetState::standing(&model, [0.0, 0.0, 0.34])
        });
        let mut flagged = false;
        for _ in 0..50 {
            if w.step() == StepStatus::NonFinite {
                flagged = true;
                break;
            }
        }
        let s = w.state();
        let finite = s
            .base_pos
            .iter()
            .chain(&s.q)
            .chain(&s.qd)
            .all(|v| v.is_finite());
        assert!(flagged || finite, "qd = {qd}: neither flagged nor finite");
        w.reset(&ResetState::standing(&model, [0.0, 0.0, 0.34]));
        assert!(!w.state().non_finite);
        assert_eq!(w.step(), StepStatus::Ok);
    }
}

#[test]
fn a_nan_world_in_a_batch_leaves_the_others_alone() {
    let model = RobotModel::go2().unwrap();
    let run = |poison: bool| {
        let mut batch = WorldBatch::new(model.clone(), &SimCfg::default(), 3, 2).unwrap();
        batch.set_terrain_all(&TerrainShapes::new(&fixtures::flat_ground()).unwrap());
        for i in 0..3 {
            batch.reset(i, &ResetState::standing(&model, [i as f32, 0.0, 0.34]));
        }
        let mut q: Vec<f32> = (0..3).flat_map(|_| model.default_pose()).collect();
        if poison {
            q[12 + 5] = f32::NAN;
        }
        let status = batch.step(&q).to_vec();
        (status, format!("{:?} {:?}", batch.state(0), batch.state(2)))
    };
    let (status, others) = run(true);
    assert_eq!(
        status,
        [StepStatus::Ok, StepStatus::NonFinite, StepStatus::Ok]
    );
    assert_eq!(others, run(false).1, "worlds 0 and 2 are unaffected");
}
