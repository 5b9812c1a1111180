//! Pre-generated terrains: every (type, level, variant) the run can draw, built once and shared
//! by all envs (geometry for height queries, collider shapes for the simulator).

use crate::cfg::EnvCfg;
use crate::error::EnvError;
use stairdog_sim::TerrainShapes;
use stairdog_terrain::{LevelSpec, Terrain, TerrainKind, generate};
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
        Self::build(cfg, &[kind], &[spec], variants, seed)
    }

    fn build(
        cfg: &EnvCfg,
        kinds: &[TerrainKind],
        levels: &[LevelSpec],
        variants: usize,
        seed: u64,
    ) -> Result<Self, EnvError> {
        let mut slots = Vec::with_capacity(kinds.len());
        for (ki, &kind) in kinds.iter().enumerate() {
            let mut per_level = Vec::with_capacity(levels.len());
            for (li, &spec) in levels.iter().enumerate() {
                let mut per_variant = Vec::with_capacity(variants);
                for v in 0..variants {
                    let s = seed_for(seed, ki, li, v);
                    let terrain = generate(kind, spec, &cfg.terrain, s)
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

/// A distinct, reproducible seed per (run seed, kind, level, variant).
fn seed_for(seed: u64, kind: usize, level: usize, variant: usize) -> u64 {
    let mut h = seed ^ 0x9E37_79B9_7F4A_7C15;
    for x in [kind as u64, level as u64, variant as u64] {
        h = (h ^ x).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        h ^= h >> 31;
    }
    h
}
