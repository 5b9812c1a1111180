//! `/eval/step`: one JSON object per control step with the scalars worth plotting, and its JSON
//! Schema (so Foxglove's plot panel can list the fields).

use serde::Serialize;
use serde_json::{Value, json};
use std::collections::BTreeMap;

/// Topic of the per-step scalars.
pub const TOPIC: &str = "/eval/step";
/// Schema name of the per-step scalars.
pub const SCHEMA_NAME: &str = "stairdog.EvalStep";

/// The per-step record.
#[derive(Clone, Debug, Serialize)]
pub struct StepScalars<'a> {
    /// Episode number within the (stair type, level).
    pub episode: usize,
    /// Control steps since the episode started.
    pub step: u32,
    /// Time since the episode started, s.
    pub t_s: f64,
    /// Stair type.
    pub terrain: &'a str,
    /// Test level, 1-based.
    pub level: usize,
    /// Riser height of the level, m.
    pub riser_m: f32,
    /// Total reward of the step.
    pub reward: f32,
    /// Weighted reward of each active term for the step.
    pub reward_terms: BTreeMap<&'a str, f32>,
    /// Joint torques, N m, in joint order.
    pub tau_nm: [f32; 12],
    /// Mechanical power, mean over the step of sum |tau * qd|, W.
    pub power_w: f32,
    /// Signed mechanical power, mean over the step of sum tau * qd, W.
    pub signed_power_w: f32,
    /// Horizontal distance from the base to the goal, m.
    pub goal_distance_m: f32,
    /// |goal yaw - base yaw|, rad.
    pub heading_error_rad: f32,
    /// Horizontal distance from the base to the stair centerline, m.
    pub centerline_distance_m: f32,
    /// Base height above the floor, m.
    pub base_height_m: f32,
    /// Horizontal base speed, m/s.
    pub speed_mps: f32,
    /// The base is within the goal's position and yaw tolerance.
    pub in_goal: bool,
    /// This is the last step of the episode.
    pub done: bool,
    /// The episode reached its goal (known at its last step; false before).
    pub success: bool,
    /// Why the episode ended (`fall`, `time_out`, `success`, `non_finite`; `null` before).
    pub end_reason: Option<&'a str>,
}

/// The JSON Schema of [`StepScalars`] for the active reward terms `terms`.
pub fn schema(terms: &[&str]) -> Vec<u8> {
    let num = json!({"type": "number"});
    let terms_obj: serde_json::Map<String, Value> =
        terms.iter().map(|t| (t.to_string(), num.clone())).collect();
    let properties = json!({
        "episode": {"type": "integer", "description": "episode number within the (stair type, level)"},
        "step": {"type": "integer", "description": "control steps since the episode started"},
        "t_s": {"type": "number", "description": "time since the episode started, s"},
        "terrain": {"type": "string"},
        "level": {"type": "integer", "description": "test level, 1-based"},
        "riser_m": {"type": "number"},
        "reward": {"type": "number"},
        "reward_terms": {
            "type": "object",
            "properties": terms_obj,
            "required": terms,
            "additionalProperties": false,
        },
        "tau_nm": {"type": "array", "items": num, "minItems": 12, "maxItems": 12},
        "power_w": {"type": "number", "description": "mean over the step of sum |tau*qd|, W"},
        "signed_power_w": {"type": "number", "description": "mean over the step of sum tau*qd, W"},
        "goal_distance_m": {"type": "number"},
        "heading_error_rad": {"type": "number"},
        "centerline_distance_m": {"type": "number"},
        "base_height_m": {"type": "number"},
        "speed_mps": {"type": "number"},
        "in_goal": {"type": "boolean"},
        "done": {"type": "boolean"},
        "success": {"type": "boolean"},
        "end_reason": {"type": ["string", "null"], "enum": ["fall", "time_out", "success", "non_finite", null]},
    });
    let required: Vec<&String> = properties
        .as_object()
        .map(|o| o.keys().collect())
        .unwrap_or_default();
    let schema = json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": SCHEMA_NAME,
        "type": "object",
        "properties": properties,
        "required": required,
        "additionalProperties": false,
    });
    serde_json::to_vec(&schema).expect("a JSON value serialises")
}
