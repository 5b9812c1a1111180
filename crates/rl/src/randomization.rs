//! Domain randomization: per-episode physical parameters and random pushes, drawn by the env
//! from its own random stream, applied by the simulator (`stairdog_sim::PhysicsVariation`).

use rand::Rng;
use serde::{Deserialize, Serialize};
use stairdog_sim::PhysicsVariation;

use crate::error::ConfigError;

/// The `[randomization]` table. Every range is `[lo, hi]`, drawn uniformly per episode; a range
/// with `lo == hi` is that value. Off by default, and in evaluation unless `in_eval` is set.
/// Draws come from a random stream of their own, so turning this on does not change the
/// terrains, spawns or goals an env sees.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RandomizationCfg {
    /// Randomize at all (training envs). Default false.
    pub enabled: bool,
    /// Randomize evaluation envs too (`eval` runs the protocol without it). Default false.
    pub in_eval: bool,
    /// Coulomb friction of every robot and terrain collider, unitless. Default `[1.0, 1.0]`
    /// (`sim.friction`'s default; Isaac Lab's Go2 rough: 0.8 static, 0.6 dynamic).
    pub friction: [f32; 2],
    /// Mass added to the base, kg. Default `[0, 0]` (Isaac Lab's Go2 rough: `[-1, 3]`).
    pub base_added_mass_kg: [f32; 2],
    /// Half-width of the uniform shift of the base's centre of mass along base x, y and z, m.
    /// Default `[0, 0, 0]`.
    pub base_com_offset_m: [f32; 3],
    /// Factor on the motors' torque-speed curve and effort limits. Default `[1, 1]`.
    pub motor_strength: [f32; 2],
    /// Factor on the PD stiffness. Default `[1, 1]`.
    pub kp_scale: [f32; 2],
    /// Factor on the PD damping. Default `[1, 1]`.
    pub kd_scale: [f32; 2],
    /// Action latency in physics steps, an integer drawn uniformly in this inclusive range, at
    /// most `sim.decimation` (one control step). Default `[0, 0]`.
    pub action_delay_physics_steps: [u32; 2],
    /// Seconds between random pushes; 0 turns pushes off. Default 0 (Isaac Lab's Go2: 10-15).
    pub push_interval_s: f32,
    /// A push adds a velocity uniform in +-this to the base's world x and y velocity, m/s.
    /// Default 0 (Isaac Lab's Go2: 0.5).
    pub push_max_mps: f32,
}

impl Default for RandomizationCfg {
    fn default() -> Self {
        RandomizationCfg {
            enabled: false,
            in_eval: false,
            friction: [1.0, 1.0],
            base_added_mass_kg: [0.0, 0.0],
            base_com_offset_m: [0.0; 3],
            motor_strength: [1.0, 1.0],
            kp_scale: [1.0, 1.0],
            kd_scale: [1.0, 1.0],
            action_delay_physics_steps: [0, 0],
            push_interval_s: 0.0,
            push_max_mps: 0.0,
        }
    }
}

/// What one episode draws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeDraw {
    /// The physical parameters.
    pub variation: PhysicsVariation,
    /// Action latency, physics steps.
    pub delay_steps: u32,
}

fn uniform(rng: &mut impl Rng, [lo, hi]: [f32; 2]) -> f32 {
    if lo == hi {
        lo
    } else {
        rng.random_range(lo..=hi)
    }
}

impl RandomizationCfg {
    /// Check every range: each `[lo, hi]` finite and ordered, and its two ends valid physics
    /// (the simulator's own bounds, [`PhysicsVariation::validate`]; `base_mass_kg`, the model's
    /// base link when known, bounds the mass that may be removed); `decimation` bounds the delay.
    pub fn validate(&self, decimation: u32, base_mass_kg: Option<f32>) -> Result<(), ConfigError> {
        let bad = |key: &str, why: String| {
            Err(ConfigError::Invalid(format!("randomization.{key} {why}")))
        };
        for (key, [lo, hi]) in [
            ("friction", self.friction),
            ("motor_strength", self.motor_strength),
            ("kp_scale", self.kp_scale),
            ("kd_scale", self.kd_scale),
            ("base_added_mass_kg", self.base_added_mass_kg),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return bad(key, format!("= [{lo}, {hi}] must be finite with lo <= hi"));
            }
        }
        if let Some(v) = self
            .base_com_offset_m
            .iter()
            .find(|v| !(v.is_finite() && **v >= 0.0))
        {
            return bad(
                "base_com_offset_m",
                format!("has {v}: each half-width must be finite and >= 0"),
            );
        }
        for end in self.ends() {
            end.validate(base_mass_kg)
                .map_err(|e| ConfigError::Invalid(format!("randomization: {e}")))?;
        }
        let [d0, d1] = self.action_delay_physics_steps;
        if d0 > d1 || d1 > decimation {
            return bad(
                "action_delay_physics_steps",
                format!("= [{d0}, {d1}] must have lo <= hi <= sim.decimation = {decimation}"),
            );
        }
        if !(self.push_interval_s.is_finite() && self.push_interval_s >= 0.0) {
            return bad(
                "push_interval_s",
                format!("= {} must be finite and >= 0", self.push_interval_s),
            );
        }
        if !(self.push_max_mps.is_finite() && self.push_max_mps >= 0.0) {
            return bad(
                "push_max_mps",
                format!("= {} must be finite and >= 0", self.push_max_mps),
            );
        }
        Ok(())
    }

    /// The two extreme draws: every range at its low end (the centre of mass at `-half-width`),
    /// and at its high end. Each parameter is drawn on its own, so these bound every draw.
    pub fn ends(&self) -> [PhysicsVariation; 2] {
        [0, 1].map(|e| PhysicsVariation {
            friction: Some(self.friction[e]),
            kp_scale: self.kp_scale[e],
            kd_scale: self.kd_scale[e],
            motor_strength: self.motor_strength[e],
            base_added_mass_kg: self.base_added_mass_kg[e],
            base_com_offset_m: self.base_com_offset_m.map(|h| if e == 0 { -h } else { h }),
        })
    }

    /// The parameters of one episode.
    pub fn draw(&self, rng: &mut impl Rng) -> EpisodeDraw {
        let com = self.base_com_offset_m.map(|h| uniform(rng, [-h, h]));
        let variation = PhysicsVariation {
            friction: Some(uniform(rng, self.friction)),
            kp_scale: uniform(rng, self.kp_scale),
            kd_scale: uniform(rng, self.kd_scale),
            motor_strength: uniform(rng, self.motor_strength),
            base_added_mass_kg: uniform(rng, self.base_added_mass_kg),
            base_com_offset_m: com,
        };
        let [d0, d1] = self.action_delay_physics_steps;
        let delay_steps = if d0 == d1 {
            d0
        } else {
            rng.random_range(d0..=d1)
        };
        EpisodeDraw {
            variation,
            delay_steps,
        }
    }

    /// A push: the velocity added to the base, m/s, world frame.
    pub fn push(&self, rng: &mut impl Rng) -> [f32; 3] {
        let m = self.push_max_mps;
        [uniform(rng, [-m, m]), uniform(rng, [-m, m]), 0.0]
    }

    /// Control steps between pushes (0: none).
    pub fn push_every_steps(&self, step_dt_s: f32) -> u32 {
        if self.push_interval_s > 0.0 && self.push_max_mps > 0.0 {
            ((self.push_interval_s / step_dt_s).round() as u32).max(1)
        } else {
            0
        }
    }
}
