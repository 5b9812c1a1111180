//! The protocol with the physics done by another simulator (`python -m stairdog.sim2sim`): the
//! cell's envs, seeds, terrains, episode starts and goals are [`CellCtx::run`]'s (one
//! [`CellSetup`]), each control step goes through [`Env::step_external`] (the same task
//! quantities, end rules and statistics as [`Env::step`]), and the result is a [`CellResult`],
//! so the reports are `eval`'s own.
//!
//! [`CellCtx::run`]: super::CellCtx::run

use super::cell::{CellResult, CellSetup};
use super::cfg::EvalCfg;
use super::error::EvalError;
use super::select::LoadedPolicy;
use crate::env::{Env, Shared, StepOut, joint_targets};
use crate::episode::{EndReason, EpisodeStats};
use crate::metrics::LevelMetrics;
use crate::record::{Event, Frame, Recorder};
use stairdog_sim::{Actuator, NUM_BODIES, Pose, RobotModel, RobotState};
use stairdog_terrain::TerrainKind;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// One (stair type, test level) whose envs are stepped by the caller's physics.
pub struct ExternalCell {
    setup: CellSetup,
    actuator: Actuator,
    policy_name: String,
    policy_path: String,
    /// The evaluation seed.
    seed: u64,
    kind: TerrainKind,
    level: usize,
    episodes: usize,
    /// Episodes finished by each env.
    done: Vec<usize>,
    results: Vec<Option<EpisodeStats>>,
    env_steps: u64,
    non_finite: usize,
    started: Instant,
    /// The MCAP recording of the first episodes, once [`ExternalCell::record`] started it.
    recorder: Option<Recorder>,
    /// Control steps of each env's current episode.
    ep_steps: Vec<u32>,
}

impl ExternalCell {
    /// The cell `kind` x `level` (1-based) of `eval` for `policy`, exactly as `eval` sets it up.
    pub fn new(
        policy: &LoadedPolicy,
        model: &Arc<RobotModel>,
        eval: &EvalCfg,
        kind: TerrainKind,
        level: usize,
    ) -> Result<ExternalCell, EvalError> {
        eval.validate().map_err(EvalError::Settings)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .map_err(|e| EvalError::Config(format!("thread pool: {e}")))?;
        let setup = CellSetup::new(&policy.env_cfg, model, eval, kind, level, &pool)?;
        let actuator = Actuator::new(&setup.sh.cfg.sim, model.effort_limits());
        let n = setup.envs.len();
        Ok(ExternalCell {
            setup,
            actuator,
            policy_name: policy.name.clone(),
            policy_path: policy.policy.path().display().to_string(),
            seed: eval.seed,
            kind,
            level,
            episodes: eval.episodes,
            done: vec![0; n],
            results: vec![None; eval.episodes],
            env_steps: 0,
            non_finite: 0,
            started: Instant::now(),
            recorder: None,
            ep_steps: vec![0; n],
        })
    }

    /// Record the cell's first `episodes` episodes (in episode order, as `eval --record`) to the
    /// MCAP file `path`, with `eval`'s topics. Spawn states come from the env's own world (the
    /// caller's simulator is placed there); every later frame needs the caller's body poses
    /// (see [`ExternalCell::step`]). Only before the first step.
    pub fn record(&mut self, path: PathBuf, episodes: usize) -> Result<(), EvalError> {
        if self.recorder.is_some() {
            return Err(EvalError::Settings("the cell is already recording".into()));
        }
        if self.env_steps > 0 {
            return Err(EvalError::Settings(
                "a recording must start before the cell's first step".into(),
            ));
        }
        if episodes == 0 {
            return Err(EvalError::Settings(
                "a recording needs at least one episode".into(),
            ));
        }
        let r = Recorder::start(self.setup.record_meta(
            path,
            self.kind,
            self.level,
            self.policy_path.clone(),
            self.seed,
            episodes.min(self.episodes),
        ))
        .map_err(EvalError::Record)?;
        for i in 0..self.num_envs() {
            let g = self.episode_index(i);
            if self.remaining(i) > 0 && r.wants(g) {
                r.send(Event::start(&self.setup.envs[i], &self.setup.sh, g));
            }
        }
        self.recorder = Some(r);
        Ok(())
    }

    /// Whether env `i`'s current episode is being recorded (its steps need body poses).
    pub fn records(&self, i: usize) -> bool {
        self.recorder
            .as_ref()
            .is_some_and(|r| r.wants(self.episode_index(i)))
    }

    /// Envs of the cell (each runs a fixed share of the episodes).
    pub fn num_envs(&self) -> usize {
        self.setup.envs.len()
    }

    /// Episodes env `i` still has to run (0: it is done).
    pub fn remaining(&self, i: usize) -> usize {
        self.setup.share[i] - self.done[i]
    }

    /// Episode number of env `i`'s current episode.
    pub fn episode_index(&self, i: usize) -> usize {
        self.setup.offset[i] + self.done[i]
    }

    /// Env `i`: its state (the spawn after a reset), goal and terrain.
    pub fn env(&self, i: usize) -> &Env {
        &self.setup.envs[i]
    }

    /// What every env of the cell shares (config, robot, terrains).
    pub fn shared(&self) -> &Shared {
        &self.setup.sh
    }

    /// Riser height of the level, m.
    pub fn riser_m(&self) -> f32 {
        self.setup.riser_m
    }

    /// The observation of env `i`'s current state (noise-free, as in `eval`).
    pub fn observe(&mut self, i: usize, obs: &mut [f32]) {
        let sh = &self.setup.sh;
        self.setup.envs[i].write_obs(sh, obs);
    }

    /// The observation `state` would give on env `i`'s terrain and goal (env `i` unchanged).
    pub fn observe_state(&self, i: usize, state: RobotState, obs: &mut [f32]) {
        self.setup.envs[i].observation_of(&self.setup.sh, &state, obs);
    }

    /// The joint targets (rad) that `action` sets, as `eval`'s env sets them.
    pub fn targets(&self, action: &[f32]) -> [f32; 12] {
        joint_targets(&self.setup.sh, action).1
    }

    /// The PD torques (N m) of the policy's actuator, clipped by the motor's torque-speed
    /// curve: the explicit law of `PdMode::Explicit`, evaluated at the given joint state.
    pub fn torques(&self, targets: &[f32; 12], q: &[f32; 12], qd: &[f32; 12]) -> [f32; 12] {
        std::array::from_fn(|j| self.actuator.torque(j, targets[j], q[j], qd[j], 0.0))
    }

    /// One control step of env `i`: `state` is its robot after `action` was applied for a
    /// control step by the caller's simulator, `bodies` the world poses of its bodies in
    /// `RobotModel::links()` order (needed while the episode is recorded, else unused).
    /// Writes the next observation (of the next episode's spawn when this one ended) and
    /// returns the step's outputs and, when an episode that counts ended, its statistics. A
    /// non-finite state restarts the episode (not counted, as in `eval`); more non-finite
    /// restarts than episodes is an error.
    pub fn step(
        &mut self,
        i: usize,
        action: &[f32],
        state: RobotState,
        bodies: Option<&[Pose; NUM_BODIES]>,
        obs: &mut [f32],
    ) -> Result<(StepOut, Option<EpisodeStats>), EvalError> {
        if self.remaining(i) == 0 {
            return Err(EvalError::Settings(format!(
                "env {i} has run all its episodes; it takes no more steps"
            )));
        }
        if let Some(j) = action.iter().position(|a| !a.is_finite()) {
            return Err(EvalError::NonFiniteAction {
                policy: self.policy_name.clone().into(),
                env: i,
                joint: j,
                value: action[j],
                terrain: self.kind.name().into(),
                level: self.level,
            });
        }
        let g = self.episode_index(i);
        let recorded = self.recorder.as_ref().is_some_and(|r| r.wants(g));
        if recorded && bodies.is_none() && state.is_finite() && !state.non_finite {
            return Err(EvalError::Settings(format!(
                "env {i}: episode {g} is recorded, so its steps need the body poses"
            )));
        }
        let sh = &self.setup.sh;
        let env = &mut self.setup.envs[i];
        let out = env.step_external(sh, action, state, obs);
        self.env_steps += 1;
        self.ep_steps[i] += 1;
        let Some(stats) = env.finished.take() else {
            if let (Some(r), Some(b)) = (self.recorder.as_ref().filter(|_| recorded), bodies) {
                let frame = Frame::with_bodies(env, sh, *b, self.ep_steps[i], out.reward);
                r.send(Event::Step {
                    episode: g,
                    frame: Box::new(frame),
                });
            }
            return Ok((out, None));
        };
        if let Some(r) = self.recorder.as_ref().filter(|_| recorded) {
            r.send(Event::End {
                episode: g,
                steps: self.ep_steps[i],
                reward: out.reward,
                terms: env.last_terms().to_vec(),
                stats: Box::new(stats.clone()),
            });
        }
        self.ep_steps[i] = 0;
        if stats.reason == EndReason::NonFinite {
            self.non_finite += 1;
            if self.non_finite > self.episodes {
                return Err(EvalError::Physics(format!(
                    "{} level {}: the state became non-finite {} times",
                    self.kind, self.level, self.non_finite
                )));
            }
            return Ok((out, None));
        }
        self.results[g] = Some(stats.clone());
        self.done[i] += 1;
        if let Some(r) = &self.recorder
            && self.remaining(i) > 0
            && r.wants(g + 1)
        {
            r.send(Event::start(&self.setup.envs[i], &self.setup.sh, g + 1));
        }
        Ok((out, Some(stats)))
    }

    /// Whether every env has run its share.
    pub fn is_done(&self) -> bool {
        (0..self.num_envs()).all(|i| self.remaining(i) == 0)
    }

    /// An error naming how many episodes are left, unless every env has run its share.
    pub fn check_done(&self) -> Result<(), EvalError> {
        let left: usize = (0..self.num_envs()).map(|i| self.remaining(i)).sum();
        if left == 0 {
            return Ok(());
        }
        Err(EvalError::Settings(format!(
            "{} level {}: {left} of {} episodes have not run",
            self.kind, self.level, self.episodes
        )))
    }

    /// The cell's result; an error if episodes are missing ([`ExternalCell::check_done`]).
    pub fn finish(mut self) -> Result<CellResult, EvalError> {
        self.check_done()?;
        let recording = match self.recorder.take() {
            Some(r) => Some(r.finish().map_err(EvalError::Record)?),
            None => None,
        };
        let episodes: Vec<EpisodeStats> = self.results.into_iter().flatten().collect();
        let wall_s = self.started.elapsed().as_secs_f64();
        Ok(CellResult {
            policy: self.policy_name,
            terrain: self.kind,
            level: self.level,
            riser_m: self.setup.riser_m,
            metrics: LevelMetrics::from_episodes(&episodes),
            episodes,
            non_finite_resets: self.non_finite,
            env_steps: self.env_steps,
            wall_s,
            inference_s: 0.0,
            physics_s: 0.0,
            recording,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::{CellCtx, CellOutcome, ConfigChoice, load_policy};
    use std::sync::atomic::AtomicBool;

    /// The stage-1 policy shipped in policies/, with its card's config.
    fn shipped() -> (LoadedPolicy, Arc<RobotModel>) {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let path = root.join("policies/stage1_pyramid.onnx");
        let model = RobotModel::go2().unwrap();
        let choice = ConfigChoice::CardElse(root.join("configs/eval.toml"));
        let p = load_policy(&path, &choice, &[], &model).unwrap();
        (p, model)
    }

    /// `eval`'s own run of the cell (Rapier), recorded to `record_to` if given.
    fn evals_own(
        p: &LoadedPolicy,
        model: &Arc<RobotModel>,
        eval: &EvalCfg,
        (kind, level): (TerrainKind, usize),
        record_to: Option<PathBuf>,
    ) -> Box<CellResult> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let stop = AtomicBool::new(false);
        let ctx = CellCtx {
            policy: &p.policy,
            policy_name: &p.name,
            env_cfg: &p.env_cfg,
            model,
            eval,
            pool: &pool,
            stop: &stop,
        };
        let CellOutcome::Done(r) = ctx.run(kind, level, record_to, &mut || {}).unwrap() else {
            panic!("not interrupted");
        };
        r
    }

    /// Every episode of `cell` with its physics done by a second Rapier world per env (the
    /// "other simulator"), fed back through `step_external`; a recorded episode's steps carry
    /// the twin's body poses, after checking that a step without them is refused.
    fn run_on_a_twin(cell: &mut ExternalCell, p: &LoadedPolicy, model: &Arc<RobotModel>) {
        let d = p.policy.obs_dim();
        let (mut obs, mut act) = (vec![0.0; d], vec![0.0; 12]);
        for i in 0..cell.num_envs() {
            let mut twin = stairdog_sim::World::new(model.clone(), &cell.shared().cfg.sim);
            while cell.remaining(i) > 0 {
                twin.set_terrain(&cell.env(i).slot().shapes);
                twin.reset(&stairdog_sim::ResetState::from(cell.env(i).state()));
                cell.observe(i, &mut obs);
                loop {
                    p.policy.act(&obs, &mut act).unwrap();
                    twin.set_joint_targets(&cell.targets(&act));
                    let _ = twin.step();
                    let bodies = cell.records(i).then(|| twin.body_poses());
                    if bodies.is_some() {
                        let err = cell.step(i, &act, *twin.state(), None, &mut obs);
                        assert!(err.is_err(), "a recorded step without body poses");
                    }
                    let (_, ended) = cell
                        .step(i, &act, *twin.state(), bodies.as_ref(), &mut obs)
                        .unwrap();
                    if ended.is_some() {
                        break;
                    }
                }
            }
        }
    }

    #[test]
    fn rapier_states_stepped_through_the_external_path_give_evals_own_results() {
        let (p, model) = shipped();
        let eval = EvalCfg {
            episodes: 3,
            episode_length_s: Some(2.0),
            ..EvalCfg::default()
        };
        let (kind, level) = (TerrainKind::Straight, 2);
        let want = evals_own(&p, &model, &eval, (kind, level), None);
        let mut cell = ExternalCell::new(&p, &model, &eval, kind, level).unwrap();
        run_on_a_twin(&mut cell, &p, &model);
        let got = cell.finish().unwrap();
        assert_eq!(got.episodes.len(), want.episodes.len());
        for (g, w) in got.episodes.iter().zip(&want.episodes) {
            assert_eq!(g.reason, w.reason);
            assert_eq!(g.success, w.success);
            assert!((g.duration_s - w.duration_s).abs() < 1e-6, "{g:?} vs {w:?}");
            assert!(
                (g.mean_power_w - w.mean_power_w).abs() < 1e-3,
                "{g:?} vs {w:?}"
            );
            assert!(
                (g.pos_error_m - w.pos_error_m).abs() < 1e-5,
                "{g:?} vs {w:?}"
            );
        }
    }

    #[test]
    fn a_recording_through_the_external_path_is_evals_own_recording() {
        let (p, model) = shipped();
        let eval = EvalCfg {
            episodes: 3,
            episode_length_s: Some(1.0),
            record: 2,
            ..EvalCfg::default()
        };
        let (kind, level) = (TerrainKind::Spiral, 1);
        let dir = std::env::temp_dir().join(format!("stairdog-ext-rec-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (ours, theirs) = (dir.join("eval.mcap"), dir.join("external.mcap"));
        let want = evals_own(&p, &model, &eval, (kind, level), Some(ours.clone()));
        let mut cell = ExternalCell::new(&p, &model, &eval, kind, level).unwrap();
        cell.record(theirs.clone(), eval.record).unwrap();
        assert!(
            cell.record(theirs.clone(), 1).is_err(),
            "a second recording"
        );
        run_on_a_twin(&mut cell, &p, &model);
        let got = cell.finish().unwrap();
        assert_eq!(got.recording.as_deref(), Some(theirs.as_path()));
        assert_eq!(want.recording.as_deref(), Some(ours.as_path()));
        let (a, b) = (
            std::fs::read(&ours).unwrap(),
            std::fs::read(&theirs).unwrap(),
        );
        assert!(a.len() > 10_000, "eval's recording is {} bytes", a.len());
        assert!(
            a == b,
            "the recordings differ ({} and {} bytes)",
            a.len(),
            b.len()
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
