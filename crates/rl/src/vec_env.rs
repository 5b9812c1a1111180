//! Many envs stepped in parallel; observations and rewards written into caller buffers.

use crate::bank::TerrainBank;
use crate::cfg::EnvCfg;
use crate::env::{Env, Mode, PhaseTimes, Shared, StepOut};
use crate::episode::{EndReason, EpisodeStats};
use crate::error::EnvError;
use crate::obs::ObsLayout;
use rayon::prelude::*;
use stairdog_sim::RobotModel;

/// Means over the episodes that ended in one step (or any window), plus curriculum state.
#[derive(Clone, Debug, Default)]
pub struct StepInfo {
    /// Episodes that ended (non-finite resets excluded from the means below).
    pub count: usize,
    /// Mean weighted reward sum per active term.
    pub term_means: Vec<f32>,
    /// Mean episode length, s.
    pub length_s: f32,
    /// Fraction of episodes that reached the goal.
    pub success: f32,
    /// Fraction that fell.
    pub fall: f32,
    /// Fraction that timed out.
    pub timeout: f32,
    /// Fractions that fell with the trunk, the head on the terrain, tilted past the limit (an
    /// episode can count in several), and that fell touching a wall.
    pub fall_base: f32,
    /// See `fall_base`.
    pub fall_head: f32,
    /// See `fall_base`.
    pub fall_tilt: f32,
    /// See `fall_base` (training with `task.off_path_fall_m` only).
    pub fall_off_path: f32,
    /// See `fall_base`.
    pub fall_wall: f32,
    /// Mean level over all envs (after this step's promotions).
    pub mean_level: f32,
    /// Envs per level.
    pub level_hist: Vec<u64>,
    /// Episodes that ended in this step, by the level they were played on (non-finite resets
    /// excluded).
    pub ended_by_level: Vec<u64>,
    /// Of those, the ones that reached the goal.
    pub success_by_level: Vec<u64>,
    /// Of those, the ones that ended in a fall.
    pub fall_by_level: Vec<u64>,
    /// Non-finite resets since creation, all envs.
    pub non_finite_resets: u64,
}

/// A batch of envs with its own thread pool.
pub struct VecEnv {
    shared: Shared,
    envs: Vec<Env>,
    pool: rayon::ThreadPool,
    outs: Vec<StepOut>,
    layout: ObsLayout,
}

impl VecEnv {
    /// `num_envs` training envs spread evenly over `cfg.task.terrains`, on `threads` threads
    /// (0 = all cores). The same (cfg, num_envs, seed) gives the same episodes for any thread count.
    pub fn new(cfg: EnvCfg, num_envs: usize, seed: u64, threads: usize) -> Result<Self, EnvError> {
        cfg.validate()?;
        let bank = TerrainBank::training(&cfg, seed)?;
        Self::with_bank(cfg, bank, Mode::Train, num_envs, seed, threads)
    }

    /// A batch over an explicit terrain bank and mode (evaluation uses one test level).
    pub fn with_bank(
        cfg: EnvCfg,
        bank: TerrainBank,
        mode: Mode,
        num_envs: usize,
        seed: u64,
        threads: usize,
    ) -> Result<Self, EnvError> {
        if num_envs == 0 {
            return Err(EnvError::Config(crate::ConfigError::Invalid(
                "num_envs must be >= 1".into(),
            )));
        }
        let model = RobotModel::go2().map_err(|e| EnvError::Sim(e.to_string()))?;
        let shared = Shared::new(cfg, model, bank, mode)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("stairdog-env-{i}"))
            .build()
            .map_err(|e| EnvError::Sim(format!("thread pool: {e}")))?;
        let n_kinds = shared.bank.kinds().len();
        let envs = pool.install(|| {
            (0..num_envs)
                .into_par_iter()
                .map(|i| Env::new(&shared, i % n_kinds, env_seed(seed, i)))
                .collect::<Vec<_>>()
        });
        Ok(VecEnv {
            outs: vec![StepOut::default(); num_envs],
            shared,
            envs,
            pool,
            layout: ObsLayout::default(),
        })
    }

    /// Number of envs.
    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// Threads in the pool.
    pub fn num_threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Observation layout.
    pub fn layout(&self) -> &ObsLayout {
        &self.layout
    }

    /// Observation size.
    pub fn obs_dim(&self) -> usize {
        self.layout.dim()
    }

    /// Shared, read-only data (config, model, rewards, terrains).
    pub fn shared(&self) -> &Shared {
        &self.shared
    }

    /// The envs.
    pub fn envs(&self) -> &[Env] {
        &self.envs
    }

    /// Set every env's curriculum level (one per env, each below the number of levels); takes
    /// effect at each env's next episode.
    pub fn set_levels(&mut self, levels: &[usize]) -> Result<(), EnvError> {
        check_len("levels", levels.len(), self.envs.len(), self.envs.len(), 1)?;
        let n = self.shared.bank.num_levels();
        if let Some((i, l)) = levels.iter().enumerate().find(|(_, l)| **l >= n) {
            return Err(EnvError::Config(crate::ConfigError::Invalid(format!(
                "level {l} of env {i} is not below {n}"
            ))));
        }
        for (e, &l) in self.envs.iter_mut().zip(levels) {
            e.set_level(l);
        }
        Ok(())
    }

    /// Turn per-phase timing on or off (see [`PhaseTimes`]) and clear the accumulated times.
    pub fn set_profiling(&mut self, on: bool) {
        self.shared.profile = on;
        for e in &mut self.envs {
            e.times = PhaseTimes::default();
        }
    }

    /// Per-phase times summed over all envs (thread time, not wall time).
    pub fn phase_times(&self) -> PhaseTimes {
        let mut t = PhaseTimes::default();
        for e in &self.envs {
            t.add(&e.times);
        }
        t
    }

    /// Reset every env and write the first observations.
    pub fn reset(&mut self, obs: &mut [f32]) -> Result<(), EnvError> {
        let d = self.obs_dim();
        check_len(
            "observations",
            obs.len(),
            self.envs.len() * d,
            self.envs.len(),
            d,
        )?;
        let sh = &self.shared;
        self.pool.install(|| {
            self.envs
                .par_iter_mut()
                .zip(obs.par_chunks_mut(d))
                .for_each(|(e, o)| {
                    e.reset_episode(sh);
                    e.write_obs(sh, o);
                })
        });
        Ok(())
    }

    /// One control step of every env. Finished envs reset themselves; `obs` then holds the
    /// first observation of the new episode.
    pub fn step(
        &mut self,
        actions: &[f32],
        obs: &mut [f32],
        rewards: &mut [f32],
        terminated: &mut [bool],
        truncated: &mut [bool],
    ) -> Result<StepInfo, EnvError> {
        let n = self.envs.len();
        let d = self.obs_dim();
        check_len("actions", actions.len(), n * 12, n, 12)?;
        check_len("observations", obs.len(), n * d, n, d)?;
        check_len("rewards", rewards.len(), n, n, 1)?;
        check_len("terminated", terminated.len(), n, n, 1)?;
        check_len("truncated", truncated.len(), n, n, 1)?;
        if let Some(i) = actions.iter().position(|a| !a.is_finite()) {
            return Err(EnvError::NonFiniteAction {
                env: i / 12,
                joint: i % 12,
                value: actions[i],
            });
        }
        let sh = &self.shared;
        let outs = &mut self.outs;
        self.pool.install(|| {
            self.envs
                .par_iter_mut()
                .zip(actions.par_chunks(12))
                .zip(obs.par_chunks_mut(d))
                .zip(outs.par_iter_mut())
                .for_each(|(((e, a), o), out)| *out = e.step(sh, a, o));
        });
        for (i, o) in self.outs.iter().enumerate() {
            rewards[i] = o.reward;
            terminated[i] = o.terminated;
            truncated[i] = o.truncated;
        }
        Ok(self.info())
    }

    /// (env index, last observation before its reset) of every env whose episode ended in the
    /// last step (Gymnasium's `final_obs`).
    pub fn final_obs(&self) -> impl Iterator<Item = (usize, &[f32])> {
        self.envs
            .iter()
            .enumerate()
            .filter_map(|(i, e)| e.final_obs().map(|o| (i, o)))
    }

    /// Episodes that ended in the last step.
    pub fn finished(&self) -> impl Iterator<Item = &EpisodeStats> {
        self.envs.iter().filter_map(|e| e.finished.as_ref())
    }

    fn info(&self) -> StepInfo {
        let n_terms = self.shared.rewards.len();
        let levels = self.shared.bank.num_levels();
        let mut info = StepInfo {
            term_means: vec![0.0; n_terms],
            level_hist: vec![0; levels],
            ended_by_level: vec![0; levels],
            success_by_level: vec![0; levels],
            fall_by_level: vec![0; levels],
            ..Default::default()
        };
        for ep in self.finished().filter(|e| e.reason != EndReason::NonFinite) {
            info.count += 1;
            info.ended_by_level[ep.level] += 1;
            info.success_by_level[ep.level] += ep.success as u64;
            info.fall_by_level[ep.level] += (ep.reason == EndReason::Fall) as u64;
            for (m, s) in info.term_means.iter_mut().zip(&ep.term_sums) {
                *m += s;
            }
            info.length_s += ep.duration_s;
            info.success += ep.success as u32 as f32;
            info.fall += (ep.reason == EndReason::Fall) as u32 as f32;
            info.timeout += (ep.reason == EndReason::TimeOut) as u32 as f32;
            info.fall_base += ep.fall.base as u32 as f32;
            info.fall_head += ep.fall.head as u32 as f32;
            info.fall_tilt += ep.fall.tilt as u32 as f32;
            info.fall_off_path += ep.fall.off_path as u32 as f32;
            info.fall_wall += ep.fall.wall as u32 as f32; // all false unless it fell
        }
        if info.count > 0 {
            let k = 1.0 / info.count as f32;
            info.term_means.iter_mut().for_each(|m| *m *= k);
            info.length_s *= k;
            info.success *= k;
            info.fall *= k;
            info.timeout *= k;
            info.fall_base *= k;
            info.fall_head *= k;
            info.fall_tilt *= k;
            info.fall_off_path *= k;
            info.fall_wall *= k;
        }
        let mut level_sum = 0usize;
        for e in &self.envs {
            info.level_hist[e.level()] += 1;
            level_sum += e.level();
            info.non_finite_resets += e.non_finite_resets;
        }
        info.mean_level = level_sum as f32 / self.envs.len() as f32;
        info
    }
}

fn check_len(
    what: &'static str,
    got: usize,
    expected: usize,
    n: usize,
    d: usize,
) -> Result<(), EnvError> {
    if got == expected {
        return Ok(());
    }
    let shape = if d == 1 {
        format!("[num_envs={n}]")
    } else {
        format!("[num_envs={n}, {d}]")
    };
    Err(EnvError::BadLength {
        what,
        expected,
        shape,
        got,
    })
}

/// Per-env seed: independent of the thread count and of the other envs.
pub fn env_seed(seed: u64, index: usize) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(index as u64)
        .wrapping_mul(0xD1B5_4A32_D192_ED03)
        ^ 0x5851_F42D_4C95_7F2D
}
