//! The paper's six evaluation metrics, aggregated over the episodes of one (stair type, level).
//!
//! Definitions (also in `docs/evaluation.md`):
//! - success rate: fraction of episodes in which the base came within the goal's position and
//!   yaw tolerance without falling (evaluation episodes stop there); 95% Wilson interval;
//! - mean linear velocity: over successful episodes, the time-mean horizontal base speed, m/s;
//! - climb rate: over successful episodes, (final - initial base height) / duration, m/s;
//! - position / heading error: over all episodes, the horizontal distance and |yaw difference|
//!   to the commanded goal at the end of the episode, m / rad;
//! - mean power: over all episodes, the time-mean of sum_j |tau_j * qd_j| of the 12 motors,
//!   averaged over every physics step, W.
//!
//! Beside them, over all episodes' control steps together (step-weighted; `crate::gait`): the
//! duty factor, the diagonal and lateral shares of two-foot support (a trot's diagonal share is
//! near 1, a pace's lateral one), the shares of steps
//! with a calf and with a hip or thigh on the terrain, and the mean base clearance, m.

use crate::episode::{EndReason, EpisodeStats};
use crate::gait::{GaitStats, GaitSummary};
use serde::Serialize;

/// Metrics of one (stair type, level).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LevelMetrics {
    /// Episodes evaluated.
    pub episodes: usize,
    /// Goal-reached success rate in [0, 1].
    pub success_rate: f64,
    /// Lower end of the 95% Wilson score interval.
    pub success_ci_low: f64,
    /// Upper end of the 95% Wilson score interval.
    pub success_ci_high: f64,
    /// Mean linear velocity of successful episodes, m/s (NaN when none succeeded).
    pub mean_lin_vel_mps: f64,
    /// Mean climb rate of successful episodes, m/s (NaN when none succeeded).
    pub climb_rate_mps: f64,
    /// Mean final position error, m.
    pub pos_error_m: f64,
    /// Mean final heading error, rad.
    pub heading_error_rad: f64,
    /// Mean mechanical power, W.
    pub mean_power_w: f64,
    /// Episodes that ended in a fall.
    pub falls: usize,
    /// Episodes that timed out.
    pub timeouts: usize,
    /// The gait figures over all counted episodes' steps together (serialised as six flat
    /// fields, `GaitSummary::COLUMNS`).
    #[serde(flatten)]
    pub gait: GaitSummary,
}

/// 95% Wilson score interval of `k` successes in `n` trials.
pub fn wilson_interval(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.959_963_984_540_054_f64;
    let (nf, p) = (n as f64, k as f64 / n as f64);
    let denom = 1.0 + z * z / nf;
    let centre = (p + z * z / (2.0 * nf)) / denom;
    let half = z * ((p * (1.0 - p) / nf) + z * z / (4.0 * nf * nf)).sqrt() / denom;
    // At k = 0 (k = n) the bound is exactly 0 (1); rounding would leave it a hair off.
    let lo = if k == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if k == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    (lo, hi)
}

fn mean(it: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for x in it {
        s += x;
        n += 1;
    }
    if n == 0 { f64::NAN } else { s / n as f64 }
}

impl LevelMetrics {
    /// Aggregate finished episodes (non-finite resets are not episodes and are skipped).
    pub fn from_episodes(eps: &[EpisodeStats]) -> Self {
        let eps: Vec<&EpisodeStats> = eps
            .iter()
            .filter(|e| e.reason != EndReason::NonFinite)
            .collect();
        let n = eps.len();
        let k = eps.iter().filter(|e| e.success).count();
        let (lo, hi) = wilson_interval(k, n);
        let ok = || eps.iter().filter(|e| e.success);
        let gait = eps
            .iter()
            .fold(GaitStats::default(), |g, e| g.merged(&e.gait));
        LevelMetrics {
            episodes: n,
            success_rate: if n > 0 { k as f64 / n as f64 } else { 0.0 },
            success_ci_low: lo,
            success_ci_high: hi,
            mean_lin_vel_mps: mean(ok().map(|e| e.mean_speed_mps as f64)),
            climb_rate_mps: mean(ok().map(|e| e.climb_rate_mps as f64)),
            pos_error_m: mean(eps.iter().map(|e| e.pos_error_m as f64)),
            heading_error_rad: mean(eps.iter().map(|e| e.heading_error_rad as f64)),
            mean_power_w: mean(eps.iter().map(|e| e.mean_power_w as f64)),
            falls: eps.iter().filter(|e| e.reason == EndReason::Fall).count(),
            timeouts: eps
                .iter()
                .filter(|e| e.reason == EndReason::TimeOut)
                .count(),
            gait: gait.summary(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ep(
        success: bool,
        reason: EndReason,
        speed: f32,
        climb: f32,
        pos: f32,
        power: f32,
    ) -> EpisodeStats {
        EpisodeStats {
            kind_index: 0,
            level: 0,
            reason,
            fall: Default::default(),
            success,
            duration_s: 5.0,
            mean_speed_mps: speed,
            climb_rate_mps: climb,
            pos_error_m: pos,
            heading_error_rad: 0.1,
            mean_power_w: power,
            gait: Default::default(),
            term_sums: vec![],
        }
    }

    #[test]
    fn wilson_interval_matches_reference_values() {
        // 8/10: the textbook Wilson 95% interval is [0.4902, 0.9433].
        let (lo, hi) = wilson_interval(8, 10);
        assert!(
            (lo - 0.4902).abs() < 1e-3 && (hi - 0.9433).abs() < 1e-3,
            "{lo} {hi}"
        );
        // No success: the interval starts exactly at 0 (and contains the rate).
        for n in [3, 7, 300] {
            let (lo, hi) = wilson_interval(0, n);
            assert_eq!(lo, 0.0);
            assert!(hi > 0.0 && hi < 1.0);
        }
        let (lo, hi) = wilson_interval(300, 300);
        // all successes: upper end 1, lower end n / (n + z^2) = 0.98736
        assert!(
            (hi - 1.0).abs() < 1e-12 && (lo - 300.0 / (300.0 + 1.959964f64.powi(2))).abs() < 1e-6,
            "{lo} {hi}"
        );
    }

    #[test]
    fn velocity_and_climb_average_successes_errors_average_all() {
        let eps = vec![
            ep(true, EndReason::Success, 0.8, 0.2, 0.1, 100.0),
            ep(true, EndReason::Success, 0.4, 0.1, 0.2, 50.0),
            ep(false, EndReason::Fall, 2.0, -1.0, 3.0, 150.0),
            ep(false, EndReason::TimeOut, 0.0, 0.0, 1.7, 20.0),
            ep(false, EndReason::NonFinite, 9.0, 9.0, 9.0, 9.0),
        ];
        let m = LevelMetrics::from_episodes(&eps);
        assert_eq!(m.episodes, 4);
        assert!((m.success_rate - 0.5).abs() < 1e-12);
        assert!((m.mean_lin_vel_mps - 0.6).abs() < 1e-6);
        assert!((m.climb_rate_mps - 0.15).abs() < 1e-6);
        assert!((m.pos_error_m - 1.25).abs() < 1e-6);
        assert!((m.mean_power_w - 80.0).abs() < 1e-4);
        assert_eq!((m.falls, m.timeouts), (1, 1));
    }

    #[test]
    fn gait_shares_weigh_every_counted_step_alike_and_skip_non_finite_resets() {
        use crate::gait::GaitSample;
        let with_steps = |n: usize, feet: [bool; 4], reason: EndReason| {
            let mut e = ep(false, reason, 0.0, 0.0, 0.0, 0.0);
            for _ in 0..n {
                e.gait.push(&GaitSample {
                    feet,
                    clearance_m: 0.2,
                    ..Default::default()
                });
            }
            e
        };
        // 30 trot steps and 10 pace steps: the share is 30 / 40, not the episode mean 1/2.
        let eps = vec![
            with_steps(30, [true, false, false, true], EndReason::TimeOut),
            with_steps(10, [true, false, true, false], EndReason::Fall),
            with_steps(50, [false, true, false, true], EndReason::NonFinite),
        ];
        let m = LevelMetrics::from_episodes(&eps);
        let g = m.gait;
        assert!((g.diagonal_support_share - 0.75).abs() < 1e-12);
        assert!((g.lateral_support_share - 0.25).abs() < 1e-12);
        assert!((g.duty_factor - 0.5).abs() < 1e-12);
        assert!((g.base_clearance_m - 0.2).abs() < 1e-6);
        assert_eq!(
            (g.calf_contact_share, g.upper_leg_contact_share),
            (0.0, 0.0)
        );
    }
}
