//! Settings of one evaluation run (the paper's protocol by default).

use serde::Serialize;
use stairdog_terrain::TerrainKind;

/// Test levels per stair type (risers 4 to 14 cm), numbered 1..=6 as in the paper's figures.
pub const NUM_TEST_LEVELS: usize = 6;

/// The stair types the paper evaluates on, in table order.
pub const EVAL_TERRAINS: [TerrainKind; 3] = [
    TerrainKind::Straight,
    TerrainKind::LShaped,
    TerrainKind::Spiral,
];

/// How an evaluation is run. `Default` is the paper's protocol.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EvalCfg {
    /// Stair types to evaluate. Default straight, L-shaped, spiral.
    pub terrains: Vec<TerrainKind>,
    /// Test levels, 1-based (`1..=6`). Default all six.
    pub levels: Vec<usize>,
    /// Episodes per (stair type, level). Default 300.
    pub episodes: usize,
    /// Run seed: fixes terrains, starts and goals (the same for every policy). Default 0.
    pub seed: u64,
    /// Worker threads, 0 = one per core. Results do not depend on it. Default 0.
    pub threads: usize,
    /// Most envs stepped at once per (type, level); each runs a fixed share of the episodes.
    /// Results depend on it (not on `threads`). Default 300.
    pub max_envs: usize,
    /// Terrain instances (seeds) per (type, level), so turn direction and handedness vary.
    /// Default 4.
    pub variants: usize,
    /// Episodes recorded to MCAP per (type, level): the first `record` in episode order.
    /// Default 0 (the command line's default is 1).
    pub record: usize,
    /// Time-out of every episode, s, the same for every policy whatever its training episodes
    /// were (the protocol's 20 s); `None`: each policy's env config decides. Default Some(20.0).
    pub episode_length_s: Option<f32>,
}

impl Default for EvalCfg {
    fn default() -> Self {
        EvalCfg {
            terrains: EVAL_TERRAINS.to_vec(),
            levels: (1..=NUM_TEST_LEVELS).collect(),
            episodes: 300,
            seed: 0,
            threads: 0,
            max_envs: 300,
            variants: 4,
            record: 0,
            episode_length_s: Some(20.0),
        }
    }
}

impl EvalCfg {
    /// Check ranges; the message names the offending setting.
    pub fn validate(&self) -> Result<(), String> {
        if self.terrains.is_empty() {
            return Err("no stair type to evaluate".into());
        }
        if self.levels.is_empty() {
            return Err("no level to evaluate".into());
        }
        if let Some(l) = self
            .levels
            .iter()
            .find(|&&l| !(1..=NUM_TEST_LEVELS).contains(&l))
        {
            return Err(format!(
                "level {l} does not exist: test levels are 1..={NUM_TEST_LEVELS}"
            ));
        }
        if self.episodes == 0 {
            return Err("episodes must be >= 1".into());
        }
        if self.max_envs == 0 {
            return Err("max_envs must be >= 1".into());
        }
        if self.variants == 0 {
            return Err("variants must be >= 1".into());
        }
        if let Some(s) = self.episode_length_s
            && (s.is_nan() || s <= 0.0 || s.is_infinite())
        {
            return Err(format!("episode length {s} s must be a positive number"));
        }
        Ok(())
    }

    /// Envs stepped at once for one (type, level).
    pub fn num_envs(&self) -> usize {
        self.episodes.min(self.max_envs)
    }
}

/// Episodes run by each of `num_envs` envs so that they add up to `episodes`: the first
/// `episodes % num_envs` envs run one more. Episode `j` of env `i` is episode number
/// `sum(shares[..i]) + j` of the (type, level).
pub fn shares(episodes: usize, num_envs: usize) -> Vec<usize> {
    (0..num_envs)
        .map(|i| episodes / num_envs + usize::from(i < episodes % num_envs))
        .collect()
}

/// The seed of one (stair type, level): independent of the policy, so every policy meets the
/// same terrains, starts and goals.
pub fn cell_seed(seed: u64, kind: TerrainKind, level: usize) -> u64 {
    let mut h = seed ^ 0xA076_1D64_78BD_642F;
    for x in [kind as u64 + 1, level as u64] {
        h = (h ^ x).wrapping_mul(0xE703_7ED1_A0B4_28DB);
        h ^= h >> 29;
    }
    h
}

/// Levels written as `1-6`, `3`, `1,3,5` or `2-4,6` -> sorted, distinct levels; the error
/// names the part that is not a level or a range. `eval --levels`, `stairdog.evaluate` and
/// `sim2sim --levels` all read levels through this.
pub fn parse_levels(s: &str) -> Result<Vec<usize>, String> {
    let mut out = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let bad = || format!("`{part}` is not a level or a range like 1-6");
        let (a, b) = match part.split_once('-') {
            Some((a, b)) => (a.trim(), b.trim()),
            None => (part, part),
        };
        let (a, b): (usize, usize) = (a.parse().map_err(|_| bad())?, b.parse().map_err(|_| bad())?);
        if a > b {
            return Err(format!("`{part}` is an empty range"));
        }
        out.extend(a..=b);
    }
    out.sort_unstable();
    out.dedup();
    if out.is_empty() {
        return Err("no levels given".into());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_accept_ranges_lists_and_mixes() {
        assert_eq!(parse_levels("1-6").unwrap(), vec![1, 2, 3, 4, 5, 6]);
        assert_eq!(parse_levels("3").unwrap(), vec![3]);
        assert_eq!(parse_levels("5,1,3,3").unwrap(), vec![1, 3, 5]);
        assert_eq!(parse_levels(" 2 - 4 ,6").unwrap(), vec![2, 3, 4, 6]);
        assert!(
            parse_levels("4-2")
                .unwrap_err()
                .contains("`4-2` is an empty range")
        );
        assert!(
            parse_levels("1,x")
                .unwrap_err()
                .contains("`x` is not a level")
        );
        assert!(parse_levels(" , ").unwrap_err().contains("no levels"));
    }

    #[test]
    fn shares_add_up_and_differ_by_at_most_one() {
        for (n, e) in [(300, 300), (300, 64), (7, 3), (1, 1), (5, 5)] {
            let s = shares(n, e);
            assert_eq!(s.len(), e);
            assert_eq!(s.iter().sum::<usize>(), n);
            assert!(s.iter().max().unwrap() - s.iter().min().unwrap() <= 1);
        }
        assert_eq!(shares(7, 3), vec![3, 2, 2]);
    }

    #[test]
    fn cell_seeds_differ_between_cells() {
        let mut seen = std::collections::HashSet::new();
        for k in EVAL_TERRAINS {
            for l in 1..=6 {
                assert!(seen.insert(cell_seed(0, k, l)));
            }
        }
        assert_ne!(
            cell_seed(0, TerrainKind::Straight, 1),
            cell_seed(1, TerrainKind::Straight, 1)
        );
    }

    #[test]
    fn out_of_range_levels_are_named() {
        let c = EvalCfg {
            levels: vec![0, 3],
            ..EvalCfg::default()
        };
        assert!(c.validate().unwrap_err().contains("level 0"));
        let c = EvalCfg {
            episode_length_s: Some(f32::NAN),
            ..EvalCfg::default()
        };
        assert!(c.validate().unwrap_err().contains("episode length"));
        assert!(EvalCfg::default().validate().is_ok());
    }
}
