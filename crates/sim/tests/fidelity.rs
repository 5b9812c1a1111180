//! Pins the fidelity bar for physics settings (issue 7): the reference settings (5 ms x 4)
//! measure the same on every run and meet the physical bounds on their own; a finer step
//! (4 ms x 5) stays within every tolerance of `fidelity::Tolerances`, so the bar is not
//! tighter than the discretisation it guards; and explicit PD chatters at 10 ms exactly where
//! its damping number says it must. The cheaper rates' numbers against the bar are recorded
//! in docs/perf.md ("Physics rate and fidelity"): neither 10 ms x 2 nor 6.67 ms x 3 meets it.

use std::sync::{Arc, OnceLock};

use stairdog_sim::fidelity::{self, Fidelity, StepResponse, Tolerances};
use stairdog_sim::{RobotModel, SimCfg};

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
