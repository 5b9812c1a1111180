//! What ends an episode, and what is recorded about it.

use crate::gait::GaitStats;
use serde::Serialize;

/// Why an episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// Fell: base/head on the terrain, or tilted past the limit.
    Fall,
    /// Ran out of time.
    TimeOut,
    /// Reached the goal and the episode was set to stop there (evaluation).
    Success,
    /// The physics state became non-finite; the env was reset.
    NonFinite,
}

/// Which fall conditions held on the control step that ended an episode in a fall (several
/// can at once), and whether any robot part touched a wall then. All false for other endings.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct FallCause {
    /// The trunk touched the terrain (with `task.terminate_on_base_contact`).
    pub base: bool,
    /// The head touched the terrain (with `task.terminate_on_base_contact`).
    pub head: bool,
    /// The base tilted past `task.max_tilt_rad`.
    pub tilt: bool,
    /// Training only: the base was farther than `task.off_path_fall_m` from the centerline.
    pub off_path: bool,
    /// Some robot part touched a wall piece on that step (a note on the fall, not a cause).
    pub wall: bool,
}

impl FallCause {
    /// Whether any of the four fall conditions holds (the wall flag alone is not a fall).
    pub fn is_fall(&self) -> bool {
        self.base || self.head || self.tilt || self.off_path
    }

    /// The conditions that held, `+`-joined in the order base, head, tilt, off_path, then `wall`
    /// if a wall was touched (`base+tilt`, `head+wall`); empty when none did.
    pub fn label(&self) -> String {
        [
            (self.base, "base"),
            (self.head, "head"),
            (self.tilt, "tilt"),
            (self.off_path, "off_path"),
            (self.wall, "wall"),
        ]
        .into_iter()
        .filter_map(|(on, name)| on.then_some(name))
        .collect::<Vec<_>>()
        .join("+")
    }
}

/// Running sums of one episode, finalised into [`EpisodeStats`].
#[derive(Clone, Debug, Default)]
pub struct EpisodeAccum {
    /// Control steps so far.
    pub steps: u32,
    /// Goal reached at some step (latched).
    pub reached: bool,
    /// Sum over steps of the horizontal base speed, m/s.
    pub speed_sum: f64,
    /// Sum over steps of mean sum|tau*qd| of the step, W.
    pub abs_power_sum: f64,
    /// Base height at the start, m.
    pub start_z: f32,
    /// Per-term weighted reward sums.
    pub term_sums: Vec<f32>,
    /// Gait counts (evaluation only; see `Env::conclude_step`).
    pub gait: GaitStats,
}

impl EpisodeAccum {
    /// Start a new episode with `n_terms` reward terms, base starting at height `z`.
    pub fn reset(&mut self, n_terms: usize, z: f32) {
        self.steps = 0;
        self.reached = false;
        self.speed_sum = 0.0;
        self.abs_power_sum = 0.0;
        self.start_z = z;
        self.gait = GaitStats::default();
        self.term_sums.clear();
        self.term_sums.resize(n_terms, 0.0);
    }

    /// Record one control step: horizontal base speed (m/s), mean sum|tau*qd| (W), whether the
    /// goal region was reached, and the step's weighted reward per term.
    pub fn push(&mut self, speed_mps: f32, abs_power_w: f32, reached: bool, per_term: &[f32]) {
        self.steps += 1;
        self.speed_sum += speed_mps as f64;
        self.abs_power_sum += abs_power_w as f64;
        self.reached |= reached;
        for (s, r) in self.term_sums.iter_mut().zip(per_term) {
            *s += r;
        }
    }

    /// The episode's statistics, given how it ended and the final state.
    pub fn finish(&self, end: EpisodeEnd, dt_s: f32) -> EpisodeStats {
        let steps = self.steps.max(1) as f64;
        let duration_s = self.steps as f32 * dt_s;
        let counts = !matches!(end.reason, EndReason::Fall | EndReason::NonFinite);
        EpisodeStats {
            kind_index: end.kind_index,
            level: end.level,
            reason: end.reason,
            fall: end.fall,
            success: self.reached && counts,
            duration_s,
            mean_speed_mps: (self.speed_sum / steps) as f32,
            climb_rate_mps: if duration_s > 0.0 {
                (end.end_z - self.start_z) / duration_s
            } else {
                0.0
            },
            pos_error_m: end.pos_error_m,
            heading_error_rad: end.heading_error_rad,
            mean_power_w: (self.abs_power_sum / steps) as f32,
            gait: self.gait,
            term_sums: self.term_sums.clone(),
        }
    }
}

/// How and where an episode ended.
#[derive(Clone, Copy, Debug)]
pub struct EpisodeEnd {
    /// Why.
    pub reason: EndReason,
    /// For a fall, which conditions held.
    pub fall: FallCause,
    /// Terrain type index.
    pub kind_index: usize,
    /// Level index.
    pub level: usize,
    /// Final base height, m.
    pub end_z: f32,
    /// Final horizontal distance to the goal, m.
    pub pos_error_m: f32,
    /// Final |yaw error|, rad.
    pub heading_error_rad: f32,
}

/// A finished episode.
#[derive(Clone, Debug, Serialize)]
pub struct EpisodeStats {
    /// Terrain type index (bank order).
    pub kind_index: usize,
    /// Level index.
    pub level: usize,
    /// Why it ended.
    pub reason: EndReason,
    /// For a fall, which conditions held (all false otherwise).
    pub fall: FallCause,
    /// Goal reached (position and yaw) and not ended by a fall.
    pub success: bool,
    /// Duration, s.
    pub duration_s: f32,
    /// Mean horizontal base speed, m/s.
    pub mean_speed_mps: f32,
    /// (final base z - initial base z) / duration, m/s.
    pub climb_rate_mps: f32,
    /// Final horizontal distance to the goal, m.
    pub pos_error_m: f32,
    /// Final |yaw error|, rad.
    pub heading_error_rad: f32,
    /// Mean over the episode of sum |tau * qd|, W.
    pub mean_power_w: f32,
    /// Gait counts over the episode's control steps (counted in evaluation; empty in training,
    /// where nothing reads them).
    pub gait: GaitStats,
    /// Weighted reward sums per active term.
    pub term_sums: Vec<f32>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn end(reason: EndReason, end_z: f32) -> EpisodeEnd {
        EpisodeEnd {
            reason,
            fall: FallCause::default(),
            kind_index: 0,
            level: 2,
            end_z,
            pos_error_m: 0.1,
            heading_error_rad: 0.2,
        }
    }

    #[test]
    fn a_known_climb_gives_its_climb_rate_and_speed() {
        // 100 steps of 20 ms = 2 s, from z = 0.30 to z = 1.10: 0.4 m/s up; speed 0.6 m/s throughout.
        let mut a = EpisodeAccum::default();
        a.reset(1, 0.30);
        for i in 0..100 {
            a.push(0.6, 50.0 + (i % 2) as f32 * 20.0, i == 80, &[0.5]);
        }
        let s = a.finish(end(EndReason::Success, 1.10), 0.02);
        assert!((s.duration_s - 2.0).abs() < 1e-5);
        assert!((s.climb_rate_mps - 0.4).abs() < 1e-5);
        assert!((s.mean_speed_mps - 0.6).abs() < 1e-5);
        assert!((s.mean_power_w - 60.0).abs() < 1e-4);
        assert!((s.term_sums[0] - 50.0).abs() < 1e-3);
        assert!(s.success);
    }

    #[test]
    fn a_wall_touch_alone_is_not_a_fall() {
        let wall = FallCause {
            wall: true,
            ..Default::default()
        };
        assert!(!wall.is_fall());
        for cause in [
            FallCause { base: true, ..wall },
            FallCause {
                head: true,
                ..Default::default()
            },
            FallCause {
                tilt: true,
                ..Default::default()
            },
            FallCause {
                off_path: true,
                ..Default::default()
            },
        ] {
            assert!(cause.is_fall(), "{cause:?}");
        }
    }

    #[test]
    fn a_fall_label_names_every_condition_that_held_in_a_fixed_order() {
        assert_eq!(FallCause::default().label(), "");
        let all = FallCause {
            base: true,
            head: true,
            tilt: true,
            off_path: true,
            wall: true,
        };
        assert_eq!(all.label(), "base+head+tilt+off_path+wall");
        let tilt_wall = FallCause {
            tilt: true,
            wall: true,
            ..Default::default()
        };
        assert_eq!(tilt_wall.label(), "tilt+wall");
    }

    #[test]
    fn a_fall_after_reaching_the_goal_is_not_a_success() {
        let mut a = EpisodeAccum::default();
        a.reset(0, 0.3);
        a.push(0.0, 0.0, true, &[]);
        assert!(!a.finish(end(EndReason::Fall, 0.1), 0.02).success);
        assert!(a.finish(end(EndReason::TimeOut, 0.3), 0.02).success);
        let mut b = EpisodeAccum::default();
        b.reset(0, 0.3);
        b.push(0.0, 0.0, false, &[]);
        assert!(!b.finish(end(EndReason::TimeOut, 0.3), 0.02).success);
    }
}
