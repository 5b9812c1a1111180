//! The environment's configuration: one struct per concern, composed by [`EnvCfg`].

mod load;

pub use load::{
    LEARNER_TABLES, apply_overrides, config_document, config_layers, load_config, load_config_str,
    merge_into, parse_override, task_config,
};

use crate::curriculum::CurriculumCfg;
use crate::error::ConfigError;
use crate::obs::ObsCfg;
use crate::randomization::RandomizationCfg;
use crate::reward::{RewardCfg, RewardTable};
use serde::{Deserialize, Serialize};
use stairdog_sim::SimCfg;
use stairdog_terrain::{TerrainCfg, TerrainKind};

/// The whole environment configuration, loaded from one TOML file in `configs/`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvCfg {
    /// Physics and actuation.
    pub sim: SimCfg,
    /// Staircase level tables.
    pub terrain: TerrainCfg,
    /// Task: terrains, episode length, goal tolerance, terminations.
    pub task: TaskCfg,
    /// Actions.
    pub action: ActionCfg,
    /// Observations.
    pub obs: ObsCfg,
    /// Rewards.
    pub reward: RewardCfg,
    /// Terrain curriculum.
    pub curriculum: CurriculumCfg,
    /// Domain randomization (off by default).
    pub randomization: RandomizationCfg,
}

impl EnvCfg {
    /// Check every value and the cross-field consistency; called by the loaders, so that a bad
    /// value is an error naming its key at load time, never a panic in a worker later.
    pub fn validate(&self) -> Result<(), ConfigError> {
        // `ok`, or an error naming `key`, its value and the rule it breaks.
        let require = |ok: bool, key: &str, v: f32, why: &str| {
            if ok {
                Ok(())
            } else {
                Err(ConfigError::Invalid(format!("{key} = {v} {why}")))
            }
        };
        let positive =
            |key: &str, v: f32| require(v.is_finite() && v > 0.0, key, v, "must be finite and > 0");
        let non_negative = |key: &str, v: f32| {
            require(v.is_finite() && v >= 0.0, key, v, "must be finite and >= 0")
        };
        let finite = |key: &str, v: f32| require(v.is_finite(), key, v, "must be finite");
        let count = |key: &str, v: usize, max: usize| {
            let ok = (1..=max).contains(&v);
            require(ok, key, v as f32, &format!("must be in 1..={max}"))
        };
        self.sim.validate().map_err(|e| match e {
            stairdog_sim::SimError::Config(m) => ConfigError::Invalid(format!("sim.{m}")),
            other => ConfigError::Invalid(format!("sim: {other}")),
        })?;
        let t = &self.task;
        if t.terrains.is_empty() {
            return Err(ConfigError::Invalid("task.terrains is empty".into()));
        }
        positive("task.episode_length_s", t.episode_length_s)?;
        require(
            t.episode_length_s / self.step_dt_s() <= 1.0e7,
            "task.episode_length_s",
            t.episode_length_s,
            "is over 10^7 control steps",
        )?;
        positive("task.goal_pos_tolerance_m", t.goal_pos_tolerance_m)?;
        positive("task.goal_yaw_tolerance_rad", t.goal_yaw_tolerance_rad)?;
        positive("task.max_tilt_rad", t.max_tilt_rad)?;
        non_negative("task.spawn_clearance_m", t.spawn_clearance_m)?;
        non_negative("task.off_path_fall_m", t.off_path_fall_m)?;
        count("task.variants_per_level", t.variants_per_level, 64)?;
        require(
            !t.balance_turns || t.variants_per_level.is_multiple_of(2),
            "task.variants_per_level",
            t.variants_per_level as f32,
            "must be even when task.balance_turns is on (half left, half right)",
        )?;
        positive("action.scale", self.action.scale)?;
        positive("action.clip", self.action.clip)?;
        let o = &self.obs;
        for (k, v) in [
            ("obs.noise_lin_vel", o.noise_lin_vel),
            ("obs.noise_ang_vel", o.noise_ang_vel),
            ("obs.noise_gravity", o.noise_gravity),
            ("obs.noise_joint_pos", o.noise_joint_pos),
            ("obs.noise_joint_vel", o.noise_joint_vel),
            ("obs.noise_height", o.noise_height),
            ("obs.foot_ring_radius_m", o.foot_ring_radius_m),
            ("obs.goal_lookahead_m", o.goal_lookahead_m),
        ] {
            non_negative(k, v)?;
        }
        for (k, v) in [
            ("obs.scale_lin_vel", o.scale_lin_vel),
            ("obs.scale_ang_vel", o.scale_ang_vel),
            ("obs.scale_joint_vel", o.scale_joint_vel),
            ("obs.grid_height_offset_m", o.grid_height_offset_m),
        ] {
            finite(k, v)?;
        }
        positive("obs.grid_resolution_m", o.grid_resolution_m)?;
        positive("obs.height_clip_m", o.height_clip_m)?;
        positive("obs.goal_clip_m", o.goal_clip_m)?;
        count("curriculum.num_levels", self.curriculum.num_levels, 100)?;
        if self.curriculum.num_levels != self.terrain.train_levels {
            return Err(ConfigError::Invalid(format!(
                "curriculum.num_levels = {} differs from terrain.train_levels = {}: the curriculum \
                 walks the terrain's training levels, so the two must agree",
                self.curriculum.num_levels, self.terrain.train_levels
            )));
        }
        let r = &self.reward;
        for (k, v) in [
            ("reward.sigma_nav_coarse_m", r.sigma_nav_coarse_m),
            ("reward.sigma_nav_fine_m", r.sigma_nav_fine_m),
            ("reward.sigma_nav_precise_m", r.sigma_nav_precise_m),
            ("reward.sigma_heading_m", r.sigma_heading_m),
            ("reward.sigma_center_m", r.sigma_center_m),
            ("reward.sigma_path_m", r.sigma_path_m),
        ] {
            positive(k, v)?;
        }
        for (k, v) in [
            ("reward.soft_joint_pos_limit", r.soft_joint_pos_limit),
            ("reward.soft_joint_vel_limit", r.soft_joint_vel_limit),
        ] {
            require(v > 0.0 && v <= 1.0, k, v, "must be in (0, 1]")?;
        }
        let bar = self.curriculum.demote_below_progress;
        if !(0.0..=1.0).contains(&bar) {
            return Err(ConfigError::Invalid(format!(
                "curriculum.demote_below_progress = {bar} must be in [0, 1]"
            )));
        }
        if bar > 0.0 && self.curriculum.demote_on_failure {
            return Err(ConfigError::Invalid(format!(
                "curriculum.demote_below_progress = {bar} has no effect while \
                 curriculum.demote_on_failure = true (every miss demotes): set it to false"
            )));
        }
        RewardTable::new(&self.reward)?;
        self.randomization.validate(self.sim.decimation, None)?;
        Ok(())
    }

    /// Control period, s (physics dt x decimation).
    pub fn step_dt_s(&self) -> f32 {
        self.sim.dt_s * self.sim.decimation as f32
    }

    /// Episode length in control steps.
    pub fn max_episode_steps(&self) -> u32 {
        (self.task.episode_length_s / self.step_dt_s())
            .round()
            .max(1.0) as u32
    }

    /// The resolved config as TOML text (every value explicit).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("EnvCfg serialises to TOML")
    }
}

/// The task: where the robot trains and what ends an episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaskCfg {
    /// Terrain types of this run; envs are spread evenly over them. Default `["pyramid"]`.
    pub terrains: Vec<TerrainKind>,
    /// Episode length (time-out), s. Default 10 (stage 1's; stage 2 and the evaluation use 20).
    pub episode_length_s: f32,
    /// Goal reached when the base is within this horizontal distance, m. Default 0.25.
    pub goal_pos_tolerance_m: f32,
    /// ... and its yaw within this of the goal yaw, rad. Default 0.35.
    pub goal_yaw_tolerance_rad: f32,
    /// A fall: the body z axis tilts more than this from vertical, rad. Default 1.0.
    pub max_tilt_rad: f32,
    /// A fall: the base or head touches the terrain. Default true.
    pub terminate_on_base_contact: bool,
    /// Distinct terrain instances (seeds) generated per level and type. Default 4.
    pub variants_per_level: usize,
    /// Ours: L-shaped and spiral levels whose turn is `random` get both senses by construction,
    /// left on even variants and right on odd ones, instead of one coin per variant (with 4
    /// variants a level, a coin gives a level a single sense one time in eight). Needs an even
    /// `variants_per_level`; fixed turns and the other kinds are unaffected. Default false (the
    /// runs before it drew the turn from each variant's seed).
    pub balance_turns: bool,
    /// Clearance of the lowest foot above the terrain at reset, m. Default 0.02.
    pub spawn_clearance_m: f32,
    /// Training only: each env's first episode times out after a random number of steps
    /// (uniform in 1..=the episode length), so that the envs' episodes do not all end on the
    /// same step (rsl_rl's `init_at_random_ep_len`). A first episode cut short this way moves
    /// the curriculum only if it reached its goal. Default true.
    pub random_first_episode_length: bool,
    /// Ours, training only: the episode ends as a fall when the base is farther than this from
    /// the stair centerline, m (horizontal; `0` turns it off). The approach before the first riser
    /// has no walls, so a policy can leave it sideways and run at the goal across the open floor
    /// (the paper's short-cut); this ends such an episode where it leaves the path instead of where
    /// it later falls. The spawn is at most `terrain.spawn.train_lateral_m` (0.3 m) off the line,
    /// so a limit must be above that. Evaluation never applies it. Default 0 (off).
    pub off_path_fall_m: f32,
}

impl Default for TaskCfg {
    fn default() -> Self {
        TaskCfg {
            terrains: vec![TerrainKind::Pyramid],
            episode_length_s: 10.0,
            goal_pos_tolerance_m: 0.25,
            goal_yaw_tolerance_rad: 0.35,
            max_tilt_rad: 1.0,
            terminate_on_base_contact: true,
            variants_per_level: 4,
            balance_turns: false,
            spawn_clearance_m: 0.02,
            random_first_episode_length: true,
            off_path_fall_m: 0.0,
        }
    }
}

/// Actions: joint position targets = default pose + scale x action.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActionCfg {
    /// Action scale, rad per unit. Default 0.25 (Isaac Lab's Go2).
    pub scale: f32,
    /// Actions are clipped to +-this before scaling. Default 10.
    pub clip: f32,
}

impl Default for ActionCfg {
    fn default() -> Self {
        ActionCfg {
            scale: 0.25,
            clip: 10.0,
        }
    }
}
