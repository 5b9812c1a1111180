//! Pins the fidelity bar for physics settings (issue 7): the reference settings (5 ms x 4)
//! measure the same on every run and meet the physical bounds on their own; a finer step
//! (4 ms x 5) stays within every tolerance of `fidelity::Tolerances`, so the bar is not
//! tighter than the discretisation it guards; and explicit PD chatters at 10 ms exactly where
//! its damping number says it must. The cheaper rates' numbers against the bar are recorded
//! in docs/perf.md ("Physics rate and fidelity"): neither 10 ms x 2 nor 6.67 ms x 3 meets it.

use std::sync::{Arc, OnceLock};

use stairdog_sim::fidelity::{self, Fidelity, StanceScenario, StepResponse, Tolerances};
use stairdog_sim::{PdMode, RobotModel, SimCfg};

fn model() -> Arc<RobotModel> {
    RobotModel::go2().unwrap()
}

/// The reference run, shared by the tests of this file.
fn reference() -> &'static Fidelity {
    static REF: OnceLock<Fidelity> = OnceLock::new();
    REF.get_or_init(|| fidelity::measure(&model(), &fidelity::reference_cfg()).unwrap())
}

/// `decimation` physics steps per 20 ms control step, otherwise the reference settings.
fn rate(decimation: u32) -> SimCfg {
    SimCfg {
        dt_s: fidelity::CONTROL_DT_S / decimation as f32,
        decimation,
        ..fidelity::reference_cfg()
    }
}

#[test]
fn reference_measures_are_bit_identical_run_to_run() {
    let again = fidelity::measure(&model(), &fidelity::reference_cfg()).unwrap();
    assert_eq!(&again, reference());
}

/// What the reference must show on its own: a standing Go2 (about 0.28 m base height on the
/// soft kp 25 stance) whose feet, and only feet, sink less than 3 mm into the ground and creep
/// less than 5 mm/s; gaits that keep every world up and finite; a calf that follows a 0.3 rad
/// step without chattering.
#[test]
fn reference_stands_and_walks_within_physical_bounds() {
    let r = reference();
    for (scene, s) in [("flat", &r.stand_flat), ("stairs", &r.stand_stairs)] {
        assert!(!s.non_finite && s.feet_only, "{scene}: {s:?}");
        assert!((0.25..0.33).contains(&s.base_height_m), "{scene}: {s:?}");
        assert!(s.max_penetration_m < 0.003, "{scene}: {s:?}");
        assert!(
            s.slip_m_s < 0.005 && s.base_drift_m_s < 0.005,
            "{scene}: {s:?}"
        );
    }
    for (scene, g) in [("trot", &r.trot_flat), ("march", &r.march_stairs)] {
        assert_eq!((g.fallen, g.non_finite), (0, 0), "{scene}");
        // Feet in contact sink about as far as when standing: the load is shared by fewer.
        assert!(
            g.stance_penetration_m.0 < 0.003,
            "{scene}: {:?}",
            g.stance_penetration_m
        );
        assert!(
            (0.18..0.30).contains(&g.height_m.0),
            "{scene}: {:?}",
            g.height_m
        );
        assert_eq!(g.worlds.len(), fidelity::ENSEMBLE);
        // 4 s at 50 Hz.
        assert!(
            g.worlds.iter().all(|w| w.trajectory.len() == 200),
            "{scene}"
        );
    }
    let c = &r.calf_step;
    assert!(!c.non_finite);
    assert!(c.velocity_reversals <= 2, "{c:?}");
    assert!(c.overshoot_rad < 0.03 && c.final_error_rad < 0.01, "{c:?}");
    assert!(c.damping_number < 1.0, "{}", c.damping_number);
}

#[test]
fn a_finer_physics_step_meets_every_tolerance() {
    let finer = fidelity::measure(&model(), &rate(5)).unwrap();
    let checks = fidelity::compare(&finer, reference(), &Tolerances::default());
    let failed: Vec<String> = checks
        .iter()
        .filter(|c| !c.pass())
        .map(|c| format!("{}: {} vs {}", c.name, c.candidate, c.reference))
        .collect();
    assert!(failed.is_empty(), "4 ms x 5 fails: {failed:#?}");
    // Sanity of the comparison itself: the reference against itself has no difference at all.
    for c in fidelity::compare(reference(), reference(), &Tolerances::default()) {
        assert!(c.pass(), "{c:?}");
    }
}

/// The discrete PD law's damping number `kd dt m` grows with the step; above 1 one eigenvalue
/// of the per-step map is negative, so the calf's velocity flips sign at each physics step.
/// At 10 ms (number 1.5) it does, for the whole 0.2 s response; at 6.67 ms (1.0) and below it
/// does not.
#[test]
fn explicit_pd_chatters_at_10_ms_as_its_damping_number_predicts() {
    let model = model();
    let ten = StepResponse::run(&model, &rate(2));
    let r = &reference().calf_step;
    assert!(
        (ten.damping_number - 2.0 * r.damping_number).abs() < 1e-4 * r.damping_number,
        "linear in dt: {} vs {}",
        ten.damping_number,
        r.damping_number
    );
    assert!(
        ten.damping_number > 1.0 && ten.stability_number < 2.0,
        "{ten:?}"
    );
    assert!(!ten.non_finite, "stable, only badly damped");
    assert!(ten.velocity_reversals >= 10, "{ten:?}");
    assert!(ten.overshoot_rad > 0.1, "{ten:?}");
    for decimation in [3, 5, 8] {
        let s = StepResponse::run(&model, &rate(decimation));
        assert!(s.damping_number <= 1.0 + 1e-3, "{decimation}: {s:?}");
        assert!(s.velocity_reversals <= 2, "{decimation}: {s:?}");
        assert!(s.max_deviation_rad(r) < 0.03, "{decimation}: {s:?}");
    }
}

/// `rate`, with the PD law of `pd_mode` and `pgs` PGS iterations.
fn implicit(decimation: u32, pd_mode: PdMode, pgs: usize) -> SimCfg {
    SimCfg {
        pd_mode,
        pgs_iterations: pgs,
        ..rate(decimation)
    }
}

/// Either implicit PD law follows the calf step at 10 ms without the explicit law's chatter:
/// one velocity reversal at most, little overshoot, at rest on the target by 0.2 s. (Not
/// within the 0.03 rad bar of the explicit reference: about 0.05, as at 5 ms, because the
/// implicit law is a different discretisation, not because of the step; docs/perf.md.)
#[test]
fn implicit_pd_does_not_chatter_at_10_ms() {
    let model = model();
    for (pd_mode, pgs) in [(PdMode::Implicit, 1), (PdMode::ImplicitSpring, 1)] {
        let s = StepResponse::run(&model, &implicit(2, pd_mode, pgs));
        assert!(!s.non_finite, "{pd_mode:?}");
        assert!(s.velocity_reversals <= 2, "{pd_mode:?}: {s:?}");
        assert!(s.overshoot_rad < 0.03, "{pd_mode:?}: {s:?}");
        assert!(s.final_error_rad < 0.01, "{pd_mode:?}: {s:?}");
        assert!(
            s.max_deviation_rad(&reference().calf_step) < 0.08,
            "{pd_mode:?}"
        );
    }
}

/// Standing at 10 ms: the mass-matrix implicit PD, and the motor PD given 4 PGS iterations,
/// hold the default pose within the stance bars on height, penetration, slip and contacts
/// (flat ground and stairs). With one PGS iteration the motors sag: a motor solved once
/// against its joint's free-floating `diag(M^-1)` before the contacts expects the joint to
/// move under its own impulse, which the feet then stop, so it delivers about
/// `1 / (1 + dt (kp dt + kd) m)` of the static PD torque.
#[test]
fn implicit_pd_holds_the_standing_pose_at_10_ms() {
    let model = model();
    let tol = Tolerances::default();
    let r = reference();
    for (pd_mode, pgs) in [(PdMode::ImplicitSpring, 1), (PdMode::Implicit, 4)] {
        let cfg = implicit(2, pd_mode, pgs);
        for (scene, sc, rs) in [
            ("flat", StanceScenario::Flat, &r.stand_flat),
            ("stairs", StanceScenario::Stairs, &r.stand_stairs),
        ] {
            let s = sc.run(&model, &cfg).unwrap();
            let what = format!("{pd_mode:?} x{pgs} {scene}: {s:?}");
            assert!(!s.non_finite && s.feet_only, "{what}");
            assert!(
                (s.base_height_m - rs.base_height_m).abs() <= tol.stand_height_m,
                "{what}"
            );
            assert!(s.max_penetration_m <= tol.stand_penetration_m, "{what}");
            assert!(s.slip_m_s <= tol.stand_slip_m_s, "{what}");
            // Base drift: within the bar on the stairs, a little over it on flat ground
            // (6.6 mm/s against the bar's 5) at 10 ms as at 5 ms: see docs/perf.md.
            assert!(s.base_drift_m_s <= 2.0 * tol.stand_slip_m_s, "{what}");
        }
    }
    let sagging = StanceScenario::Flat
        .run(&model, &implicit(2, PdMode::Implicit, 1))
        .unwrap();
    assert!(
        sagging.base_height_m < r.stand_flat.base_height_m - 0.02,
        "{sagging:?}"
    );
}
