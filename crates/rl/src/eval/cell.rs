//! One (stair type, test level) of the protocol: exactly N episodes of one policy, batched.
//!
//! `num_envs` envs each run a fixed share of the N episodes; episode `j` of env `i` is episode
//! number `offset[i] + j`, so the set of episodes (and their order in the results and the
//! recording) depends on the seed and `num_envs`, never on the thread count or on timing. An env
//! that has run its share stops stepping; each control step the observations of the envs still
//! running are gathered into one batch for the policy.

use super::cfg::{EvalCfg, cell_seed, shares};
use super::error::EvalError;
use crate::bank::TerrainBank;
use crate::cfg::EnvCfg;
use crate::env::{Env, Mode, Shared, StepOut};
use crate::episode::{EndReason, EpisodeStats};
use crate::metrics::LevelMetrics;
use crate::policy::OnnxPolicy;
use crate::record::{Event, Frame, RecordMeta, Recorder};
use crate::vec_env::env_seed;
use rayon::prelude::*;
use serde::Serialize;
use stairdog_sim::RobotModel;
use stairdog_terrain::{LevelSpec, TerrainKind};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// The results of one policy on one (stair type, level).
#[derive(Clone, Debug, Serialize)]
pub struct CellResult {
    /// Policy name (file stem).
    pub policy: String,
    /// Stair type.
    pub terrain: TerrainKind,
    /// Test level, 1-based.
    pub level: usize,
    /// Riser height of the level, m.
    pub riser_m: f32,
    /// The six metrics, falls and time-outs.
    pub metrics: LevelMetrics,
    /// Every episode, in episode order.
    #[serde(skip)]
    pub episodes: Vec<EpisodeStats>,
    /// Episodes restarted because the physics became non-finite (not counted in `metrics`).
    pub non_finite_resets: usize,
    /// Control steps simulated.
    pub env_steps: u64,
    /// Wall time, s.
    pub wall_s: f64,
    /// Of which policy inference, s.
    pub inference_s: f64,
    /// Of which stepping the envs (physics, rewards, observations), s.
    pub physics_s: f64,
    /// The MCAP file written, if any.
    pub recording: Option<PathBuf>,
}

/// How a cell ended.
#[derive(Debug)]
pub enum CellOutcome {
    /// All episodes ran.
    Done(Box<CellResult>),
    /// Stopped by the stop flag; the recording (if any) was closed.
    Interrupted,
}

/// What every cell of one policy shares.
pub struct CellCtx<'a> {
    /// The policy.
    pub policy: &'a OnnxPolicy,
    /// Its name in reports.
    pub policy_name: &'a str,
    /// The env config it runs under.
    pub env_cfg: &'a EnvCfg,
    /// The robot.
    pub model: &'a Arc<RobotModel>,
    /// The protocol.
    pub eval: &'a EvalCfg,
    /// Worker threads.
    pub pool: &'a rayon::ThreadPool,
    /// Set to stop early (Ctrl-C).
    pub stop: &'a AtomicBool,
}

/// The envs of one cell as the protocol sets them up: one terrain bank for (kind, level) from
/// the cell's seed, `eval.num_envs()` envs seeded from it, and each env's share of the episodes.
pub(crate) struct CellSetup {
    pub sh: Shared,
    pub envs: Vec<Env>,
    /// Episodes run by each env.
    pub share: Vec<usize>,
    /// Episode number of each env's first episode.
    pub offset: Vec<usize>,
    /// Riser height of the level, m.
    pub riser_m: f32,
}

impl CellSetup {
    pub fn new(
        env_cfg: &EnvCfg,
        model: &Arc<RobotModel>,
        eval: &EvalCfg,
        kind: TerrainKind,
        level: usize,
        pool: &rayon::ThreadPool,
    ) -> Result<CellSetup, EvalError> {
        let seed = cell_seed(eval.seed, kind, level);
        let spec = LevelSpec::Test { level: level - 1 };
        let mut env_cfg = env_cfg.clone();
        if let Some(s) = eval.episode_length_s {
            env_cfg.task.episode_length_s = s;
        }
        let bank = TerrainBank::single(&env_cfg, kind, spec, eval.variants, seed)?;
        let riser_m = bank.get(0, 0, 0).terrain.params.riser_m;
        let sh = Shared::new(env_cfg, model.clone(), bank, Mode::Eval)?;
        let n = eval.num_envs();
        let share = shares(eval.episodes, n);
        let offset: Vec<usize> = share
            .iter()
            .scan(0, |acc, s| {
                let o = *acc;
                *acc += s;
                Some(o)
            })
            .collect();
        let envs: Vec<Env> = pool.install(|| {
            (0..n)
                .into_par_iter()
                .map(|i| Env::new(&sh, 0, env_seed(seed, i)))
                .collect()
        });
        Ok(CellSetup {
            sh,
            envs,
            share,
            offset,
            riser_m,
        })
    }

    /// What a recording of this cell (`kind` x `level`) is of: `episodes` of them, for
    /// `policy` (its file) and the evaluation `seed`.
    pub fn record_meta(
        &self,
        path: PathBuf,
        kind: TerrainKind,
        level: usize,
        policy: String,
        seed: u64,
        episodes: usize,
    ) -> RecordMeta {
        let sh = &self.sh;
        RecordMeta {
            path,
            terrain: kind,
            level,
            riser_m: self.riser_m,
            policy,
            seed,
            episodes,
            step_dt_s: sh.cfg.step_dt_s(),
            goal_pos_tolerance_m: sh.cfg.task.goal_pos_tolerance_m,
            goal_yaw_tolerance_rad: sh.cfg.task.goal_yaw_tolerance_rad,
            term_names: sh.rewards.names().to_vec(),
            model: sh.model.clone(),
        }
    }
}

/// Index marking an env that is not in this step's batch.
const NOT_ACTIVE: usize = usize::MAX;

impl CellCtx<'_> {
    /// Run all episodes of `kind` at test level `level` (1-based); record the first
    /// `eval.record` of them to `record_to` if given. `on_episode` is called after each counted
    /// episode.
    pub fn run(
        &self,
        kind: TerrainKind,
        level: usize,
        record_to: Option<PathBuf>,
        on_episode: &mut dyn FnMut(),
    ) -> Result<CellOutcome, EvalError> {
        let started = Instant::now();
        let (eval, pool) = (self.eval, self.pool);
        let setup = CellSetup::new(self.env_cfg, self.model, eval, kind, level, pool)?;
        let recorder = match record_to.filter(|_| eval.record > 0) {
            Some(path) => Some(
                Recorder::start(setup.record_meta(
                    path,
                    kind,
                    level,
                    self.policy.path().display().to_string(),
                    eval.seed,
                    eval.record.min(eval.episodes),
                ))
                .map_err(EvalError::Record)?,
            ),
            None => None,
        };
        let CellSetup {
            sh,
            mut envs,
            share,
            offset,
            riser_m,
        } = setup;
        let n = envs.len();
        let d = self.policy.obs_dim();
        let mut obs = vec![0.0f32; n * d];
        pool.install(|| {
            envs.par_iter_mut()
                .zip(obs.par_chunks_mut(d))
                .for_each(|(e, o)| e.write_obs(&sh, o))
        });

        let recorded = |g: usize| recorder.as_ref().is_some_and(|r| r.wants(g));
        let send = |e: Event| {
            if let Some(r) = &recorder {
                r.send(e)
            }
        };
        for i in (0..n).filter(|&i| share[i] > 0 && recorded(offset[i])) {
            send(Event::start(&envs[i], &sh, offset[i]));
        }

        let mut results: Vec<Option<EpisodeStats>> = vec![None; eval.episodes];
        let mut done = vec![0usize; n];
        let mut ep_steps = vec![0u32; n];
        let mut active: Vec<usize> = (0..n).filter(|&i| share[i] > 0).collect();
        let mut row_of = vec![NOT_ACTIVE; n];
        let mut outs = vec![StepOut::default(); n];
        let mut batch_obs: Vec<f32> = Vec::with_capacity(n * d);
        let mut batch_act: Vec<f32> = Vec::with_capacity(n * 12);
        let (mut inference_s, mut physics_s) = (0.0f64, 0.0f64);
        let (mut env_steps, mut non_finite) = (0u64, 0usize);

        while !active.is_empty() {
            if self.stop.load(Ordering::Relaxed) {
                if let Some(r) = recorder {
                    r.finish().map_err(EvalError::Record)?;
                }
                return Ok(CellOutcome::Interrupted);
            }
            batch_obs.clear();
            for (r, &i) in active.iter().enumerate() {
                row_of[i] = r;
                batch_obs.extend_from_slice(&obs[i * d..(i + 1) * d]);
            }
            batch_act.resize(active.len() * 12, 0.0);
            let t = Instant::now();
            pool.install(|| self.policy.act_par(&batch_obs, &mut batch_act))?;
            inference_s += t.elapsed().as_secs_f64();
            if let Some(k) = batch_act.iter().position(|a| !a.is_finite()) {
                return Err(EvalError::NonFiniteAction {
                    policy: self.policy.path().to_path_buf(),
                    env: active[k / 12],
                    joint: k % 12,
                    value: batch_act[k],
                    terrain: kind.name().into(),
                    level,
                });
            }
            let t = Instant::now();
            let (acts, rows) = (&batch_act, &row_of);
            pool.install(|| {
                envs.par_iter_mut()
                    .zip(obs.par_chunks_mut(d))
                    .zip(outs.par_iter_mut())
                    .enumerate()
                    .for_each(|(i, ((e, o), out))| {
                        let r = rows[i];
                        if r != NOT_ACTIVE {
                            *out = e.step(&sh, &acts[r * 12..(r + 1) * 12], o);
                        }
                    })
            });
            physics_s += t.elapsed().as_secs_f64();
            env_steps += active.len() as u64;

            let mut still = Vec::with_capacity(active.len());
            for &i in &active {
                row_of[i] = NOT_ACTIVE;
                ep_steps[i] += 1;
                let g = offset[i] + done[i];
                let env = &mut envs[i];
                let Some(stats) = env.finished.take() else {
                    if recorded(g) {
                        let frame = Box::new(Frame::capture(env, &sh, ep_steps[i], outs[i].reward));
                        send(Event::Step { episode: g, frame });
                    }
                    still.push(i);
                    continue;
                };
                if recorded(g) {
                    send(Event::End {
                        episode: g,
                        steps: ep_steps[i],
                        reward: outs[i].reward,
                        terms: env.last_terms().to_vec(),
                        stats: Box::new(stats.clone()),
                    });
                }
                ep_steps[i] = 0;
                if stats.reason == EndReason::NonFinite {
                    // Not an episode: the env runs this episode number again.
                    non_finite += 1;
                    if non_finite > eval.episodes {
                        return Err(EvalError::Physics(format!(
                            "{kind} level {level}: the physics became non-finite {non_finite} \
                             times; the policy drives the simulator out of its valid range"
                        )));
                    }
                    still.push(i);
                    continue;
                }
                results[g] = Some(stats);
                done[i] += 1;
                on_episode();
                if done[i] < share[i] {
                    if recorded(g + 1) {
                        send(Event::start(env, &sh, g + 1));
                    }
                    still.push(i);
                }
            }
            active = still;
        }

        let recording = match recorder {
            Some(r) => Some(r.finish().map_err(EvalError::Record)?),
            None => None,
        };
        let episodes: Vec<EpisodeStats> = results.into_iter().flatten().collect();
        debug_assert_eq!(episodes.len(), eval.episodes);
        Ok(CellOutcome::Done(Box::new(CellResult {
            policy: self.policy_name.to_string(),
            terrain: kind,
            level,
            riser_m,
            metrics: LevelMetrics::from_episodes(&episodes),
            episodes,
            non_finite_resets: non_finite,
            env_steps,
            wall_s: started.elapsed().as_secs_f64(),
            inference_s,
            physics_s,
            recording,
        })))
    }
}
