//! Pins the joint position limits: a joint pushed into its limit stops there; with
//! `joint_limits = false` the same torque drives it far beyond.
//!
//! Rapier's multibody limit acts only once a joint is past it (a correction, not a prediction),
//! so a joint held against its limit alternates between the limit and one physics step of
//! travel past it: `tau * diag(M^-1) * dt^2` and a little more, 0.06 rad for 5 N m on a calf.

use stairdog_sim::{NUM_JOINTS, ResetState, RobotModel, SimCfg, StepStatus, World};

/// For each joint in turn, pushed alone by 5 N m towards its upper limit for 1 s (robot
/// floating, no gravity): the largest angle past that limit, and the mean over the last 0.5 s.
fn overshoot(joint_limits: bool) -> Vec<(f32, f32)> {
    let model = RobotModel::go2().unwrap();
    let cfg = SimCfg {
        kp: 0.0,
        kd: 0.5,
        gravity_m_s2: 0.0,
        joint_limits,
        ..SimCfg::default()
    };
    let mut w = World::new(model.clone(), &cfg);
    (0..NUM_JOINTS)
        .map(|j| {
            w.reset(&ResetState::standing(&model, [0.0, 0.0, 1.0]));
            let mut ff = [0.0; NUM_JOINTS];
            ff[j] = 5.0;
            w.set_feedforward_torques(&ff);
            let past: Vec<f32> = (0..50)
                .map(|_| {
                    assert_eq!(w.step(), StepStatus::Ok);
                    w.state().q[j] - model.joint_limits()[j][1]
                })
                .collect();
            let worst = past.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            (worst, past[25..].iter().sum::<f32>() / 25.0)
        })
        .collect()
}

#[test]
fn a_joint_pushed_into_its_limit_stops_there() {
    let held = overshoot(true);
    let free = overshoot(false);
    for j in 0..NUM_JOINTS {
        let ((worst, mean), (free_worst, _)) = (held[j], free[j]);
        assert!(worst < 0.08, "joint {j} passed its limit by {worst} rad");
        assert!(
            (-0.005..0.03).contains(&mean),
            "joint {j} sits {mean} rad from its limit on average"
        );
        assert!(
            free_worst > 0.3,
            "joint {j}: without limits it should go far beyond ({free_worst})"
        );
    }
}
