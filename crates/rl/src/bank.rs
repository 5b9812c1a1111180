//! Pre-generated terrains: every (type, level, variant) the run can draw, built once and shared
//! by all envs (geometry for height queries, collider shapes for the simulator).

use crate::cfg::EnvCfg;
use crate::error::EnvError;
use stairdog_sim::TerrainShapes;
use stairdog_terrain::{LevelSpec, Terrain, TerrainCfg, TerrainKind, TurnChoice, generate};
use std::sync::Arc;

/// One terrain instance: its geometry and its simulator shapes.
pub struct TerrainSlot {
    /// Geometry, heights, centerline, spawn and goal sampling.
    pub terrain: Terrain,
    /// Collider shapes built from `terrain.pieces`.
    pub shapes: Arc<TerrainShapes>,
    /// Type index in the bank.
    pub kind_index: usize,
    /// Level index in the bank.
    pub level: usize,
}

/// Terrains indexed by `[kind][level][variant]`.
pub struct TerrainBank {
    kinds: Vec<TerrainKind>,
    slots: Vec<Vec<Vec<Arc<TerrainSlot>>>>,
}

impl TerrainBank {
    /// Training bank: every kind of `task.terrains` x `curriculum.num_levels` training levels x
    /// `task.variants_per_level` seeds.
    pub fn training(cfg: &EnvCfg, seed: u64) -> Result<Self, EnvError> {
        let levels: Vec<LevelSpec> = (0..cfg.curriculum.num_levels)
            .map(|level| LevelSpec::Train { level })
            .collect();
        Self::build(
            cfg,
            &cfg.task.terrains,
            &levels,
            cfg.task.variants_per_level,
            seed,
            cfg.task.balance_turns,
        )
    }

    /// Bank of one level per kind (e.g. one test level), `variants` seeds each.
    pub fn single(
        cfg: &EnvCfg,
        kind: TerrainKind,
        spec: LevelSpec,
        variants: usize,
        seed: u64,
    ) -> Result<Self, EnvError> {
        Self::build(cfg, &[kind], &[spec], variants, seed, false)
    }

    fn build(
        cfg: &EnvCfg,
        kinds: &[TerrainKind],
        levels: &[LevelSpec],
        variants: usize,
        seed: u64,
        balance_turns: bool,
    ) -> Result<Self, EnvError> {
        // With balanced turns, even variants are built from the left-turning config and odd ones
        // from the right-turning one.
        let sided = balance_turns.then(|| {
            [
                with_random_turns_as(&cfg.terrain, TurnChoice::Left),
                with_random_turns_as(&cfg.terrain, TurnChoice::Right),
            ]
        });
        let mut slots = Vec::with_capacity(kinds.len());
        for (ki, &kind) in kinds.iter().enumerate() {
            let mut per_level = Vec::with_capacity(levels.len());
            for (li, &spec) in levels.iter().enumerate() {
                let mut per_variant = Vec::with_capacity(variants);
                for v in 0..variants {
                    let s = seed_for(seed, ki, li, v);
                    let tcfg = sided.as_ref().map_or(&cfg.terrain, |c| &c[v % 2]);
                    let terrain = generate(kind, spec, tcfg, s)
                        .map_err(|e| EnvError::Terrain(format!("{kind} {spec:?}: {e}")))?;
                    let shapes = TerrainShapes::new(&terrain.pieces)
                        .map_err(|e| EnvError::Sim(e.to_string()))?;
                    per_variant.push(Arc::new(TerrainSlot {
                        terrain,
                        shapes,
                        kind_index: ki,
                        level: li,
                    }));
                }
                per_level.push(per_variant);
            }
            slots.push(per_level);
        }
        Ok(TerrainBank {
            kinds: kinds.to_vec(),
            slots,
        })
    }

    /// Terrain kinds in bank order.
    pub fn kinds(&self) -> &[TerrainKind] {
        &self.kinds
    }

    /// Number of levels per kind.
    pub fn num_levels(&self) -> usize {
        self.slots.first().map(|l| l.len()).unwrap_or(0)
    }

    /// Number of variants per level.
    pub fn num_variants(&self) -> usize {
        self.slots
            .first()
            .and_then(|l| l.first())
            .map(|v| v.len())
            .unwrap_or(0)
    }

    /// The slot `[kind][level][variant]`.
    pub fn get(&self, kind: usize, level: usize, variant: usize) -> &Arc<TerrainSlot> {
        &self.slots[kind][level][variant]
    }
}

/// `cfg` with every `random` L-shaped and spiral turn (training rows and test rows) fixed to
/// `side`; fixed turns are kept.
fn with_random_turns_as(cfg: &TerrainCfg, side: TurnChoice) -> TerrainCfg {
    let mut c = cfg.clone();
    let fix = |t: &mut TurnChoice| {
        if *t == TurnChoice::Random {
            *t = side;
        }
    };
    fix(&mut c.lshaped.easy.turn);
    fix(&mut c.lshaped.hard.turn);
    c.lshaped.test.iter_mut().for_each(|l| fix(&mut l.turn));
    fix(&mut c.spiral.easy.turn);
    fix(&mut c.spiral.hard.turn);
    c.spiral.test.iter_mut().for_each(|l| fix(&mut l.turn));
    c
}

/// A distinct, reproducible seed per (run seed, kind, level, variant).
fn seed_for(seed: u64, kind: usize, level: usize, variant: usize) -> u64 {
    let mut h = seed ^ 0x9E37_79B9_7F4A_7C15;
    for x in [kind as u64, level as u64, variant as u64] {
        h = (h ^ x).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        h ^= h >> 31;
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use stairdog_terrain::Turn;

    fn turns(bank: &TerrainBank, kind: usize, level: usize) -> Vec<Turn> {
        (0..bank.num_variants())
            .map(|v| bank.get(kind, level, v).terrain.params.turn().unwrap())
            .collect()
    }

    fn cfg(balance: bool) -> EnvCfg {
        let mut cfg = EnvCfg::default();
        cfg.task.terrains = vec![TerrainKind::LShaped, TerrainKind::Spiral];
        cfg.task.balance_turns = balance;
        cfg
    }

    #[test]
    fn balanced_turns_give_every_level_both_senses_half_and_half() {
        let bank = TerrainBank::training(&cfg(true), 0).unwrap();
        for kind in 0..2 {
            for level in 0..bank.num_levels() {
                let t = turns(&bank, kind, level);
                let left = t.iter().filter(|&&x| x == Turn::Left).count();
                assert_eq!(2 * left, t.len(), "kind {kind} level {level}: {t:?}");
            }
        }
    }

    #[test]
    fn seed_drawn_turns_leave_some_level_one_sided_and_balance_changes_only_the_turn() {
        let coin = TerrainBank::training(&cfg(false), 0).unwrap();
        let one_sided = (0..2)
            .flat_map(|k| (0..coin.num_levels()).map(move |l| (k, l)))
            .filter(|&(k, l)| {
                let t = turns(&coin, k, l);
                t.iter().all(|&x| x == t[0])
            })
            .count();
        assert!(one_sided > 0, "seed 0 has no one-sided level to fix");
        let fair = TerrainBank::training(&cfg(true), 0).unwrap();
        for k in 0..2 {
            for l in 0..coin.num_levels() {
                for v in 0..coin.num_variants() {
                    let (a, b) = (
                        &coin.get(k, l, v).terrain.params,
                        &fair.get(k, l, v).terrain.params,
                    );
                    assert_eq!(
                        (a.riser_m, a.tread_m, a.width_m, a.steps),
                        (b.riser_m, b.tread_m, b.width_m, b.steps)
                    );
                }
            }
        }
    }

    #[test]
    fn balanced_turns_refuse_an_odd_variant_count() {
        let mut c = cfg(true);
        c.task.variants_per_level = 3;
        let err = c.validate().unwrap_err().to_string();
        assert!(
            err.contains("task.variants_per_level") && err.contains("balance_turns"),
            "{err}"
        );
    }
}
