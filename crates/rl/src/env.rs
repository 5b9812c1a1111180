//! One environment: one simulated world, one terrain instance, one goal.

use crate::bank::{TerrainBank, TerrainSlot};
use crate::cfg::EnvCfg;
use crate::curriculum::Outcome;
use crate::episode::{EndReason, EpisodeAccum, EpisodeEnd, EpisodeStats, FallCause};
use crate::gait::GaitSample;
use crate::geom::{quat_from_yaw, wrap_angle, yaw_of};
use crate::obs::build::{ObsInput, write_obs};
use crate::reward::{RewardCtx, RewardTable};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use stairdog_sim::{ResetState, RobotModel, RobotState, StepStatus, World};
use stairdog_terrain::{Pose2, Projection};
use std::sync::Arc;

/// How an env runs episodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Training: curriculum, observation noise as configured, training spawns, episodes run to
    /// a fall or time-out.
    Train,
    /// Evaluation: fixed terrain, no noise, the paper's spawn, episodes stop at the goal.
    Eval,
}

/// Data shared read-only by every env of a batch.
pub struct Shared {
    /// Resolved config.
    pub cfg: EnvCfg,
    /// The robot model.
    pub model: Arc<RobotModel>,
    /// Active reward terms.
    pub rewards: RewardTable,
    /// All terrains.
    pub bank: TerrainBank,
    /// Default joint pose, rad.
    pub default_q: [f32; 12],
    /// Soft joint position limits, rad.
    pub q_soft_limits: [[f32; 2]; 12],
    /// Soft joint velocity limits, rad/s.
    pub qd_soft_limits: [f32; 12],
    /// Train or eval.
    pub mode: Mode,
    /// Base-to-centerline distance past which an episode ends as an off-path fall, m:
    /// `task.off_path_fall_m` in training when it is set, else infinite (evaluation never ends
    /// an episode for it).
    pub off_path_limit_m: f32,
    /// Accumulate per-phase wall time in every env (for `bench env`; costs a few clock reads per
    /// step).
    pub profile: bool,
}

/// Wall time spent in each phase of [`Env::step`], summed over steps (nanoseconds).
#[derive(Clone, Copy, Debug, Default)]
pub struct PhaseTimes {
    /// `World::step`: the physics (decimation x Rapier steps, PD torques, contacts).
    pub physics_ns: u64,
    /// Task quantities and the reward table.
    pub reward_ns: u64,
    /// Episode ends: statistics, curriculum, terrain swap, spawn.
    pub reset_ns: u64,
    /// Writing the observation (473 height samples, noise).
    pub obs_ns: u64,
    /// Control steps timed.
    pub steps: u64,
}

impl PhaseTimes {
    /// Sum of two.
    pub fn add(&mut self, o: &PhaseTimes) {
        self.physics_ns += o.physics_ns;
        self.reward_ns += o.reward_ns;
        self.reset_ns += o.reset_ns;
        self.obs_ns += o.obs_ns;
        self.steps += o.steps;
    }
}

/// A clock that reads nothing when profiling is off.
struct Lap(Option<std::time::Instant>);

impl Lap {
    fn start(on: bool) -> Lap {
        Lap(on.then(std::time::Instant::now))
    }
    /// Nanoseconds since the last lap (0 when off), restarting the clock.
    fn lap(&mut self) -> u64 {
        match self.0.as_mut() {
            Some(t) => {
                let now = std::time::Instant::now();
                let d = now.duration_since(*t).as_nanos() as u64;
                *t = now;
                d
            }
            None => 0,
        }
    }
}

impl Shared {
    /// Resolve everything an env needs from the config.
    pub fn new(
        cfg: EnvCfg,
        model: Arc<RobotModel>,
        bank: TerrainBank,
        mode: Mode,
    ) -> Result<Self, crate::EnvError> {
        let rewards = RewardTable::new(&cfg.reward)?;
        cfg.randomization
            .validate(cfg.sim.decimation, Some(model.links()[0].mass_kg as f32))?;
        let default_q = model.default_pose();
        let mut q_soft_limits = [[0.0; 2]; 12];
        let mut qd_soft_limits = [0.0; 12];
        for j in 0..12 {
            let [lo, hi] = model.joint_limits()[j];
            let (mid, half) = (
                0.5 * (lo + hi),
                0.5 * (hi - lo) * cfg.reward.soft_joint_pos_limit,
            );
            q_soft_limits[j] = [mid - half, mid + half];
            qd_soft_limits[j] = model.velocity_limits()[j] * cfg.reward.soft_joint_vel_limit;
        }
        let off_path_limit_m = match mode {
            Mode::Train if cfg.task.off_path_fall_m > 0.0 => cfg.task.off_path_fall_m,
            _ => f32::INFINITY,
        };
        Ok(Shared {
            cfg,
            model,
            rewards,
            bank,
            default_q,
            q_soft_limits,
            qd_soft_limits,
            off_path_limit_m,
            mode,
            profile: false,
        })
    }
}

/// Whether this batch's envs randomize their physics (training, or evaluation when asked).
fn randomizes(sh: &Shared) -> bool {
    let r = &sh.cfg.randomization;
    r.enabled && (sh.mode == Mode::Train || r.in_eval)
}

/// Per-step outputs of one env.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepOut {
    /// Reward of the step.
    pub reward: f32,
    /// The episode ended in a fall.
    pub terminated: bool,
    /// The episode ended by time-out (or a non-finite reset, or success in evaluation).
    pub truncated: bool,
}

/// One environment.
pub struct Env {
    world: World,
    rng: ChaCha8Rng,
    slot: Arc<TerrainSlot>,
    kind_index: usize,
    level: usize,
    goal: Pose2,
    goal_s: f32,
    /// Horizontal distance to the goal after the last step (or at the reset), m.
    prev_d_goal: f32,
    /// Distance to the goal at the episode's start, m (the curriculum's progress measure).
    start_d_goal: f32,
    /// Along-centerline distance to the goal after the last step (or at the reset), m.
    prev_d_path: f32,
    /// Arc length of the base's projection on the centerline after the last step (or at the
    /// reset), m: the projection the rewards made, reused by the observed goal.
    base_s: f32,
    last_action: [f32; 12],
    acc: EpisodeAccum,
    /// Time-out of the current episode, control steps (random for a training env's first).
    time_limit_steps: u32,
    per_term: Vec<f32>,
    /// The episode that ended in the last step, if any.
    pub finished: Option<EpisodeStats>,
    /// When `finished` is set: the observation of the episode's last state, before the reset
    /// (noise-free; zeros after a non-finite reset, whose state is not an observation).
    final_obs: Vec<f32>,
    /// Non-finite resets so far.
    pub non_finite_resets: u64,
    /// Per-phase time, accumulated when `Shared::profile` is on.
    pub times: PhaseTimes,
    /// Domain randomization's own random stream (so turning it on changes no other draw).
    dr_rng: ChaCha8Rng,
    /// Control steps between pushes (0: none), and since the last one.
    push_every: u32,
    since_push: u32,
    /// The state of the last step when it was simulated elsewhere ([`Env::step_external`]);
    /// `None` while the Rapier world is the physics (cleared by every reset).
    external: Option<RobotState>,
}

impl Env {
    /// A new env on terrain kind `kind_index`; `seed` fixes everything it will do.
    pub fn new(sh: &Shared, kind_index: usize, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let level = match sh.mode {
            Mode::Train => sh
                .cfg
                .curriculum
                .initial_level(&mut rng)
                .min(sh.bank.num_levels() - 1),
            Mode::Eval => 0,
        };
        let max_steps = sh.cfg.max_episode_steps();
        let time_limit_steps = if sh.mode == Mode::Train && sh.cfg.task.random_first_episode_length
        {
            rng.random_range(1..=max_steps.max(1))
        } else {
            max_steps
        };
        let slot = sh.bank.get(kind_index, level, 0).clone();
        let mut world = World::new(sh.model.clone(), &sh.cfg.sim);
        world.set_terrain(&slot.shapes);
        let mut env = Env {
            world,
            rng,
            slot,
            kind_index,
            level,
            goal: Pose2 {
                x: 0.0,
                y: 0.0,
                yaw: 0.0,
            },
            goal_s: 0.0,
            prev_d_goal: 0.0,
            start_d_goal: 0.0,
            prev_d_path: 0.0,
            base_s: 0.0,
            last_action: [0.0; 12],
            acc: EpisodeAccum::default(),
            time_limit_steps,
            per_term: vec![0.0; sh.rewards.len()],
            finished: None,
            final_obs: Vec::new(),
            non_finite_resets: 0,
            times: PhaseTimes::default(),
            dr_rng: ChaCha8Rng::seed_from_u64(seed ^ 0xD0_0A1D_5EED_u64),
            push_every: if randomizes(sh) {
                sh.cfg.randomization.push_every_steps(sh.cfg.step_dt_s())
            } else {
                0
            },
            since_push: 0,
            external: None,
        };
        env.reset_episode(sh);
        env
    }

    /// Current curriculum level.
    pub fn level(&self) -> usize {
        self.level
    }

    /// Move the env to `level` from its next episode on (restoring a curriculum from a checkpoint).
    pub fn set_level(&mut self, level: usize) {
        self.level = level;
    }

    /// Terrain kind index.
    pub fn kind_index(&self) -> usize {
        self.kind_index
    }

    /// The commanded goal.
    pub fn goal(&self) -> Pose2 {
        self.goal
    }

    /// The terrain of the current episode.
    pub fn slot(&self) -> &Arc<TerrainSlot> {
        &self.slot
    }

    /// The simulated world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Robot state after the last step: the Rapier world's, or the one given to
    /// [`Env::step_external`] (after a reset: the spawn state, in both cases the world's).
    pub fn state(&self) -> &RobotState {
        current(&self.external, &self.world)
    }

    /// Per-term weighted rewards of the last step (order of `Shared::rewards.names()`).
    pub fn last_terms(&self) -> &[f32] {
        &self.per_term
    }

    /// Start a new episode: pick the terrain of the current level, spawn, sample a goal.
    pub fn reset_episode(&mut self, sh: &Shared) {
        let variant = self.rng.random_range(0..sh.bank.num_variants());
        let slot = sh.bank.get(self.kind_index, self.level, variant).clone();
        if !Arc::ptr_eq(&slot.shapes, &self.slot.shapes) {
            self.world.set_terrain(&slot.shapes);
        }
        self.slot = slot;
        if randomizes(sh) {
            let d = sh.cfg.randomization.draw(&mut self.dr_rng);
            // Validated with the config (Shared::new), so the draws are in range.
            self.world
                .set_variation(d.variation)
                .expect("randomization ranges are validated at load");
            self.world
                .set_action_delay(d.delay_steps)
                .expect("the delay range is validated against sim.decimation");
            self.since_push = 0;
        }
        let t = &self.slot.terrain;
        let spawn = match sh.mode {
            Mode::Train => t.spawn_train(&mut self.rng),
            Mode::Eval => t.spawn_eval(&mut self.rng),
        };
        self.goal = t.sample_goal(&mut self.rng);
        self.goal_s = t.centerline().project(self.goal.x, self.goal.y).s;
        let ground = t.height_at(spawn.x, spawn.y);
        let mut rs = ResetState {
            base_pos: [spawn.x, spawn.y, ground + 0.45],
            base_quat: quat_from_yaw(spawn.yaw),
            lin_vel_w: [0.0; 3],
            ang_vel_w: [0.0; 3],
            q: sh.default_q,
            qd: [0.0; 12],
        };
        self.world.reset(&rs);
        // Lower the robot until its lowest foot clears the terrain by the configured gap.
        let r = sh.model.feet()[0].radius_m;
        let gap = self
            .world
            .state()
            .foot_pos
            .iter()
            .map(|f| f[2] - r - t.height_at(f[0], f[1]))
            .fold(f32::INFINITY, f32::min);
        rs.base_pos[2] += sh.cfg.task.spawn_clearance_m - gap;
        self.world.reset(&rs);
        self.external = None;
        // The approach terms difference these distances: start from the spawn actually used.
        let (d_goal, d_path, proj) = self.goal_distances(rs.base_pos[0], rs.base_pos[1]);
        (self.prev_d_goal, self.prev_d_path) = (d_goal, d_path);
        self.base_s = proj.s;
        self.start_d_goal = d_goal;
        self.last_action = [0.0; 12];
        self.acc.reset(sh.rewards.len(), rs.base_pos[2]);
    }

    /// From a base position: the horizontal distance to the goal, the distance along the
    /// centerline to the goal's projection, and the base's projection on the centerline.
    fn goal_distances(&self, x: f32, y: f32) -> (f32, f32, Projection) {
        let proj = self.slot.terrain.centerline().project(x, y);
        let d_goal = (self.goal.x - x).hypot(self.goal.y - y);
        (d_goal, (self.goal_s - proj.s).abs(), proj)
    }

    /// Apply `action` for one control step, compute the reward and terminations, reset if the
    /// episode ended, and write the next observation into `obs`.
    pub fn step(&mut self, sh: &Shared, action: &[f32], obs: &mut [f32]) -> StepOut {
        self.finished = None;
        let (a, target) = joint_targets(sh, action);
        self.world.set_joint_targets(&target);
        if self.push_every > 0 {
            self.since_push += 1;
            if self.since_push >= self.push_every {
                self.since_push = 0;
                let dv = sh.cfg.randomization.push(&mut self.dr_rng);
                self.world.push_base(dv);
            }
        }
        let mut clock = Lap::start(sh.profile);
        let status = self.world.step();
        self.times.physics_ns += clock.lap();
        self.times.steps += 1;
        if status == StepStatus::NonFinite {
            return self.non_finite_reset(sh, obs);
        }
        self.conclude_step(sh, a, obs, clock)
    }

    /// [`Env::step`] with the physics done elsewhere (sim-to-sim): `state` is the robot after
    /// `action` was applied for one control step (through [`joint_targets`]) by another
    /// simulator, from this env's state before the step. Everything after the physics (task
    /// quantities, reward, end rules, statistics, reset, observation) is `step`'s own code. A
    /// state with `non_finite` set, or any non-finite value, ends the episode as
    /// [`EndReason::NonFinite`]. Domain randomization is not applied (the caller's physics is
    /// its own).
    pub fn step_external(
        &mut self,
        sh: &Shared,
        action: &[f32],
        state: RobotState,
        obs: &mut [f32],
    ) -> StepOut {
        self.finished = None;
        let (a, _) = joint_targets(sh, action);
        let clock = Lap::start(sh.profile);
        self.times.steps += 1;
        if state.non_finite || !state.is_finite() {
            return self.non_finite_reset(sh, obs);
        }
        self.external = Some(state);
        self.conclude_step(sh, a, obs, clock)
    }

    /// A non-finite world: end the episode (not counted), reset, observe.
    fn non_finite_reset(&mut self, sh: &Shared, obs: &mut [f32]) -> StepOut {
        self.non_finite_resets += 1;
        self.finish(sh, EndReason::NonFinite, FallCause::default(), 0.0, 0.0);
        self.final_obs.clear();
        self.final_obs.resize(obs.len(), 0.0);
        self.reset_episode(sh);
        self.write_obs(sh, obs);
        StepOut {
            reward: 0.0,
            terminated: false,
            truncated: true,
        }
    }

    /// The part of a step after the physics, on [`Env::state`]: `a` is the clipped action.
    fn conclude_step(
        &mut self,
        sh: &Shared,
        a: [f32; 12],
        obs: &mut [f32],
        mut clock: Lap,
    ) -> StepOut {
        let cfg = &sh.cfg;
        // Field by field (not `self.state()`), so that the other fields stay mutable below.
        let s = current(&self.external, &self.world);
        let [bx, by, _] = s.base_pos;
        let yaw = yaw_of(s.base_quat);
        let (d_goal, d_path, proj) = self.goal_distances(bx, by);
        let yaw_err = wrap_angle(self.goal.yaw - yaw);
        let dt = cfg.step_dt_s();
        let in_goal = d_goal < cfg.task.goal_pos_tolerance_m
            && yaw_err.abs() < cfg.task.goal_yaw_tolerance_rad;
        let c = &s.contact;
        let hips = c.hips.iter().filter(|&&x| x).count() as u32;
        let thighs = c.thighs.iter().filter(|&&x| x).count() as u32;
        let hard = hips + thighs + c.base as u32 + c.head as u32;
        let tilt_cos = -s.gravity_b[2];
        let cause = FallCause {
            base: cfg.task.terminate_on_base_contact && c.base,
            head: cfg.task.terminate_on_base_contact && c.head,
            tilt: tilt_cos < cfg.task.max_tilt_rad.cos(),
            off_path: proj.distance > sh.off_path_limit_m,
            wall: c.wall,
        };
        let fell = cause.is_fall();
        let ctx = RewardCtx {
            d_goal_m: d_goal,
            yaw_error_rad: yaw_err,
            d_center_m: proj.distance,
            d_path_m: d_path,
            goal_approach_mps: (self.prev_d_goal - d_goal) / dt,
            path_approach_mps: (self.prev_d_path - d_path) / dt,
            in_goal_region: in_goal,
            action: a,
            last_action: self.last_action,
            base_lin_vel_b: s.lin_vel_b,
            base_ang_vel_b: s.ang_vel_b,
            q: s.q,
            qd: s.qd,
            qdd: s.qdd,
            q_soft_limits: sh.q_soft_limits,
            qd_soft_limits: sh.qd_soft_limits,
            abs_power_w: s.abs_power_w,
            tau_sq: s.tau_sq,
            feet_contact: c.feet,
            hard_contacts: hard,
            calf_contacts: c.calves.iter().filter(|&&x| x).count() as u32,
            foot_force_w_n: c.foot_force_w_n,
            terminated: fell,
        };
        self.prev_d_goal = d_goal;
        self.prev_d_path = d_path;
        self.base_s = proj.s;
        let reward = sh.rewards.compute(&ctx, dt, &mut self.per_term);
        self.acc.push(
            s.lin_vel_w[0].hypot(s.lin_vel_w[1]),
            s.abs_power_w,
            in_goal,
            &self.per_term,
        );
        if sh.mode == Mode::Eval {
            // Only evaluation reports the gait; training would pay a height lookup per step.
            self.acc.gait.push(&GaitSample {
                feet: c.feet,
                calves: ctx.calf_contacts,
                upper_legs: hips + thighs,
                clearance_m: s.base_pos[2] - self.slot.terrain.height_at(bx, by),
            });
        }
        self.last_action = a;
        let timeout = self.acc.steps >= self.time_limit_steps;
        let stop_success = sh.mode == Mode::Eval && in_goal;
        let out = StepOut {
            reward,
            terminated: fell,
            truncated: !fell && (timeout || stop_success),
        };
        self.times.reward_ns += clock.lap();
        if fell || timeout || stop_success {
            let (reason, fall) = match (fell, stop_success) {
                (true, _) => (EndReason::Fall, cause),
                (false, true) => (EndReason::Success, FallCause::default()),
                (false, false) => (EndReason::TimeOut, FallCause::default()),
            };
            self.finish(sh, reason, fall, d_goal, yaw_err.abs());
            self.write_final_obs(sh, obs.len());
            self.reset_episode(sh);
            self.times.reset_ns += clock.lap();
        }
        self.write_obs(sh, obs);
        self.times.obs_ns += clock.lap();
        out
    }

    fn finish(
        &mut self,
        sh: &Shared,
        reason: EndReason,
        fall: FallCause,
        pos_error_m: f32,
        heading_error_rad: f32,
    ) {
        let end = EpisodeEnd {
            reason,
            fall,
            kind_index: self.kind_index,
            level: self.level,
            end_z: self.state().base_pos[2],
            pos_error_m,
            heading_error_rad,
        };
        let stats = self.acc.finish(end, sh.cfg.step_dt_s());
        let max_steps = sh.cfg.max_episode_steps();
        let cut_short = self.time_limit_steps < max_steps && reason == EndReason::TimeOut;
        self.time_limit_steps = max_steps;
        if sh.mode == Mode::Train && reason != EndReason::NonFinite && (stats.success || !cut_short)
        {
            let outcome = Outcome {
                success: stats.success,
                fell: reason == EndReason::Fall,
                progress: 1.0 - pos_error_m / self.start_d_goal.max(1e-3),
            };
            self.level = sh
                .cfg
                .curriculum
                .next_level(self.level, outcome, &mut self.rng)
                .min(sh.bank.num_levels() - 1);
        }
        self.finished = Some(stats);
    }

    /// The randomized physics of the current episode and its action delay, physics steps.
    pub fn physics_variation(&self) -> (&stairdog_sim::PhysicsVariation, u32) {
        (self.world.variation(), self.world.action_delay())
    }

    /// The last observation of the episode that ended in the last step, if one did (see
    /// `final_obs`).
    pub fn final_obs(&self) -> Option<&[f32]> {
        self.finished.as_ref().map(|_| self.final_obs.as_slice())
    }

    fn write_final_obs(&mut self, sh: &Shared, dim: usize) {
        let mut buf = std::mem::take(&mut self.final_obs);
        buf.resize(dim, 0.0);
        // No noise: the draw would shift this env's random stream, and with it every later episode.
        self.observe(sh, &mut buf, false);
        self.final_obs = buf;
    }

    /// The noise-free observation `state` would give on this env's terrain, goal and last
    /// action (checking another simulator's state against this env's; nothing changes).
    pub fn observation_of(&self, sh: &Shared, state: &RobotState, obs: &mut [f32]) {
        let [x, y, _] = state.base_pos;
        let base_s = self.slot.terrain.centerline().project(x, y).s;
        let inp = ObsInput {
            state,
            terrain: &self.slot.terrain,
            goal: self.observed_goal(sh, base_s),
            last_action: &self.last_action,
            default_q: &sh.default_q,
        };
        write_obs(obs, &inp, &sh.cfg.obs, None);
    }

    /// The goal as the policy sees it from a base at arc length `base_s` of the centerline: the
    /// goal, or with `obs.goal_lookahead_m` a waypoint on the centerline ahead
    /// ([`crate::obs::goal::observed_goal`]).
    fn observed_goal(&self, sh: &Shared, base_s: f32) -> Pose2 {
        crate::obs::goal::observed_goal(
            self.slot.terrain.centerline(),
            self.goal,
            self.goal_s,
            base_s,
            sh.cfg.obs.goal_lookahead_m,
        )
    }

    /// The goal the policy's observation of the current state shows: the goal, or with
    /// `obs.goal_lookahead_m` the centerline waypoint ahead of the base (what a recording draws).
    pub fn shown_goal(&self, sh: &Shared) -> Pose2 {
        self.observed_goal(sh, self.base_s)
    }

    /// Write the observation of the current state into `obs`.
    pub fn write_obs(&mut self, sh: &Shared, obs: &mut [f32]) {
        let noisy = sh.mode == Mode::Train && sh.cfg.obs.noise;
        self.observe(sh, obs, noisy);
    }

    /// The observation of the current state, with the training noise drawn from this env's
    /// random stream when `noisy`.
    fn observe(&mut self, sh: &Shared, obs: &mut [f32], noisy: bool) {
        let inp = ObsInput {
            state: current(&self.external, &self.world),
            terrain: &self.slot.terrain,
            goal: self.shown_goal(sh),
            last_action: &self.last_action,
            default_q: &sh.default_q,
        };
        let rng: Option<&mut dyn rand::RngCore> = if noisy { Some(&mut self.rng) } else { None };
        write_obs(obs, &inp, &sh.cfg.obs, rng);
    }
}

/// The clipped action and the joint targets it sets (`default_q + action.scale * clipped`), rad:
/// what [`Env::step`] gives the world and another simulator must track for [`Env::step_external`].
pub fn joint_targets(sh: &Shared, action: &[f32]) -> ([f32; 12], [f32; 12]) {
    let cfg = &sh.cfg;
    let mut a = [0.0f32; 12];
    let mut target = [0.0f32; 12];
    for j in 0..12 {
        a[j] = action[j].clamp(-cfg.action.clip, cfg.action.clip);
        target[j] = sh.default_q[j] + cfg.action.scale * a[j];
    }
    (a, target)
}

/// The state of the last step: the one given to [`Env::step_external`], else the world's. A
/// function of the two fields (not of `&Env`), so that the env's other fields stay mutable.
fn current<'a>(external: &'a Option<RobotState>, world: &'a World) -> &'a RobotState {
    external.as_ref().unwrap_or(world.state())
}
