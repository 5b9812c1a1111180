//! Pins reproducibility: the same inputs give bit-identical states run after run, with 1 or 2
//! threads in a `WorldBatch`, and after a reset whatever the world did before it.

use std::sync::Arc;

use stairdog_sim::fixtures::{self, Gait, TestStairs};
use stairdog_sim::{
    NUM_JOINTS, ResetState, RobotModel, RobotState, SimCfg, TerrainShapes, World, WorldBatch,
};

/// Debug formatting prints every f32 so that it parses back to the same bits: equal strings
/// are bit-identical states.
fn bits(s: &RobotState) -> String {
    format!("{s:?}")
}

fn stairs() -> (TestStairs, Arc<TerrainShapes>) {
    let stairs = TestStairs::default();
    let shapes = TerrainShapes::new(&stairs.pieces()).unwrap();
    (stairs, shapes)
}

/// World `i` of a test: its own start on or before the stairs.
fn start(w: &mut World, stairs: &TestStairs, i: usize) -> ResetState {
    let model = w.model().clone();
    let s = ResetState::standing(&model, [0.1 + 0.17 * i as f32, 0.05 * i as f32, 0.5]);
    fixtures::place_feet(w, s, |x, y| stairs.height_at(x, y), 0.01)
}

fn targets(model: &RobotModel, i: usize, k: usize) -> [f32; NUM_JOINTS] {
    let gait = if i.is_multiple_of(2) {
        Gait::Trot
    } else {
        Gait::March
    };
    gait.targets(model, 0.02 * k as f32 + 0.1 * i as f32)
}

#[test]
fn two_runs_are_bit_identical() {
    let (stairs, shapes) = stairs();
    let model = RobotModel::go2().unwrap();
    let run = || {
        let mut w = World::new(model.clone(), &SimCfg::default());
        w.set_terrain(&shapes);
        let s = start(&mut w, &stairs, 3);
        w.reset(&s);
        (0..200)
            .map(|k| {
                w.set_joint_targets(&targets(&model, 0, k));
                w.step();
                bits(w.state())
            })
            .collect::<Vec<_>>()
    };
    let (a, b) = (run(), run());
    assert_eq!(a, b);
    assert_ne!(a[10], a[199], "the robot moved");
}

#[test]
fn thread_count_does_not_change_results() {
    let (stairs, shapes) = stairs();
    let model = RobotModel::go2().unwrap();
    let n = 6;
    let run = |threads: usize| {
        let mut batch = WorldBatch::new(model.clone(), &SimCfg::default(), n, threads).unwrap();
        assert_eq!(batch.num_threads(), threads);
        batch.set_terrain_all(&shapes);
        for i in 0..n {
            let s = start(&mut batch.worlds_mut()[i], &stairs, i);
            batch.reset(i, &s);
        }
        let mut trace = Vec::new();
        for k in 0..150 {
            let q: Vec<f32> = (0..n).flat_map(|i| targets(&model, i, k)).collect();
            batch.step(&q);
            trace.extend(batch.states().map(bits));
        }
        trace
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.len(), 6 * 150);
    assert!(one == two, "1 and 2 threads differ");
}

#[test]
fn a_reset_world_evolves_like_a_new_one() {
    let (stairs, shapes) = stairs();
    let model = RobotModel::go2().unwrap();
    let mut used = World::new(model.clone(), &SimCfg::default());
    used.set_terrain(&shapes);
    let s = start(&mut used, &stairs, 2);
    used.reset(&s);
    for k in 0..100 {
        used.set_joint_targets(&targets(&model, 1, k));
        used.step();
    }
    let mut fresh = World::new(model.clone(), &SimCfg::default());
    fresh.set_terrain(&shapes);
    let s = start(&mut fresh, &stairs, 4);
    used.reset(&s);
    fresh.reset(&s);
    for k in 0..100 {
        for w in [&mut used, &mut fresh] {
            w.set_joint_targets(&targets(&model, 0, k));
            w.step();
        }
        assert_eq!(bits(used.state()), bits(fresh.state()), "step {k}");
    }
}
