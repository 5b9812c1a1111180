//! What ends an episode, and what is recorded about it.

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
}

impl EpisodeAccum {
    /// Start a new episode with `n_terms` reward terms, base starting at height `z`.
    pub fn reset(&mut self, n_terms: usize, z: f32) {
        self.steps = 0;
        self.reached = false;
        self.speed_sum = 0.0;
        self.abs_power_sum = 0.0;
        self.start_z = z;
        self.term_sums.clear();
        self.term_sums.resize(n_terms, 0.0);
    }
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
    /// Weighted reward sums per active term.
    pub term_sums: Vec<f32>,
}
