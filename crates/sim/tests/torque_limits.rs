//! Pins the actuator limits: whatever the targets, no joint torque ever leaves the DC-motor
//! range at the joint's speed, nor the URDF effort limit; and the limits are really reached.
//! Under either PD discretisation (the implicit one reports the torque its motors aimed at,
//! clipped at the start-of-step speed).

use stairdog_sim::fixtures::{self, Gait, TestStairs};
use stairdog_sim::{
    NUM_JOINTS, PdMode, ResetState, RobotModel, SimCfg, StepStatus, TerrainShapes, World,
};

#[test]
fn torque_never_exceeds_its_limit() {
    torque_stays_within_limits(PdMode::Explicit);
}

#[test]
fn implicit_pd_torque_never_exceeds_its_limit() {
    torque_stays_within_limits(PdMode::Implicit);
}

fn torque_stays_within_limits(pd_mode: PdMode) {
    let model = RobotModel::go2().unwrap();
    // One physics step per control step, so the state before a step holds the joint speed the
    // torque of that step was clipped at.
    let cfg = SimCfg {
        decimation: 1,
        pd_mode,
        ..SimCfg::default()
    };
    let stairs = TestStairs::default();
    let mut w = World::new(model.clone(), &cfg);
    w.set_terrain(&TerrainShapes::new(&stairs.pieces()).unwrap());
    let start = fixtures::place_feet(
        &mut w,
        ResetState::standing(&model, [0.2, 0.0, 0.4]),
        |x, y| stairs.height_at(x, y),
        0.01,
    );
    w.reset(&start);
    let (mut at_limit, mut fast) = (0, 0);
    for k in 0..3000 {
        let t = k as f32 * cfg.dt_s;
        // A violent trot, with every other half second the targets flung to the joint limits.
        let mut q = Gait::Trot.targets(&model, t);
        if (t * 2.0) as usize % 2 == 1 {
            for (j, (target, limits)) in q.iter_mut().zip(model.joint_limits()).enumerate() {
                *target = limits[(k / 37 + j) % 2];
            }
        }
        let qd_before = w.state().qd;
        w.set_joint_targets(&q);
        assert_eq!(w.step(), StepStatus::Ok);
        let tau = w.state().tau;
        for j in 0..NUM_JOINTS {
            let [lo, hi] = w.actuator().limits(j, qd_before[j]);
            assert!(
                lo <= tau[j] && tau[j] <= hi,
                "joint {j}: {} outside [{lo}, {hi}] at {} rad/s",
                tau[j],
                qd_before[j]
            );
            assert!(tau[j].abs() <= model.effort_limits()[j]);
            assert!(
                tau[j].abs()
                    <= cfg.torque_saturation_nm
                        * (1.0 + qd_before[j].abs() / cfg.velocity_limit_rad_s)
            );
            if tau[j] == lo || tau[j] == hi {
                at_limit += 1;
                fast += (qd_before[j].abs() > 3.0) as usize;
            }
        }
    }
    assert!(
        at_limit > 1000 && fast > 100,
        "{pd_mode:?}: the limits were hardly exercised: {at_limit} clipped, {fast} at speed"
    );
}
