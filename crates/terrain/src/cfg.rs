//! `TerrainCfg`: the training level ranges and test tables of every terrain kind, walls, spawn
//! and goal rules. All of it is data; generators never branch on level numbers.

use crate::kind::{LengthRule, PyramidSense, TurnChoice};
use crate::levels::{LShapedLevel, PyramidLevel, SpiralLevel, StraightLevel};
use serde::{Deserialize, Serialize};

/// Risers of the six test levels of every kind (the paper's 4 to 14 cm).
const TEST_RISERS_M: [f32; 6] = [0.04, 0.06, 0.08, 0.10, 0.12, 0.14];

/// Tread depths of the test levels: off the training value (0.30 m) on both sides.
const TEST_TREADS_M: [f32; 6] = [0.27, 0.33, 0.28, 0.32, 0.27, 0.33];

/// Everything the terrain generators read. Loaded from the `[terrain]` table of the env TOML;
/// unknown keys are an error, missing ones take the defaults below.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TerrainCfg {
    /// Number of training levels per kind; level `l` has difficulty `l / (train_levels - 1)`.
    /// Default 10.
    pub train_levels: usize,
    /// Pyramid stairs (stage 1).
    pub pyramid: PyramidCfg,
    /// Straight stairs.
    pub straight: StraightCfg,
    /// L-shaped stairs.
    pub lshaped: LShapedCfg,
    /// Spiral stairs.
    pub spiral: SpiralCfg,
    /// Walls of the stage-2 stairs.
    pub walls: WallCfg,
    /// Where episodes start on stage-2 stairs.
    pub spawn: SpawnCfg,
    /// Where goals are drawn on stage-2 stairs.
    pub goal: GoalCfg,
}

impl Default for TerrainCfg {
    fn default() -> Self {
        TerrainCfg {
            train_levels: 10,
            pyramid: PyramidCfg::default(),
            straight: StraightCfg::default(),
            lshaped: LShapedCfg::default(),
            spiral: SpiralCfg::default(),
            walls: WallCfg::default(),
            spawn: SpawnCfg::default(),
            goal: GoalCfg::default(),
        }
    }
}

/// Pyramid stairs: training range, test table, start and goal rules.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PyramidCfg {
    /// Training level 0. Default: riser 0 (flat), tread 0.30 m, platform 3 m, tile 8 m, random sense.
    pub easy: PyramidLevel,
    /// Last training level. Default: riser 0.12 m, otherwise as `easy`.
    pub hard: PyramidLevel,
    /// Test levels. Default: risers 0.04..0.14 m, treads 0.27/0.33 m, platforms 2.6..3.4 m,
    /// alternating pit / platform.
    pub test: Vec<PyramidLevel>,
    /// Probability that a `random`-sense pyramid is inverted (pit in the middle). Default 0.5.
    pub inverted_prob: f32,
    /// Training spawns are uniform in a square of this half side around the centre, m
    /// (evaluation spawns at the centre). Yaw is uniform in both. Default 0.3.
    pub spawn_jitter_m: f32,
    /// Goals are drawn at a distance from the centre uniform in this range, m, at a uniform
    /// bearing, with a uniform yaw. Default `[1.5, 3.5]`.
    pub goal_radius_m: [f32; 2],
}

impl Default for PyramidCfg {
    fn default() -> Self {
        let easy = PyramidLevel {
            riser_m: 0.0,
            tread_m: 0.30,
            platform_m: 3.0,
            tile_m: 8.0,
            sense: PyramidSense::Random,
        };
        let hard = PyramidLevel {
            riser_m: 0.12,
            ..easy.clone()
        };
        let platforms = [2.6, 3.4, 2.8, 3.2, 2.6, 3.4];
        let test = (0..6)
            .map(|i| PyramidLevel {
                riser_m: TEST_RISERS_M[i],
                tread_m: TEST_TREADS_M[i],
                platform_m: platforms[i],
                tile_m: 8.0,
                sense: if i % 2 == 0 {
                    PyramidSense::Pit
                } else {
                    PyramidSense::Platform
                },
            })
            .collect();
        PyramidCfg {
            easy,
            hard,
            test,
            inverted_prob: 0.5,
            spawn_jitter_m: 0.3,
            goal_radius_m: [1.5, 3.5],
        }
    }
}

/// Straight stairs: training range and test table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StraightCfg {
    /// Training level 0. Default: riser 0.02 m, tread 0.30 m, width 2.0 m, 4 steps, landing 1.5 m.
    pub easy: StraightLevel,
    /// Last training level. Default: riser 0.12 m, tread 0.30 m, width 1.4 m, 12 steps, landing 1.5 m.
    pub hard: StraightLevel,
    /// Test levels. Default: risers 0.04..0.14 m, treads 0.27/0.33 m, widths between the
    /// training grid's, 8..12 steps, landing 1.6 m.
    pub test: Vec<StraightLevel>,
    /// Side walls and an end wall behind the upper landing. Default true.
    pub walls: bool,
}

impl Default for StraightCfg {
    fn default() -> Self {
        let widths = [1.95, 1.75, 1.55, 1.85, 1.65, 1.45];
        let steps = [8, 10, 9, 11, 10, 12];
        StraightCfg {
            easy: StraightLevel {
                riser_m: 0.02,
                tread_m: 0.30,
                width_m: 2.0,
                steps: 4,
                top_landing_m: 1.5,
            },
            hard: StraightLevel {
                riser_m: 0.12,
                tread_m: 0.30,
                width_m: 1.4,
                steps: 12,
                top_landing_m: 1.5,
            },
            test: (0..6)
                .map(|i| StraightLevel {
                    riser_m: TEST_RISERS_M[i],
                    tread_m: TEST_TREADS_M[i],
                    width_m: widths[i],
                    steps: steps[i],
                    top_landing_m: 1.6,
                })
                .collect(),
            walls: true,
        }
    }
}

/// L-shaped stairs: training range and test table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LShapedCfg {
    /// Training level 0. Default: riser 0.02 m, tread 0.30 m, width 2.0 m, 3 steps, no second
    /// flight (0 m), landing 1.2 m, random turn.
    pub easy: LShapedLevel,
    /// Last training level. Default: riser 0.12 m, tread 0.30 m, width 1.4 m, 6 steps, second
    /// flight 3.0 m, landing 1.2 m, random turn.
    pub hard: LShapedLevel,
    /// Test levels. Default: risers 0.04..0.14 m, treads 0.33/0.27 m, widths 1.45..1.9 m, first
    /// flights of 4..6 steps, second flights 1.0..2.8 m, landing 1.3 m, alternating left/right.
    pub test: Vec<LShapedLevel>,
    /// Side walls along both flights and the landings, and an end wall. Default true.
    pub walls: bool,
    /// Training: the second flight's length, `"level"` (easy to hard with the level) or
    /// `"uniform"` (per terrain, uniform between easy's and hard's, at every level). The test
    /// table is not affected. Default `"level"`.
    pub train_length: LengthRule,
    /// Training: the stair width, `"level"` (easy to hard with the level: narrow stairs only with
    /// high risers) or `"uniform"` (per terrain, uniform between easy's and hard's, at every
    /// level, ours), so that low risers also come between narrow walls, as on the test stairs.
    /// The test table is not affected. Default `"level"`.
    pub train_width: LengthRule,
}

impl Default for LShapedCfg {
    fn default() -> Self {
        let treads = [0.33, 0.27, 0.32, 0.28, 0.33, 0.27];
        let widths = [1.9, 1.7, 1.6, 1.8, 1.5, 1.45];
        let first = [5, 4, 6, 5, 4, 6];
        let second = [1.0, 2.0, 1.6, 2.5, 2.2, 2.8];
        LShapedCfg {
            easy: LShapedLevel {
                riser_m: 0.02,
                tread_m: 0.30,
                width_m: 2.0,
                first_steps: 3,
                second_flight_m: 0.0,
                top_landing_m: 1.2,
                turn: TurnChoice::Random,
            },
            hard: LShapedLevel {
                riser_m: 0.12,
                tread_m: 0.30,
                width_m: 1.4,
                first_steps: 6,
                second_flight_m: 3.0,
                top_landing_m: 1.2,
                turn: TurnChoice::Random,
            },
            test: (0..6)
                .map(|i| LShapedLevel {
                    riser_m: TEST_RISERS_M[i],
                    tread_m: treads[i],
                    width_m: widths[i],
                    first_steps: first[i],
                    second_flight_m: second[i],
                    top_landing_m: 1.3,
                    turn: if i % 2 == 0 {
                        TurnChoice::Left
                    } else {
                        TurnChoice::Right
                    },
                })
                .collect(),
            walls: true,
            train_length: LengthRule::Level,
            train_width: LengthRule::Level,
        }
    }
}

/// Spiral stairs: training range and test table. The central column and the outer wall are
/// always built (they are the spiral's walls).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpiralCfg {
    /// Training level 0. Default: riser 0.02 m, tread 0.30 m, width 2.0 m, column 0.30 m,
    /// 0.2 revolutions, landing 1.0 m, random handedness.
    pub easy: SpiralLevel,
    /// Last training level. Default: riser 0.12 m, tread 0.30 m, width 1.4 m, column 0.30 m,
    /// 0.5 revolutions, landing 1.0 m, random handedness.
    pub hard: SpiralLevel,
    /// Test levels. Default: risers 0.04..0.14 m, treads 0.27/0.33 m, widths 1.45..1.95 m,
    /// columns 0.25..0.45 m, 0.25..0.5 revolutions, landing 1.1 m, alternating handedness.
    pub test: Vec<SpiralLevel>,
    /// Training: the revolutions, `"level"` (easy to hard with the level) or `"uniform"` (per
    /// terrain, uniform between easy's and hard's, at every level). The test table is not
    /// affected. Default `"level"`.
    pub train_length: LengthRule,
    /// Training: the stair width, `"level"` or `"uniform"`, as for the L-shaped stairs (ours).
    /// The test table is not affected. Default `"level"`.
    pub train_width: LengthRule,
}

impl Default for SpiralCfg {
    fn default() -> Self {
        let widths = [1.9, 1.75, 1.55, 1.85, 1.65, 1.45];
        let columns = [0.25, 0.4, 0.35, 0.45, 0.25, 0.4];
        let revolutions = [0.3, 0.25, 0.4, 0.35, 0.5, 0.45];
        SpiralCfg {
            easy: SpiralLevel {
                riser_m: 0.02,
                tread_m: 0.30,
                width_m: 2.0,
                column_radius_m: 0.3,
                revolutions: 0.2,
                top_landing_m: 1.0,
                turn: TurnChoice::Random,
            },
            hard: SpiralLevel {
                riser_m: 0.12,
                tread_m: 0.30,
                width_m: 1.4,
                column_radius_m: 0.3,
                revolutions: 0.5,
                top_landing_m: 1.0,
                turn: TurnChoice::Random,
            },
            test: (0..6)
                .map(|i| SpiralLevel {
                    riser_m: TEST_RISERS_M[i],
                    tread_m: TEST_TREADS_M[i],
                    width_m: widths[i],
                    column_radius_m: columns[i],
                    revolutions: revolutions[i],
                    top_landing_m: 1.1,
                    turn: if i % 2 == 0 {
                        TurnChoice::Right
                    } else {
                        TurnChoice::Left
                    },
                })
                .collect(),
            train_length: LengthRule::Level,
            train_width: LengthRule::Level,
        }
    }
}

/// Walls of the stage-2 stairs (side and end walls, spiral column and outer wall).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WallCfg {
    /// Height of every wall top above the highest walkable surface of the terrain, m. Default 1.0.
    pub height_m: f32,
    /// Wall thickness, m. Default 0.1.
    pub thickness_m: f32,
}

impl Default for WallCfg {
    fn default() -> Self {
        WallCfg {
            height_m: 1.0,
            thickness_m: 0.1,
        }
    }
}

/// Start poses on stage-2 stairs, relative to the middle of the first riser (the origin) and
/// the climbing direction (+x).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpawnCfg {
    /// The centerline starts this far before the first riser, m. Default 1.5.
    pub approach_m: f32,
    /// Training: distance before the first riser, uniform in this range, m. Default `[0.3, 1.0]`.
    pub train_distance_m: [f32; 2],
    /// Training: lateral offset uniform in `[-x, x]`, m. Default 0.3.
    pub train_lateral_m: f32,
    /// Training: heading offset from +x uniform in `[-x, x]`, degrees. Default 45.
    pub train_heading_deg: f32,
    /// Evaluation: distance before the first riser, m. Default 0.5 (the paper).
    pub eval_distance_m: f32,
    /// Evaluation: lateral offset uniform in `[-x, x]`, m. Default 0.3 (the paper).
    pub eval_lateral_m: f32,
    /// Evaluation: heading offset uniform in `[-x, x]`, degrees. Default 45 (the paper).
    pub eval_heading_deg: f32,
}

impl Default for SpawnCfg {
    fn default() -> Self {
        SpawnCfg {
            approach_m: 1.5,
            train_distance_m: [0.3, 1.0],
            train_lateral_m: 0.3,
            train_heading_deg: 45.0,
            eval_distance_m: 0.5,
            eval_lateral_m: 0.3,
            eval_heading_deg: 45.0,
        }
    }
}

/// Goal poses on stage-2 stairs: on the centerline's stair part (first riser to its end),
/// shifted sideways a little, yaw along the centerline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GoalCfg {
    /// Arc-length fraction of the stair part (0 = first riser, 1 = centerline end) the goal is
    /// drawn in, uniformly. Default `[0.5, 1.0]`: the upper flight(s) and the top landing.
    pub s_frac: [f32; 2],
    /// Lateral offset from the centerline, uniform in `[-x, x]`, m. Default 0.1.
    pub lateral_m: f32,
    /// The centerline (and so every goal) ends this far before the end of the top landing, m.
    /// Default 0.4.
    pub end_margin_m: f32,
    /// Goals closer than this to a step edge or wall are redrawn, m. Default 0.05.
    pub edge_margin_m: f32,
}

impl Default for GoalCfg {
    fn default() -> Self {
        GoalCfg {
            s_frac: [0.5, 1.0],
            lateral_m: 0.1,
            end_margin_m: 0.4,
            edge_margin_m: 0.05,
        }
    }
}
