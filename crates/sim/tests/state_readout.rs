//! Pins what `RobotState` means: a reset is read back exactly; body-frame velocities, gravity
//! direction and foot positions equal hand-computed values; the base velocity is that of the
//! base frame origin; qdd, power and torque statistics follow their definitions.

use stairdog_sim::{
    NUM_JOINTS, ResetState, RobotModel, SimCfg, StepStatus, TerrainShapes, World, fixtures,
};

fn quat_axis_angle(axis: [f32; 3], angle: f32) -> [f32; 4] {
    let (s, c) = (angle / 2.0).sin_cos();
    [axis[0] * s, axis[1] * s, axis[2] * s, c]
}

fn close(a: [f32; 3], b: [f32; 3], tol: f32) -> bool {
    (0..3).all(|i| (a[i] - b[i]).abs() < tol)
}

fn world(cfg: &SimCfg) -> World {
    World::new(RobotModel::go2().unwrap(), cfg)
}

#[test]
fn reset_is_read_back_exactly() {
    let mut w = world(&SimCfg::default());
    w.set_terrain(&TerrainShapes::new(&fixtures::flat_ground()).unwrap());
    for _ in 0..20 {
        w.step();
    }
    let s = ResetState {
        base_pos: [1.25, -0.5, 0.61],
        base_quat: quat_axis_angle([0.0, 0.6, 0.8], 0.7),
        lin_vel_w: [0.3, -0.2, 0.1],
        ang_vel_w: [-0.4, 0.25, 1.5],
        q: [
            0.2, 0.9, -1.7, -0.3, 0.5, -1.1, 0.05, 1.3, -2.0, -0.15, 0.7, -1.4,
        ],
        qd: [
            1.0, -2.0, 3.0, -0.5, 0.25, 4.0, 0.0, -1.5, 2.5, 0.75, -3.0, 0.1,
        ],
    };
    w.reset(&s);
    let r = w.state();
    assert_eq!(
        (r.base_pos, r.base_quat, r.lin_vel_w, r.ang_vel_w, r.q, r.qd),
        (s.base_pos, s.base_quat, s.lin_vel_w, s.ang_vel_w, s.q, s.qd)
    );
    assert_eq!(*w.joint_targets(), s.q, "a reset holds the reset pose");
    assert_eq!(
        (r.tau, r.power_w, r.non_finite),
        ([0.0; NUM_JOINTS], 0.0, false)
    );
}

#[test]
fn body_frame_quantities_match_hand_values() {
    let model = RobotModel::go2().unwrap();
    let mut w = world(&SimCfg::default());
    let standing = ResetState::standing(&model, [0.0, 0.0, 1.0]);

    // Yawed 90 deg left: the body x axis is world y, body y is world -x.
    w.reset(&ResetState {
        base_quat: quat_axis_angle([0.0, 0.0, 1.0], std::f32::consts::FRAC_PI_2),
        lin_vel_w: [1.0, 0.0, 0.0],
        ang_vel_w: [0.0, 2.0, 0.0],
        ..standing
    });
    let s = w.state();
    assert!(
        close(s.lin_vel_b, [0.0, -1.0, 0.0], 1e-6),
        "{:?}",
        s.lin_vel_b
    );
    assert!(
        close(s.ang_vel_b, [2.0, 0.0, 0.0], 1e-6),
        "{:?}",
        s.ang_vel_b
    );
    assert!(close(s.gravity_b, [0.0, 0.0, -1.0], 1e-6));

    // Rolled 30 deg (left side up): gravity leans to the body's right, (0, -sin 30, -cos 30).
    w.reset(&ResetState {
        base_quat: quat_axis_angle([1.0, 0.0, 0.0], 30f32.to_radians()),
        ..standing
    });
    assert!(
        close(w.state().gravity_b, [0.0, -0.5, -0.75f32.sqrt()], 1e-6),
        "{:?}",
        w.state().gravity_b
    );

    // Pitched 90 deg nose down: body x is world -z, body z is world x; world z spin is a
    // spin about body -x, and gravity points along body +x.
    w.reset(&ResetState {
        base_quat: quat_axis_angle([0.0, 1.0, 0.0], std::f32::consts::FRAC_PI_2),
        ang_vel_w: [0.0, 0.0, 1.0],
        ..standing
    });
    let s = w.state();
    assert!(
        close(s.ang_vel_b, [-1.0, 0.0, 0.0], 1e-6),
        "{:?}",
        s.ang_vel_b
    );
    assert!(
        close(s.gravity_b, [1.0, 0.0, 0.0], 1e-6),
        "{:?}",
        s.gravity_b
    );
}

#[test]
fn feet_sit_where_the_leg_geometry_puts_them() {
    let model = RobotModel::go2().unwrap();
    let mut w = world(&SimCfg::default());
    // Straight legs: foot = hip offset + thigh y offset + two 0.213 m links down, sphere 2 mm back.
    w.reset(&ResetState {
        q: [0.0; NUM_JOINTS],
        ..ResetState::standing(&model, [1.0, 2.0, 3.0])
    });
    let fl = [1.0 + 0.1934 - 0.002, 2.0 + 0.0465 + 0.0955, 3.0 - 0.426];
    let rr = [1.0 - 0.1934 - 0.002, 2.0 - 0.0465 - 0.0955, 3.0 - 0.426];
    assert!(
        close(w.state().foot_pos[0], fl, 1e-5),
        "{:?}",
        w.state().foot_pos[0]
    );
    assert!(
        close(w.state().foot_pos[3], rr, 1e-5),
        "{:?}",
        w.state().foot_pos[3]
    );
    // Knee folded by -pi/2 on the left front leg: its foot moves forward by 0.213 m and up
    // to the knee's height.
    let mut q = [0.0; NUM_JOINTS];
    q[2] = -std::f32::consts::FRAC_PI_2;
    w.reset(&ResetState {
        q,
        ..ResetState::standing(&model, [0.0; 3])
    });
    let knee_fold = [0.1934 + 0.213, 0.142, -0.213 - 0.002];
    assert!(
        close(w.state().foot_pos[0], knee_fold, 1e-5),
        "{:?}",
        w.state().foot_pos[0]
    );
}

#[test]
fn base_velocity_is_that_of_the_base_origin() {
    let model = RobotModel::go2().unwrap();
    let cfg = SimCfg {
        decimation: 1,
        ..SimCfg::default()
    };
    let mut w = world(&cfg);
    w.reset(&ResetState {
        ang_vel_w: [0.5, -1.0, 2.0],
        lin_vel_w: [0.2, 0.1, 0.0],
        ..ResetState::standing(&model, [0.0, 0.0, 2.0])
    });
    for _ in 0..10 {
        let p0 = w.state().base_pos;
        assert_eq!(w.step(), StepStatus::Ok);
        let s = w.state();
        // Semi-implicit Euler: the origin moves by the new velocity times dt.
        let moved = [0, 1, 2].map(|i| (s.base_pos[i] - p0[i]) / cfg.dt_s);
        assert!(
            close(moved, s.lin_vel_w, 1e-3),
            "{moved:?} vs {:?}",
            s.lin_vel_w
        );
    }
}

#[test]
fn qdd_power_and_torque_statistics_follow_their_definitions() {
    let model = RobotModel::go2().unwrap();
    let cfg = SimCfg {
        decimation: 1,
        ..SimCfg::default()
    };
    let mut w = world(&cfg);
    w.set_terrain(&TerrainShapes::new(&fixtures::flat_ground()).unwrap());
    w.reset(&ResetState::standing(&model, [0.0, 0.0, 0.34]));
    for k in 0..50 {
        let qd0 = w.state().qd;
        w.set_joint_targets(&fixtures::Gait::Trot.targets(&model, k as f32 * cfg.control_dt_s()));
        assert_eq!(w.step(), StepStatus::Ok);
        let s = w.state();
        let power: f32 = (0..NUM_JOINTS).map(|j| s.tau[j] * s.qd[j]).sum();
        let abs_power: f32 = (0..NUM_JOINTS).map(|j| (s.tau[j] * s.qd[j]).abs()).sum();
        let tau_sq: f32 = s.tau.iter().map(|t| t * t).sum();
        assert!((s.power_w - power).abs() <= 1e-4 * abs_power.max(1.0));
        assert!((s.abs_power_w - abs_power).abs() <= 1e-4 * abs_power.max(1.0));
        assert!((s.tau_sq - tau_sq).abs() <= 1e-4 * tau_sq.max(1.0));
        for (j, qd_before) in qd0.iter().enumerate() {
            assert!((s.qdd[j] - (s.qd[j] - qd_before) / cfg.dt_s).abs() < 1e-2);
        }
    }
    assert!(w.state().abs_power_w > 1.0, "the trot does work");
}
