//! Terrain curriculum (Rudin et al.): promote on success, demote on failure, and past the last
//! level continue on a random level so earlier skills are not forgotten. What counts as a failure
//! is configurable: any missed goal (the paper), a fall, or (Rudin et al.) a fall or an episode
//! that covered too little of the way.

use rand::Rng;
use serde::{Deserialize, Serialize};

/// Curriculum settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CurriculumCfg {
    /// Use the curriculum; when false every episode draws a uniform random level. Default true.
    pub enabled: bool,
    /// Number of training levels. Default 10 (paper).
    pub num_levels: usize,
    /// Envs start on a uniform random level in `0..=max_init_level`. Default 3.
    pub max_init_level: usize,
    /// Demote after an episode that did not reach its goal (paper). When false, demote only
    /// after a fall, or after an episode that closed less than `demote_below_progress` of its
    /// start-to-goal distance. Default true.
    pub demote_on_failure: bool,
    /// With `demote_on_failure = false`: an episode that misses its goal without falling still
    /// demotes when it closed less than this fraction of its start-to-goal distance (Rudin et al.
    /// demote below one half of the way). 0 demotes only falls. Unitless, in [0, 1]. Default 0.
    pub demote_below_progress: f32,
}

impl Default for CurriculumCfg {
    fn default() -> Self {
        CurriculumCfg {
            enabled: true,
            num_levels: 10,
            max_init_level: 3,
            demote_on_failure: true,
            demote_below_progress: 0.0,
        }
    }
}

/// How an episode ended, as far as the curriculum cares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// Reached the goal position with the commanded yaw.
    pub success: bool,
    /// Ended in a fall.
    pub fell: bool,
    /// Fraction of the start-to-goal distance closed by the episode's end: 1 - d_end / d_start
    /// (negative if the robot ended farther away than it started).
    pub progress: f32,
}

impl CurriculumCfg {
    /// The first level of an env.
    pub fn initial_level(&self, rng: &mut impl Rng) -> usize {
        let hi = self.max_init_level.min(self.num_levels - 1);
        if self.enabled {
            rng.random_range(0..=hi)
        } else {
            rng.random_range(0..self.num_levels)
        }
    }

    /// The level after an episode on `level` ended with `outcome`.
    pub fn next_level(&self, level: usize, outcome: Outcome, rng: &mut impl Rng) -> usize {
        if !self.enabled {
            return rng.random_range(0..self.num_levels);
        }
        let last = self.num_levels - 1;
        if outcome.success {
            if level >= last {
                rng.random_range(0..self.num_levels)
            } else {
                level + 1
            }
        } else if outcome.fell
            || self.demote_on_failure
            || outcome.progress < self.demote_below_progress
        {
            level.saturating_sub(1)
        } else {
            level
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    const WIN: Outcome = Outcome {
        success: true,
        fell: false,
        progress: 1.0,
    };
    const LOSE: Outcome = Outcome {
        success: false,
        fell: false,
        progress: 0.3,
    };
    const FALL: Outcome = Outcome {
        success: false,
        fell: true,
        progress: 0.9,
    };
    /// A miss that walked most of the way: under the half-way rule it keeps its level.
    const LOSE_LATE: Outcome = Outcome {
        success: false,
        fell: false,
        progress: 0.8,
    };

    /// The shipped configs' rule (Rudin et al.): a miss demotes only below half the way.
    fn half_way_rule() -> CurriculumCfg {
        CurriculumCfg {
            demote_on_failure: false,
            demote_below_progress: 0.5,
            ..CurriculumCfg::default()
        }
    }

    #[test]
    fn success_promotes_failure_demotes() {
        let c = CurriculumCfg::default();
        let mut r = ChaCha8Rng::seed_from_u64(1);
        assert_eq!(c.next_level(4, WIN, &mut r), 5);
        assert_eq!(c.next_level(4, LOSE, &mut r), 3);
        assert_eq!(c.next_level(0, LOSE, &mut r), 0);
        let keep = CurriculumCfg {
            demote_on_failure: false,
            ..c.clone()
        };
        assert_eq!(keep.next_level(4, LOSE, &mut r), 4);
        assert_eq!(keep.next_level(4, FALL, &mut r), 3);
    }

    #[test]
    fn with_a_progress_bar_only_misses_short_of_it_demote() {
        let c = half_way_rule();
        let mut r = ChaCha8Rng::seed_from_u64(4);
        let miss = |progress| Outcome {
            success: false,
            fell: false,
            progress,
        };
        assert_eq!(c.next_level(4, miss(0.3), &mut r), 3);
        assert_eq!(c.next_level(4, miss(-0.2), &mut r), 3);
        assert_eq!(c.next_level(4, miss(0.5), &mut r), 4);
        assert_eq!(c.next_level(4, miss(0.8), &mut r), 4);
        assert_eq!(
            c.next_level(4, FALL, &mut r),
            3,
            "a fall demotes however far it got"
        );
        assert_eq!(c.next_level(4, WIN, &mut r), 5);
    }

    #[test]
    fn past_the_last_level_goes_to_a_random_level() {
        let c = CurriculumCfg::default();
        let mut r = ChaCha8Rng::seed_from_u64(2);
        let levels: Vec<usize> = (0..200).map(|_| c.next_level(9, WIN, &mut r)).collect();
        assert!(levels.iter().all(|&l| l < 10));
        let distinct: std::collections::BTreeSet<_> = levels.iter().collect();
        assert!(
            distinct.len() >= 8,
            "random re-entry should cover most levels: {distinct:?}"
        );
    }

    /// The long-run mean level of `episodes` episodes of equal length, each ending in `outcome(level)`.
    fn mean_level(c: &CurriculumCfg, episodes: usize, outcome: impl Fn(usize) -> Outcome) -> f64 {
        let mut r = ChaCha8Rng::seed_from_u64(5);
        let mut level = c.initial_level(&mut r);
        let mut sum = 0.0;
        for _ in 0..episodes {
            sum += level as f64;
            level = c.next_level(level, outcome(level), &mut r);
        }
        sum / episodes as f64
    }

    #[test]
    fn a_policy_that_never_misses_averages_level_six() {
        // Re-entry at a random level caps the mean: from a uniform level r the climb visits
        // r..=9, so the mean is sum_l l (l + 1) / sum_l (l + 1) = 330 / 55 = 6.0 of 0..=9.
        let c = half_way_rule();
        let perfect = mean_level(&c, 200_000, |_| WIN);
        assert!(
            (perfect - 6.0).abs() < 0.05,
            "perfect policy's mean level {perfect}"
        );
        // A policy that walks most of the way on the last level but never reaches its goal stays
        // there: it averages higher than the perfect one.
        let stuck = mean_level(&c, 200_000, |l| if l == 9 { LOSE_LATE } else { WIN });
        assert!(stuck > 8.9, "stuck-at-the-top policy's mean level {stuck}");
    }

    #[test]
    fn initial_levels_stay_below_the_cap() {
        let c = CurriculumCfg::default();
        let mut r = ChaCha8Rng::seed_from_u64(3);
        let max = (0..500).map(|_| c.initial_level(&mut r)).max().unwrap();
        assert_eq!(max, 3);
    }
}
