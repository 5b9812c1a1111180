//! Pins the robot's dynamics against an independent model: Rapier's joint-space inverse mass
//! matrix, and the joint acceleration a one-step torque impulse produces, agree within 1 % with
//! MuJoCo loading the same URDF.
//!
//! Reference values: `tools/mj_inverse_mass.py` (MuJoCo 4.0.1 loading assets/go2/go2.urdf with
//! its own URDF importer, which merges the fixed links itself, base on a free joint, no
//! armature), `diag(M(q)^-1)` for the 12 leg joints, 1/(kg m^2). Rerun it after any change to
//! the URDF's masses, inertias or joint origins and update the tables.

use stairdog_sim::{NUM_JOINTS, ResetState, RobotModel, SimCfg, StepStatus, World};

const DEFAULT_POSE_INV_MASS: [f32; NUM_JOINTS] = [
    82.8184, 71.1038, 297.724, 82.7886, 71.1057, 297.717, 93.5935, 80.9776, 299.118, 93.6351,
    80.983, 299.124,
];
const CROUCH_TWIST: [f32; NUM_JOINTS] = [
    0.3, 1.2, -2.2, -0.2, 0.4, -1.0, 0.0, 1.5, -2.5, 0.25, 0.6, -0.9,
];
const CROUCH_TWIST_INV_MASS: [f32; NUM_JOINTS] = [
    140.136, 90.7445, 236.804, 67.7787, 75.662, 400.761, 193.913, 116.958, 229.278, 66.7863,
    87.9779, 435.655,
];

/// A world with no gravity, no terrain, no PD: only the torques a test sets.
fn free_world(q: [f32; NUM_JOINTS]) -> World {
    let model = RobotModel::go2().unwrap();
    let cfg = SimCfg {
        gravity_m_s2: 0.0,
        kp: 0.0,
        kd: 0.0,
        decimation: 1,
        ..SimCfg::default()
    };
    let mut w = World::new(model.clone(), &cfg);
    w.reset(&ResetState {
        q,
        ..ResetState::standing(&model, [0.0, 0.0, 0.5])
    });
    w
}

fn assert_within_1_percent(got: &[f32; NUM_JOINTS], want: &[f32; NUM_JOINTS], what: &str) {
    for j in 0..NUM_JOINTS {
        let rel = (got[j] - want[j]).abs() / want[j];
        assert!(
            rel < 0.01,
            "{what}, joint {j}: {} vs MuJoCo {} ({:.2} %)",
            got[j],
            want[j],
            100.0 * rel
        );
    }
}

#[test]
fn inverse_mass_diagonal_matches_mujoco() {
    let model = RobotModel::go2().unwrap();
    let got = free_world(model.default_pose()).joint_inverse_inertia();
    assert_within_1_percent(&got, &DEFAULT_POSE_INV_MASS, "default pose");
    let got = free_world(CROUCH_TWIST).joint_inverse_inertia();
    assert_within_1_percent(&got, &CROUCH_TWIST_INV_MASS, "crouch twist");
}

#[test]
fn one_step_torque_impulse_gives_the_expected_joint_acceleration() {
    let model = RobotModel::go2().unwrap();
    let tau_nm = 2.0;
    let mut measured = [0.0; NUM_JOINTS];
    for j in 0..NUM_JOINTS {
        let mut w = free_world(model.default_pose());
        let mut ff = [0.0; NUM_JOINTS];
        ff[j] = tau_nm;
        w.set_feedforward_torques(&ff);
        assert_eq!(w.step(), StepStatus::Ok);
        let s = w.state();
        assert_eq!(s.tau, ff, "the applied torque is the one asked for");
        // From rest, qdd = M^-1 tau; only joint j is pushed, so qdd_j = diag(M^-1)_j tau_j.
        measured[j] = s.qdd[j] / tau_nm;
        let dt = w.cfg().dt_s;
        assert!((s.qd[j] - s.qdd[j] * dt).abs() < 1e-6);
    }
    assert_within_1_percent(&measured, &DEFAULT_POSE_INV_MASS, "measured qdd / tau");
}
