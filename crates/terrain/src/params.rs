//! Level resolution: from `(kind, level spec, cfg, seed)` to the validated [`StairParams`] a
//! generator builds.

use crate::cfg::TerrainCfg;
use crate::error::TerrainError;
use crate::kind::{LengthRule, PyramidSense, TerrainKind, Turn, TurnChoice};
use crate::levels::Lerp;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f32::consts::{FRAC_PI_2, PI, TAU};

/// Which level of a kind to build. Levels are 0-based.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LevelSpec {
    /// Training level `0..TerrainCfg::train_levels` (10 by default).
    Train {
        /// Level index; difficulty is `level / (train_levels - 1)`.
        level: usize,
    },
    /// Test level `0..6` (the length of the kind's test table).
    Test {
        /// Row of the kind's test table.
        level: usize,
    },
}

/// The resolved parameters of one generated terrain: what was built, serialisable for logs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StairParams {
    /// The level this was built for.
    pub spec: LevelSpec,
    /// Training difficulty in `[0, 1]`; `None` for test levels.
    pub difficulty: Option<f32>,
    /// The generation seed.
    pub seed: u64,
    /// Step height, m.
    pub riser_m: f32,
    /// Tread depth, m (spiral: along the mid radius).
    pub tread_m: f32,
    /// Clear stair width, m (pyramid: side of the central platform or pit).
    pub width_m: f32,
    /// Risers between the lowest and the highest walkable surface.
    pub steps: usize,
    /// Height of the highest walkable surface above the floor, m (`steps * riser_m`).
    pub total_rise_m: f32,
    /// Whether walls were built (always for spiral, never for pyramid).
    pub walls: bool,
    /// Kind-specific parameters.
    pub shape: ShapeParams,
}

/// The parameters only one kind has.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShapeParams {
    /// Pyramid stairs centred on the origin.
    Pyramid {
        /// Tile side, m.
        tile_m: f32,
        /// Platform (or pit) side, m.
        platform_m: f32,
        /// Number of square rings of depth `tread_m` around the platform (= `steps`).
        rings: usize,
        /// Pit in the middle (climb out) instead of a platform on top (walk down).
        inverted: bool,
    },
    /// Straight stairs.
    Straight {
        /// Upper landing length past the last riser, m.
        top_landing_m: f32,
    },
    /// L-shaped stairs.
    LShaped {
        /// Risers of the first flight.
        first_steps: usize,
        /// Risers of the flight after the turn (0: the upper landing is level with the turn).
        second_steps: usize,
        /// Upper landing length past the last riser, m.
        top_landing_m: f32,
        /// Turn direction.
        turn: Turn,
    },
    /// Spiral stairs.
    Spiral {
        /// Column radius = inner radius of the treads, m.
        column_radius_m: f32,
        /// Outer radius of the treads (inner face of the outer wall), m.
        outer_radius_m: f32,
        /// Turns from the first to the last riser, revolutions.
        revolutions: f32,
        /// Angle of one tread, rad.
        step_angle_rad: f32,
        /// Length of the top landing along the mid radius, m.
        top_landing_m: f32,
        /// Angle of the top landing, rad.
        landing_angle_rad: f32,
        /// Handedness (left = counter-clockwise seen from above).
        turn: Turn,
    },
}

impl StairParams {
    /// Side of the L turn or spiral handedness; `None` for pyramid and straight.
    pub fn turn(&self) -> Option<Turn> {
        match self.shape {
            ShapeParams::LShaped { turn, .. } | ShapeParams::Spiral { turn, .. } => Some(turn),
            _ => None,
        }
    }
}

/// The most steps (or pyramid rings, or spiral treads) a staircase may have: every one is a
/// collider and a mesh piece, and a config value must not be able to ask for billions.
pub const MAX_STEPS: usize = 200;

/// The largest length (or other size) a staircase parameter may have, m: beyond it the
/// geometry's arithmetic leaves f32's useful range.
pub const MAX_LENGTH_M: f32 = 100.0;

/// Resolve and validate the parameters of one terrain.
pub(crate) fn resolve(
    kind: TerrainKind,
    spec: LevelSpec,
    cfg: &TerrainCfg,
    seed: u64,
) -> Result<StairParams, TerrainError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (difficulty, path) = match spec {
        LevelSpec::Train { level } => {
            let n = cfg.train_levels;
            if level >= n {
                return Err(TerrainError::LevelOutOfRange {
                    kind,
                    table: "train",
                    level,
                    count: n,
                });
            }
            let d = if n > 1 {
                level as f32 / (n - 1) as f32
            } else {
                1.0
            };
            // A level between the two ends is their interpolation: check the ends first, so
            // that a bad value is reported at the key that holds it.
            let last = n - 1;
            if 0 < level && level < last {
                resolve(kind, LevelSpec::Train { level: 0 }, cfg, seed)?;
                resolve(kind, LevelSpec::Train { level: last }, cfg, seed)?;
            }
            let path = match level {
                0 => format!("{kind}.easy"),
                l if l == last => format!("{kind}.hard"),
                l => format!("{kind}.train[{l}] (between easy and hard)"),
            };
            (Some(d), path)
        }
        LevelSpec::Test { level } => (None, format!("{kind}.test[{level}]")),
    };
    let v = Check { path: &path };
    let base = |riser_m, tread_m, width_m, steps: usize, walls, shape| StairParams {
        spec,
        difficulty,
        seed,
        riser_m,
        tread_m,
        width_m,
        steps,
        total_rise_m: steps as f32 * riser_m,
        walls,
        shape,
    };
    match kind {
        TerrainKind::Pyramid => {
            let c = &cfg.pyramid;
            let l = row(kind, spec, difficulty, &c.easy, &c.hard, &c.test)?;
            v.non_negative("riser_m", l.riser_m)?;
            v.positive("tread_m", l.tread_m)?;
            v.positive("platform_m", l.platform_m)?;
            v.positive("tile_m", l.tile_m)?;
            v.unit("inverted_prob", c.inverted_prob)?;
            let rings = ((0.5 * (l.tile_m - l.platform_m)) / l.tread_m + 1e-4).floor();
            if rings.is_nan() || rings < 1.0 {
                return Err(v.err(
                    "tile_m",
                    l.tile_m,
                    format!(
                        "leaves no room for one {} m ring around the platform",
                        l.tread_m
                    ),
                ));
            }
            v.at_most("tile_m", l.tile_m, rings, "rings")?;
            let inverted = match l.sense {
                PyramidSense::Platform => false,
                PyramidSense::Pit => true,
                PyramidSense::Random => rng.random_bool(c.inverted_prob as f64),
            };
            let rings = rings as usize;
            let shape = ShapeParams::Pyramid {
                tile_m: l.tile_m,
                platform_m: l.platform_m,
                rings,
                inverted,
            };
            Ok(base(
                l.riser_m,
                l.tread_m,
                l.platform_m,
                rings,
                false,
                shape,
            ))
        }
        TerrainKind::Straight => {
            let c = &cfg.straight;
            let l = row(kind, spec, difficulty, &c.easy, &c.hard, &c.test)?;
            v.flight(l.riser_m, l.tread_m, l.width_m)?;
            v.at_least_one("steps", l.steps)?;
            v.positive("top_landing_m", l.top_landing_m)?;
            let shape = ShapeParams::Straight {
                top_landing_m: l.top_landing_m,
            };
            Ok(base(
                l.riser_m, l.tread_m, l.width_m, l.steps, c.walls, shape,
            ))
        }
        TerrainKind::LShaped => {
            let c = &cfg.lshaped;
            let mut l = row(kind, spec, difficulty, &c.easy, &c.hard, &c.test)?;
            let turn = draw_turn(l.turn, &mut rng);
            let ends = [c.easy.second_flight_m, c.hard.second_flight_m];
            draw_length(c.train_length, spec, ends, &mut l.second_flight_m, &mut rng);
            let widths = [c.easy.width_m, c.hard.width_m];
            draw_length(c.train_width, spec, widths, &mut l.width_m, &mut rng);
            v.flight(l.riser_m, l.tread_m, l.width_m)?;
            v.at_least_one("first_steps", l.first_steps)?;
            v.non_negative("second_flight_m", l.second_flight_m)?;
            v.positive("top_landing_m", l.top_landing_m)?;
            let second = (l.second_flight_m / l.tread_m).round();
            v.at_most("second_flight_m", l.second_flight_m, second, "steps")?;
            let second_steps = second as usize;
            let shape = ShapeParams::LShaped {
                first_steps: l.first_steps,
                second_steps,
                top_landing_m: l.top_landing_m,
                turn,
            };
            Ok(base(
                l.riser_m,
                l.tread_m,
                l.width_m,
                l.first_steps + second_steps,
                c.walls,
                shape,
            ))
        }
        TerrainKind::Spiral => {
            let c = &cfg.spiral;
            let mut l = row(kind, spec, difficulty, &c.easy, &c.hard, &c.test)?;
            let turn = draw_turn(l.turn, &mut rng);
            let ends = [c.easy.revolutions, c.hard.revolutions];
            draw_length(c.train_length, spec, ends, &mut l.revolutions, &mut rng);
            let widths = [c.easy.width_m, c.hard.width_m];
            draw_length(c.train_width, spec, widths, &mut l.width_m, &mut rng);
            v.flight(l.riser_m, l.tread_m, l.width_m)?;
            v.positive("column_radius_m", l.column_radius_m)?;
            v.positive("revolutions", l.revolutions)?;
            v.positive("top_landing_m", l.top_landing_m)?;
            let mid = l.column_radius_m + 0.5 * l.width_m;
            let flight_rad = TAU * l.revolutions;
            let treads = ((flight_rad * mid) / l.tread_m).round().max(1.0);
            v.at_most("revolutions", l.revolutions, treads, "treads")?;
            let treads = treads as usize;
            let step_angle_rad = flight_rad / treads as f32;
            if step_angle_rad > FRAC_PI_2 {
                return Err(v.err(
                    "revolutions",
                    l.revolutions,
                    format!(
                        "gives {treads} tread(s) of {:.0} degrees; a wedge may span at most 90",
                        step_angle_rad.to_degrees()
                    ),
                ));
            }
            let landing_angle_rad = l.top_landing_m / mid;
            // The straight approach (x < 0) occupies the quarter turn before the first riser:
            // the flight, the top landing and the end wall (its angle at the column) must end
            // before it, or the wedges would overlap the approach and wrap onto themselves.
            let span = flight_rad + landing_angle_rad + cfg.walls.thickness_m / l.column_radius_m;
            if span > 1.5 * PI {
                return Err(v.err(
                    "revolutions",
                    l.revolutions,
                    format!(
                        "flight + top landing ({} m) + end wall span {:.3} revolutions, more than the 0.75 that leave the approach free",
                        l.top_landing_m,
                        span / TAU
                    ),
                ));
            }
            let shape = ShapeParams::Spiral {
                column_radius_m: l.column_radius_m,
                outer_radius_m: l.column_radius_m + l.width_m,
                revolutions: l.revolutions,
                step_angle_rad,
                top_landing_m: l.top_landing_m,
                landing_angle_rad,
                turn,
            };
            Ok(base(
                l.riser_m,
                mid * step_angle_rad,
                l.width_m,
                treads + 1,
                true,
                shape,
            ))
        }
    }
}

/// The level row: interpolated for training, looked up for test.
fn row<T: Lerp + Clone>(
    kind: TerrainKind,
    spec: LevelSpec,
    d: Option<f32>,
    easy: &T,
    hard: &T,
    test: &[T],
) -> Result<T, TerrainError> {
    match (spec, d) {
        (LevelSpec::Train { .. }, Some(d)) => Ok(T::lerp(easy, hard, d)),
        (LevelSpec::Test { level }, _) => {
            test.get(level)
                .cloned()
                .ok_or(TerrainError::LevelOutOfRange {
                    kind,
                    table: "test",
                    level,
                    count: test.len(),
                })
        }
        (LevelSpec::Train { .. }, None) => unreachable!("training levels always have a difficulty"),
    }
}

/// Under [`LengthRule::Uniform`], on a training level, replace the level's `length` (a flight
/// length or the width) by a draw uniform between the easy and hard rows' `ends`, from the
/// terrain's seed; otherwise leave it and draw nothing. Called after the turn is drawn (the width
/// after the length), so a seed's turn, and its length under the length rule, are the same
/// whichever rule the later draws use.
fn draw_length(
    rule: LengthRule,
    spec: LevelSpec,
    ends: [f32; 2],
    length: &mut f32,
    rng: &mut impl Rng,
) {
    if let (LengthRule::Uniform, LevelSpec::Train { .. }) = (rule, spec) {
        let u: f32 = rng.random();
        *length = ends[0] * (1.0 - u) + ends[1] * u;
    }
}

fn draw_turn(choice: TurnChoice, rng: &mut impl Rng) -> Turn {
    match choice {
        TurnChoice::Left => Turn::Left,
        TurnChoice::Right => Turn::Right,
        TurnChoice::Random => {
            if rng.random_bool(0.5) {
                Turn::Left
            } else {
                Turn::Right
            }
        }
    }
}

/// Range checks that name the parameter by its path.
pub(crate) struct Check<'a> {
    pub(crate) path: &'a str,
}

impl Check<'_> {
    pub(crate) fn err(&self, name: &str, value: f32, reason: impl Into<String>) -> TerrainError {
        TerrainError::invalid(format!("{}.{name}", self.path), value, reason)
    }

    pub(crate) fn positive(&self, name: &str, x: f32) -> Result<(), TerrainError> {
        if x > 0.0 && x <= MAX_LENGTH_M {
            Ok(())
        } else {
            Err(self.err(name, x, format!("must be > 0 and <= {MAX_LENGTH_M}")))
        }
    }

    pub(crate) fn non_negative(&self, name: &str, x: f32) -> Result<(), TerrainError> {
        if (0.0..=MAX_LENGTH_M).contains(&x) {
            Ok(())
        } else {
            Err(self.err(name, x, format!("must be in [0, {MAX_LENGTH_M}]")))
        }
    }

    pub(crate) fn unit(&self, name: &str, x: f32) -> Result<(), TerrainError> {
        if (0.0..=1.0).contains(&x) {
            Ok(())
        } else {
            Err(self.err(name, x, "must be in [0, 1]"))
        }
    }

    fn at_least_one(&self, name: &str, n: usize) -> Result<(), TerrainError> {
        if (1..=MAX_STEPS).contains(&n) {
            Ok(())
        } else {
            Err(self.err(name, n as f32, format!("must be in 1..={MAX_STEPS}")))
        }
    }

    /// A count that `name = value` makes (`count` of `what`) stays within [`MAX_STEPS`].
    fn at_most(&self, name: &str, value: f32, count: f32, what: &str) -> Result<(), TerrainError> {
        if count <= MAX_STEPS as f32 {
            Ok(())
        } else {
            Err(self.err(
                name,
                value,
                format!("makes {count} {what}; at most {MAX_STEPS}"),
            ))
        }
    }

    /// `lo <= hi`, both finite and >= 0.
    pub(crate) fn range(&self, name: &str, r: [f32; 2]) -> Result<(), TerrainError> {
        self.non_negative(name, r[0])?;
        self.non_negative(name, r[1])?;
        if r[0] <= r[1] {
            Ok(())
        } else {
            Err(self.err(
                name,
                r[0],
                format!("lower bound above the upper bound {}", r[1]),
            ))
        }
    }

    fn flight(&self, riser_m: f32, tread_m: f32, width_m: f32) -> Result<(), TerrainError> {
        self.non_negative("riser_m", riser_m)?;
        self.positive("tread_m", tread_m)?;
        self.positive("width_m", width_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn train_difficulty_spans_zero_to_one() {
        let cfg = TerrainCfg::default();
        let first = resolve(
            TerrainKind::Straight,
            LevelSpec::Train { level: 0 },
            &cfg,
            1,
        )
        .unwrap();
        let last = resolve(
            TerrainKind::Straight,
            LevelSpec::Train { level: 9 },
            &cfg,
            1,
        )
        .unwrap();
        assert_eq!(first.difficulty, Some(0.0));
        assert_eq!(last.difficulty, Some(1.0));
        assert_eq!((first.riser_m, first.width_m, first.steps), (0.02, 2.0, 4));
        assert_eq!((last.riser_m, last.width_m, last.steps), (0.12, 1.4, 12));
    }

    fn uniform(mut cfg: TerrainCfg) -> TerrainCfg {
        cfg.lshaped.train_length = LengthRule::Uniform;
        cfg.spiral.train_length = LengthRule::Uniform;
        cfg
    }

    fn second_steps(p: &StairParams) -> usize {
        let ShapeParams::LShaped { second_steps, .. } = p.shape else {
            panic!("not an L")
        };
        second_steps
    }

    fn revolutions(p: &StairParams) -> f32 {
        let ShapeParams::Spiral { revolutions, .. } = p.shape else {
            panic!("not a spiral")
        };
        revolutions
    }

    #[test]
    fn uniform_length_gives_short_and_long_flights_at_every_training_level() {
        let (level, uni) = (TerrainCfg::default(), uniform(TerrainCfg::default()));
        for lv in [0, 4, 9] {
            let spec = LevelSpec::Train { level: lv };
            let ls: Vec<_> = (0..64)
                .map(|s| resolve(TerrainKind::LShaped, spec, &uni, s).unwrap())
                .collect();
            let steps: Vec<usize> = ls.iter().map(second_steps).collect();
            // Easy has no second flight, hard 3.0 m = 10 treads of 0.3 m.
            assert!(*steps.iter().min().unwrap() <= 1, "level {lv}: {steps:?}");
            assert!(*steps.iter().max().unwrap() >= 9, "level {lv}: {steps:?}");
            let by_level = resolve(TerrainKind::LShaped, spec, &level, 0).unwrap();
            for p in &ls {
                // Only the length moves: riser, width and first flight follow the level.
                assert_eq!((p.riser_m, p.width_m), (by_level.riser_m, by_level.width_m));
            }
            let revs: Vec<f32> = (0..64)
                .map(|s| revolutions(&resolve(TerrainKind::Spiral, spec, &uni, s).unwrap()))
                .collect();
            let (lo, hi) = revs
                .iter()
                .fold((f32::MAX, f32::MIN), |(a, b), &r| (a.min(r), b.max(r)));
            assert!(
                lo >= 0.2 - 1e-6 && hi <= 0.5 + 1e-6,
                "level {lv}: {lo}..{hi}"
            );
            assert!(lo < 0.26 && hi > 0.44, "level {lv}: {lo}..{hi}");
        }
    }

    #[test]
    fn uniform_length_keeps_each_seeds_turn_and_leaves_the_test_levels_alone() {
        let (level, uni) = (TerrainCfg::default(), uniform(TerrainCfg::default()));
        for kind in [TerrainKind::LShaped, TerrainKind::Spiral] {
            for s in 0..16 {
                let spec = LevelSpec::Train { level: 3 };
                let (a, b) = (resolve(kind, spec, &level, s), resolve(kind, spec, &uni, s));
                assert_eq!(
                    a.unwrap().turn(),
                    b.as_ref().unwrap().turn(),
                    "{kind} seed {s}"
                );
                assert_eq!(b.unwrap(), resolve(kind, spec, &uni, s).unwrap(), "seeded");
                let test = LevelSpec::Test { level: 2 };
                assert_eq!(resolve(kind, test, &level, s), resolve(kind, test, &uni, s));
            }
        }
    }

    #[test]
    fn uniform_width_gives_narrow_and_wide_stairs_at_every_training_level() {
        let level = TerrainCfg::default();
        let mut uni = TerrainCfg::default();
        uni.lshaped.train_width = LengthRule::Uniform;
        uni.spiral.train_width = LengthRule::Uniform;
        for kind in [TerrainKind::LShaped, TerrainKind::Spiral] {
            for lv in [0, 4, 9] {
                let spec = LevelSpec::Train { level: lv };
                let by_level = resolve(kind, spec, &level, 0).unwrap();
                let ws: Vec<f32> = (0..64)
                    .map(|s| {
                        let p = resolve(kind, spec, &uni, s).unwrap();
                        // Only the width moves: the riser, the turn and the lengths stay the
                        // seed's under the level rule.
                        let q = resolve(kind, spec, &level, s).unwrap();
                        assert_eq!(p.riser_m, by_level.riser_m, "{kind} level {lv}");
                        assert_eq!(p.turn(), q.turn(), "{kind} level {lv} seed {s}");
                        if kind == TerrainKind::LShaped {
                            assert_eq!(second_steps(&p), second_steps(&q), "level {lv} seed {s}");
                        } else {
                            assert_eq!(revolutions(&p), revolutions(&q), "level {lv} seed {s}");
                        }
                        p.width_m
                    })
                    .collect();
                let (lo, hi) = ws
                    .iter()
                    .fold((f32::MAX, f32::MIN), |(a, b), &w| (a.min(w), b.max(w)));
                // Easy 2.0 m, hard 1.4 m.
                assert!(
                    lo >= 1.4 - 1e-6 && hi <= 2.0 + 1e-6,
                    "{kind} level {lv}: {lo}..{hi}"
                );
                assert!(lo < 1.5 && hi > 1.9, "{kind} level {lv}: {lo}..{hi}");
                let test = LevelSpec::Test { level: 2 };
                assert_eq!(resolve(kind, test, &level, 5), resolve(kind, test, &uni, 5));
            }
        }
    }

    #[test]
    fn spiral_steps_fill_the_revolutions_exactly() {
        let cfg = TerrainCfg::default();
        let p = resolve(TerrainKind::Spiral, LevelSpec::Train { level: 9 }, &cfg, 3).unwrap();
        let ShapeParams::Spiral {
            step_angle_rad,
            revolutions,
            ..
        } = p.shape
        else {
            panic!()
        };
        let treads = (p.steps - 1) as f32;
        assert!((treads * step_angle_rad - TAU * revolutions).abs() < 1e-5);
        assert!((p.tread_m - 0.3).abs() < 0.03, "{}", p.tread_m);
    }
}
