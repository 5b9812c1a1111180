//! A candidate's fidelity numbers against the reference's, each judged against a tolerance.

use super::{Fidelity, GaitRun, Stance, WorldGait, mean_std};
use crate::model::LinkGroup;

/// How far a candidate may stray from the reference settings. The defaults are the project's
/// fidelity bar (reasons in docs/perf.md, "Physics rate and fidelity").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Standing base height, difference from the reference, metres. Default 0.005.
    pub stand_height_m: f32,
    /// Foot penetration while standing, candidate's maximum, metres. Default 0.003.
    pub stand_penetration_m: f32,
    /// Foot slip (and base drift) while standing, candidate's maximum, m/s. Default 0.005.
    pub stand_slip_m_s: f32,
    /// Gait ensemble mean forward and lateral speeds, difference, m/s. Default 0.03.
    pub gait_speed_m_s: f32,
    /// Gait ensemble mean yaw rate, difference, rad/s. Default 0.05.
    pub gait_yaw_rate_rad_s: f32,
    /// Gait ensemble mean base height, difference, metres. Default 0.005.
    pub gait_height_m: f32,
    /// Gait ensemble mean motor power `sum |tau qd|`, difference relative to the reference.
    /// Default 0.10.
    pub gait_power_rel: f32,
    /// Gait ensemble mean stance-foot slip speed, difference, m/s. Default 0.01.
    pub gait_slip_m_s: f32,
    /// Mean penetration of the feet in contact during the gaits, difference, metres. Default
    /// 0.001.
    pub gait_stance_penetration_m: f32,
    /// Deepest foot penetration of a gait run (mean over the worlds), candidate's excess over
    /// the reference's, metres. Default 0.003.
    pub gait_extra_penetration_m: f32,
    /// Calf step response in the air, largest distance from the reference's, rad. Default
    /// 0.03 (a tenth of the 0.3 rad step).
    pub step_deviation_rad: f32,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            stand_height_m: 0.005,
            stand_penetration_m: 0.003,
            stand_slip_m_s: 0.005,
            gait_speed_m_s: 0.03,
            gait_yaw_rate_rad_s: 0.05,
            gait_height_m: 0.005,
            gait_power_rel: 0.10,
            gait_slip_m_s: 0.01,
            gait_stance_penetration_m: 0.001,
            gait_extra_penetration_m: 0.003,
            step_deviation_rad: 0.03,
        }
    }
}

/// What a check demands of the candidate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Limit {
    /// `|candidate - reference| <= tol`.
    Diff(f32),
    /// `|candidate - reference| <= tol * |reference|`.
    RelDiff(f32),
    /// `candidate <= tol`.
    AtMost(f32),
    /// `candidate <= reference + tol`.
    AtMostAbove(f32),
    /// Reported only: no judgement (e.g. pointwise distance between chaotic trajectories).
    Info,
}

/// One measure of a comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// What is measured, e.g. `"trot flat: forward speed"`.
    pub name: String,
    /// Unit of the values, e.g. `"m/s"`.
    pub unit: &'static str,
    /// The reference's value.
    pub reference: f32,
    /// The candidate's value.
    pub candidate: f32,
    /// For ensemble means: the standard error of the difference, from the spread of the
    /// world-by-world differences (same start, same phase). It measures how much of the
    /// difference the gait's sensitivity to small changes explains; a bar is only meaningful
    /// well above it.
    pub noise: Option<f32>,
    /// The demand.
    pub limit: Limit,
}

impl Check {
    /// Whether the candidate meets the limit (always true for [`Limit::Info`]; false for a
    /// non-finite candidate value).
    pub fn pass(&self) -> bool {
        let (c, r) = (self.candidate, self.reference);
        match self.limit {
            Limit::Diff(tol) => (c - r).abs() <= tol,
            Limit::RelDiff(tol) => (c - r).abs() <= tol * r.abs(),
            Limit::AtMost(tol) => c <= tol,
            Limit::AtMostAbove(tol) => c <= r + tol,
            Limit::Info => true,
        }
    }

    fn new(name: String, unit: &'static str, reference: f32, candidate: f32, limit: Limit) -> Self {
        Check {
            name,
            unit,
            reference,
            candidate,
            noise: None,
            limit,
        }
    }
}

/// Every fidelity measure of `candidate` against `reference` (both from
/// [`measure`](super::measure)).
pub fn compare(candidate: &Fidelity, reference: &Fidelity, tol: &Tolerances) -> Vec<Check> {
    let mut out = Vec::new();
    stance_checks(
        &mut out,
        "stand flat",
        &candidate.stand_flat,
        &reference.stand_flat,
        tol,
    );
    stance_checks(
        &mut out,
        "stand stairs",
        &candidate.stand_stairs,
        &reference.stand_stairs,
        tol,
    );
    gait_checks(
        &mut out,
        "trot flat",
        &candidate.trot_flat,
        &reference.trot_flat,
        tol,
    );
    gait_checks(
        &mut out,
        "march stairs",
        &candidate.march_stairs,
        &reference.march_stairs,
        tol,
    );
    let (c, r) = (&candidate.calf_step, &reference.calf_step);
    let name = |what: &str| format!("calf step: {what}");
    out.push(Check::new(
        name("deviation from reference"),
        "rad",
        0.0,
        if c.non_finite {
            f32::NAN
        } else {
            c.max_deviation_rad(r)
        },
        Limit::AtMost(tol.step_deviation_rad),
    ));
    out.push(Check::new(
        name("overshoot"),
        "rad",
        r.overshoot_rad,
        c.overshoot_rad,
        Limit::Info,
    ));
    out.push(Check::new(
        name("velocity reversals"),
        "",
        r.velocity_reversals as f32,
        c.velocity_reversals as f32,
        Limit::Info,
    ));
    out.push(Check::new(
        name("PD damping number kd dt m"),
        "",
        r.damping_number,
        c.damping_number,
        Limit::Info,
    ));
    out.push(Check::new(
        name("PD stability number (kd dt + kp dt^2/2) m"),
        "",
        r.stability_number,
        c.stability_number,
        // Explicit PD diverges at 2.
        Limit::AtMost(2.0),
    ));
    out
}

fn stance_checks(out: &mut Vec<Check>, scene: &str, c: &Stance, r: &Stance, tol: &Tolerances) {
    let name = |what: &str| format!("{scene}: {what}");
    out.push(Check::new(
        name("base height"),
        "m",
        r.base_height_m,
        c.base_height_m,
        Limit::Diff(tol.stand_height_m),
    ));
    out.push(Check::new(
        name("max foot penetration"),
        "m",
        r.max_penetration_m,
        c.max_penetration_m,
        Limit::AtMost(tol.stand_penetration_m),
    ));
    out.push(Check::new(
        name("foot slip"),
        "m/s",
        r.slip_m_s,
        c.slip_m_s,
        Limit::AtMost(tol.stand_slip_m_s),
    ));
    out.push(Check::new(
        name("base drift"),
        "m/s",
        r.base_drift_m_s,
        c.base_drift_m_s,
        Limit::AtMost(tol.stand_slip_m_s),
    ));
    out.push(Check::new(
        name("only feet touch"),
        "",
        r.feet_only as u8 as f32,
        c.feet_only as u8 as f32,
        Limit::Diff(0.0),
    ));
}

fn gait_checks(out: &mut Vec<Check>, scene: &str, c: &GaitRun, r: &GaitRun, tol: &Tolerances) {
    let name = |what: &str| format!("{scene}: {what}");
    let mut mean = |what: &str, unit, f: fn(&WorldGait) -> f32, limit| {
        let mut check = Check::new(
            name(what),
            unit,
            ensemble_mean(r, f),
            ensemble_mean(c, f),
            limit,
        );
        check.noise = Some(paired_noise(c, r, f));
        out.push(check);
    };
    let speed = Limit::Diff(tol.gait_speed_m_s);
    mean("forward speed", "m/s", |w| w.forward_m_s, speed);
    mean("lateral speed", "m/s", |w| w.lateral_m_s, speed);
    let yaw = Limit::Diff(tol.gait_yaw_rate_rad_s);
    mean("yaw rate", "rad/s", |w| w.yaw_rate_rad_s, yaw);
    mean(
        "base height",
        "m",
        |w| w.height_m,
        Limit::Diff(tol.gait_height_m),
    );
    let power = Limit::RelDiff(tol.gait_power_rel);
    mean("motor power, abs(tau qd)", "W", |w| w.abs_power_w, power);
    let slip = Limit::Diff(tol.gait_slip_m_s);
    mean("stance foot slip", "m/s", |w| w.stance_slip_m_s, slip);
    let depth = Limit::Diff(tol.gait_stance_penetration_m);
    mean(
        "stance foot penetration",
        "m",
        |w| w.stance_penetration_m,
        depth,
    );
    // The deepest overlap of a whole run is one extreme sample, and moves by millimetres when
    // anything perturbs the run: the bar applies to the mean over worlds of each one's deepest.
    let extra = Limit::AtMostAbove(tol.gait_extra_penetration_m);
    mean(
        "deepest foot penetration, world mean",
        "m",
        |w| w.max_penetration_m,
        extra,
    );
    out.push(Check::new(
        name("deepest foot penetration, all worlds"),
        "m",
        r.max_penetration_m,
        c.max_penetration_m,
        Limit::Info,
    ));
    let count = |n: usize| n as f32;
    out.push(Check::new(
        name("worlds fallen"),
        "",
        count(r.fallen),
        count(c.fallen),
        Limit::AtMostAbove(0.0),
    ));
    out.push(Check::new(
        name("worlds non-finite"),
        "",
        count(r.non_finite),
        count(c.non_finite),
        Limit::AtMost(0.0),
    ));
    out.push(Check::new(
        name("worlds whose head touched"),
        "",
        count(r.head_touched),
        count(c.head_touched),
        Limit::Info,
    ));
    for g in [LinkGroup::Hip, LinkGroup::Thigh, LinkGroup::Calf] {
        out.push(Check::new(
            name(&format!("{g:?} contact, share of steps").to_lowercase()),
            "",
            r.contact_share[g.index()],
            c.contact_share[g.index()],
            Limit::Info,
        ));
    }
    let (rms, max) = trajectory_deviation(c, r);
    out.push(Check::new(
        name("base xy deviation, RMS"),
        "m",
        0.0,
        rms,
        Limit::Info,
    ));
    out.push(Check::new(
        name("base xy deviation, max"),
        "m",
        0.0,
        max,
        Limit::Info,
    ));
}

/// Mean of `f` over the worlds of `run` that stayed finite.
fn ensemble_mean(run: &GaitRun, f: fn(&WorldGait) -> f32) -> f32 {
    let v: Vec<f32> = run.worlds.iter().filter(|w| !w.non_finite).map(f).collect();
    mean_std(&v).0
}

/// Standard error of the mean world-by-world difference of `f` (NaN if a world went
/// non-finite in either run).
fn paired_noise(c: &GaitRun, r: &GaitRun, f: fn(&WorldGait) -> f32) -> f32 {
    let d: Vec<f32> = c
        .worlds
        .iter()
        .zip(&r.worlds)
        .map(|(a, b)| f(a) - f(b))
        .collect();
    mean_std(&d).1 / (d.len() as f32).sqrt()
}

/// RMS (over worlds and samples) and largest horizontal distance between the candidate's and
/// the reference's base positions, world by world, sample by sample, metres.
fn trajectory_deviation(c: &GaitRun, r: &GaitRun) -> (f32, f32) {
    let (mut sq, mut n, mut max) = (0.0f64, 0usize, 0.0f32);
    for (wc, wr) in c.worlds.iter().zip(&r.worlds) {
        for (a, b) in wc.trajectory.iter().zip(&wr.trajectory) {
            let d = (a[0] - b[0]).hypot(a[1] - b[1]);
            sq += (d as f64).powi(2);
            n += 1;
            max = max.max(d);
        }
    }
    if n == 0 {
        return (f32::NAN, f32::NAN);
    }
    ((sq / n as f64).sqrt() as f32, max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(reference: f32, candidate: f32, limit: Limit) -> bool {
        Check::new("x".into(), "", reference, candidate, limit).pass()
    }

    #[test]
    fn limits_judge_the_candidate() {
        assert!(check(1.0, 1.004, Limit::Diff(0.005)) && !check(1.0, 0.994, Limit::Diff(0.005)));
        assert!(check(50.0, 54.0, Limit::RelDiff(0.1)) && !check(50.0, 44.0, Limit::RelDiff(0.1)));
        assert!(
            check(9.0, 0.002, Limit::AtMost(0.003)) && !check(0.0, 0.004, Limit::AtMost(0.003))
        );
        // Only deeper than the reference counts against a candidate.
        assert!(check(0.01, 0.0, Limit::AtMostAbove(0.003)));
        assert!(!check(0.01, 0.0131, Limit::AtMostAbove(0.003)));
        assert!(check(0.0, 1e9, Limit::Info));
    }

    #[test]
    fn a_non_finite_candidate_fails_every_bar() {
        for limit in [
            Limit::Diff(1.0),
            Limit::RelDiff(1.0),
            Limit::AtMost(1.0),
            Limit::AtMostAbove(1.0),
        ] {
            assert!(!check(0.5, f32::NAN, limit), "{limit:?}");
        }
    }
}
