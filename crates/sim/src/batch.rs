//! Many independent worlds, stepped in parallel on a thread pool of their own.

use std::sync::Arc;

use rayon::prelude::*;

use crate::cfg::SimCfg;
use crate::error::SimError;
use crate::model::{NUM_JOINTS, RobotModel};
use crate::state::{ResetState, RobotState, StepStatus};
use crate::terrain_shapes::TerrainShapes;
use crate::world::World;

/// N worlds stepped together with rayon on `threads` threads. Each world is stepped by one
/// thread from start to end and shares nothing mutable with the others, so results are
/// bit-identical whatever the thread count. With one thread the worlds are stepped on the
/// calling thread itself: no pool, no hand-over to a worker at every step.
pub struct WorldBatch {
    worlds: Vec<World>,
    status: Vec<StepStatus>,
    /// `None` for a single thread.
    pool: Option<rayon::ThreadPool>,
}

impl WorldBatch {
    /// `num_worlds` new worlds (see [`World::new`]) and a pool of `threads` threads.
    pub fn new(
        model: Arc<RobotModel>,
        cfg: &SimCfg,
        num_worlds: usize,
        threads: usize,
    ) -> Result<Self, SimError> {
        cfg.validate()?;
        if threads == 0 {
            return Err(SimError::Batch("threads must be at least 1".into()));
        }
        let pool = if threads == 1 {
            None
        } else {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .thread_name(|i| format!("stairdog-sim-{i}"))
                .build()
                .map_err(|e| SimError::Batch(format!("cannot start {threads} threads: {e}")))?;
            Some(pool)
        };
        let new_world = |_| World::new(model.clone(), cfg);
        let worlds = match &pool {
            Some(pool) => pool.install(|| (0..num_worlds).into_par_iter().map(new_world).collect()),
            None => (0..num_worlds).map(new_world).collect(),
        };
        Ok(WorldBatch {
            worlds,
            status: vec![StepStatus::Ok; num_worlds],
            pool,
        })
    }

    /// Number of worlds.
    pub fn len(&self) -> usize {
        self.worlds.len()
    }

    /// Whether there is no world.
    pub fn is_empty(&self) -> bool {
        self.worlds.is_empty()
    }

    /// Number of threads stepping the worlds.
    pub fn num_threads(&self) -> usize {
        self.pool.as_ref().map_or(1, |p| p.current_num_threads())
    }

    /// The worlds.
    pub fn worlds(&self) -> &[World] {
        &self.worlds
    }

    /// The worlds, for per-world resets and terrain changes.
    pub fn worlds_mut(&mut self) -> &mut [World] {
        &mut self.worlds
    }

    /// Gives every world `terrain`.
    pub fn set_terrain_all(&mut self, terrain: &Arc<TerrainShapes>) {
        self.for_each(&[], |w, _, _| w.set_terrain(terrain));
    }

    /// Resets world `i` (see [`World::reset`]).
    pub fn reset(&mut self, i: usize, s: &ResetState) {
        self.worlds[i].reset(s);
        self.status[i] = if self.worlds[i].state().non_finite {
            StepStatus::NonFinite
        } else {
            StepStatus::Ok
        };
    }

    /// Sets the joint targets of every world (`targets` holds 12 per world, world after world)
    /// and steps them all by one control step. Returns each world's status.
    ///
    /// # Panics
    /// If `targets.len() != 12 * self.len()`.
    pub fn step(&mut self, targets: &[f32]) -> &[StepStatus] {
        assert_eq!(
            targets.len(),
            NUM_JOINTS * self.worlds.len(),
            "WorldBatch::step needs 12 targets per world"
        );
        self.for_each(targets, |world, q, status| {
            world.set_joint_targets(q.try_into().expect("chunks of 12"));
            *status = world.step();
        });
        &self.status
    }

    /// The status each world returned from the last step (or reset).
    pub fn status(&self) -> &[StepStatus] {
        &self.status
    }

    /// The state of world `i`.
    pub fn state(&self, i: usize) -> &RobotState {
        self.worlds[i].state()
    }

    /// The states of all worlds, in order.
    pub fn states(&self) -> impl Iterator<Item = &RobotState> {
        self.worlds.iter().map(World::state)
    }

    /// Runs `f` on every world with its 12 targets (empty if `targets` is) and its status, on
    /// the pool or, for one thread, right here.
    fn for_each(
        &mut self,
        targets: &[f32],
        f: impl Fn(&mut World, &[f32], &mut StepStatus) + Sync,
    ) {
        let chunk = if targets.is_empty() { 0 } else { NUM_JOINTS };
        let target = |i: usize| &targets[i * chunk..(i + 1) * chunk];
        let (worlds, status) = (&mut self.worlds, &mut self.status);
        match &self.pool {
            Some(pool) => pool.install(|| {
                worlds
                    .par_iter_mut()
                    .zip(status.par_iter_mut())
                    .enumerate()
                    .for_each(|(i, (w, s))| f(w, target(i), s))
            }),
            None => worlds
                .iter_mut()
                .zip(status.iter_mut())
                .enumerate()
                .for_each(|(i, (w, s))| f(w, target(i), s)),
        }
    }
}
