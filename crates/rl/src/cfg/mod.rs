//! The environment's configuration: one struct per concern, composed by [`EnvCfg`].

mod load;

pub use load::{LEARNER_TABLES, load_config, load_config_str, merge_into};

use crate::curriculum::CurriculumCfg;
use crate::error::ConfigError;
use crate::obs::ObsCfg;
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
}

impl EnvCfg {
    /// Check cross-field consistency; called by the loaders.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let t = &self.task;
        if t.terrains.is_empty() {
            return Err(ConfigError::Invalid("task.terrains is empty".into()));
        }
        if t.episode_length_s.is_nan() || t.episode_length_s <= 0.0 {
            return Err(ConfigError::Invalid(format!(
                "task.episode_length_s = {} must be > 0",
                t.episode_length_s
            )));
        }
        if !(t.goal_pos_tolerance_m > 0.0 && t.goal_yaw_tolerance_rad > 0.0) {
            return Err(ConfigError::Invalid(
                "task goal tolerances must be > 0".into(),
            ));
        }
        if t.variants_per_level == 0 {
            return Err(ConfigError::Invalid(
                "task.variants_per_level must be >= 1".into(),
            ));
        }
        if self.action.scale.is_nan() || self.action.scale <= 0.0 {
            return Err(ConfigError::Invalid(format!(
                "action.scale = {} must be > 0",
                self.action.scale
            )));
        }
        if self.curriculum.num_levels == 0 {
            return Err(ConfigError::Invalid(
                "curriculum.num_levels must be >= 1".into(),
            ));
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
    /// Episode length (time-out), s. Default 20.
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
    /// Clearance of the lowest foot above the terrain at reset, m. Default 0.02.
    pub spawn_clearance_m: f32,
    /// Training only: each env's first episode times out after a random number of steps
    /// (uniform in 1..=the episode length), so that the envs' episodes do not all end on the
    /// same step (rsl_rl's `init_at_random_ep_len`). A first episode cut short this way moves
    /// the curriculum only if it reached its goal. Default true.
    pub random_first_episode_length: bool,
}

impl Default for TaskCfg {
    fn default() -> Self {
        TaskCfg {
            terrains: vec![TerrainKind::Pyramid],
            episode_length_s: 20.0,
            goal_pos_tolerance_m: 0.25,
            goal_yaw_tolerance_rad: 0.35,
            max_tilt_rad: 1.0,
            terminate_on_base_contact: true,
            variants_per_level: 4,
            spawn_clearance_m: 0.02,
            random_first_episode_length: true,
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
