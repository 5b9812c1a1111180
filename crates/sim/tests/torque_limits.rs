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

/// The mass-matrix implicit laws report the torque they applied, the law at the end of the
/// step: where the explicit law was inside the limits at the start of the step, the implicit
/// one ends outside them when the step changed the joint speed a lot (an impact: `(kd + kp dt)`
/// times the change). In this violent trot that happens to about 0.2 % of the torques, by up
/// to 18 N m (26 with the midpoint spring): the switch does not enforce the DC-motor curve
/// through impacts (docs/perf.md).
#[test]
fn mass_matrix_pd_torque_passes_its_limit_rarely() {
    for pd_mode in [PdMode::ImplicitSpring, PdMode::ImplicitMidpoint] {
        let past = std::cell::Cell::new(0usize);
        let excess = violent_trot(pd_mode, |_, tau, [lo, hi]| {
            past.set(past.get() + (tau < lo - 0.5 || tau > hi + 0.5) as usize);
        });
        let share = past.get() as f32 / (3000 * NUM_JOINTS) as f32;
        eprintln!("{pd_mode:?}: {excess} N m at most past a limit, {share} of torques > 0.5 N m");
        assert!(excess < 40.0, "{pd_mode:?}: {excess} N m past a limit");
        assert!(share < 0.01, "{pd_mode:?}: {share}");
    }
}

fn torque_stays_within_limits(pd_mode: PdMode) {
    let excess = violent_trot(pd_mode, |j, tau, [lo, hi]| {
        assert!(
            lo <= tau && tau <= hi,
            "joint {j}: {tau} outside [{lo}, {hi}]"
        );
    });
    assert_eq!(excess, 0.0);
}

/// Runs the violent trot under `pd_mode`, calling `check(joint, tau, limits)` on every torque,
/// and returns the largest excess of a torque over its limits, N m. Asserts the limits are
/// reached often, at speed too, and that no torque passes the effort limit or the DC curve by
/// more than that excess.
fn violent_trot(pd_mode: PdMode, check: impl Fn(usize, f32, [f32; 2])) -> f32 {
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
    let (mut at_limit, mut fast, mut excess) = (0, 0, 0.0f32);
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
            check(j, tau[j], [lo, hi]);
            let past = (lo - tau[j]).max(tau[j] - hi).max(0.0);
            excess = excess.max(past);
            assert!(tau[j].abs() <= model.effort_limits()[j] + past);
            assert!(
                tau[j].abs()
                    <= cfg.torque_saturation_nm
                        * (1.0 + qd_before[j].abs() / cfg.velocity_limit_rad_s)
                        + past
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
    excess
}
