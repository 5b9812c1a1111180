//! Level rows: the parameters of one level of one terrain kind, as `TerrainCfg` holds them.
//!
//! Training levels are a [`Lerp`] between an `easy` and a `hard` row at difficulty
//! `d = level / (train_levels - 1)`; test levels are explicit rows. A row is always given in
//! full in config files (no per-field defaults), so a test table reads as what it builds.

use crate::kind::{PyramidSense, TurnChoice};
use serde::{Deserialize, Serialize};

/// One pyramid-stairs level (stage 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PyramidLevel {
    /// Step height, m (0 = flat).
    pub riser_m: f32,
    /// Depth of each square ring, m.
    pub tread_m: f32,
    /// Side of the central square platform (or pit), m.
    pub platform_m: f32,
    /// Side of the square tile, m; rings are added until the next would not fit.
    pub tile_m: f32,
    /// Platform on top, inverted (pit), or drawn from the seed.
    pub sense: PyramidSense,
}

/// One straight-stairs level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StraightLevel {
    /// Step height, m.
    pub riser_m: f32,
    /// Tread depth (riser to riser), m.
    pub tread_m: f32,
    /// Clear width between the side walls, m.
    pub width_m: f32,
    /// Number of risers from the lower floor to the upper landing.
    pub steps: usize,
    /// Length of the upper landing past the last riser, m.
    pub top_landing_m: f32,
}

/// One L-shaped-stairs level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LShapedLevel {
    /// Step height, m.
    pub riser_m: f32,
    /// Tread depth, m.
    pub tread_m: f32,
    /// Clear width of both flights; the turn landing is a `width_m` square, m.
    pub width_m: f32,
    /// Risers of the first flight (lower floor to turn landing).
    pub first_steps: usize,
    /// Length of the flight after the turn, m: it gets `round(second_flight_m / tread_m)`
    /// risers (0 = the upper landing is level with the turn landing).
    pub second_flight_m: f32,
    /// Length of the upper landing past the last riser, m.
    pub top_landing_m: f32,
    /// Turn left, right, or drawn from the seed.
    pub turn: TurnChoice,
}

/// One spiral-stairs level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpiralLevel {
    /// Step height, m.
    pub riser_m: f32,
    /// Wanted tread depth along the mid radius, m; the step count is rounded so the steps fill
    /// `revolutions` exactly, and the resolved `StairParams::tread_m` is the depth built.
    pub tread_m: f32,
    /// Radial width from the column to the outer wall, m.
    pub width_m: f32,
    /// Radius of the central column, m.
    pub column_radius_m: f32,
    /// Turns from the first riser to the last riser (start of the top landing), revolutions.
    pub revolutions: f32,
    /// Length of the top landing along the mid radius, m.
    pub top_landing_m: f32,
    /// Handedness: left = counter-clockwise seen from above; or drawn from the seed.
    pub turn: TurnChoice,
}

/// Interpolation between an easy and a hard level row at difficulty `d` in `[0, 1]`: reals are
/// interpolated, counts rounded to the nearest integer, and discrete choices taken from `easy`
/// below `d = 0.5` and from `hard` from there on.
pub trait Lerp {
    /// The row at difficulty `d` (`d = 0` gives `easy`, `d = 1` gives `hard`).
    fn lerp(easy: &Self, hard: &Self, d: f32) -> Self;
}

/// `a` at `d = 0`, `b` at `d = 1`, exactly at both ends.
fn real(a: f32, b: f32, d: f32) -> f32 {
    a * (1.0 - d) + b * d
}

fn count(a: usize, b: usize, d: f32) -> usize {
    real(a as f32, b as f32, d).round() as usize
}

fn pick<T: Copy>(a: T, b: T, d: f32) -> T {
    if d < 0.5 { a } else { b }
}

impl Lerp for PyramidLevel {
    fn lerp(a: &Self, b: &Self, d: f32) -> Self {
        PyramidLevel {
            riser_m: real(a.riser_m, b.riser_m, d),
            tread_m: real(a.tread_m, b.tread_m, d),
            platform_m: real(a.platform_m, b.platform_m, d),
            tile_m: real(a.tile_m, b.tile_m, d),
            sense: pick(a.sense, b.sense, d),
        }
    }
}

impl Lerp for StraightLevel {
    fn lerp(a: &Self, b: &Self, d: f32) -> Self {
        StraightLevel {
            riser_m: real(a.riser_m, b.riser_m, d),
            tread_m: real(a.tread_m, b.tread_m, d),
            width_m: real(a.width_m, b.width_m, d),
            steps: count(a.steps, b.steps, d),
            top_landing_m: real(a.top_landing_m, b.top_landing_m, d),
        }
    }
}

impl Lerp for LShapedLevel {
    fn lerp(a: &Self, b: &Self, d: f32) -> Self {
        LShapedLevel {
            riser_m: real(a.riser_m, b.riser_m, d),
            tread_m: real(a.tread_m, b.tread_m, d),
            width_m: real(a.width_m, b.width_m, d),
            first_steps: count(a.first_steps, b.first_steps, d),
            second_flight_m: real(a.second_flight_m, b.second_flight_m, d),
            top_landing_m: real(a.top_landing_m, b.top_landing_m, d),
            turn: pick(a.turn, b.turn, d),
        }
    }
}

impl Lerp for SpiralLevel {
    fn lerp(a: &Self, b: &Self, d: f32) -> Self {
        SpiralLevel {
            riser_m: real(a.riser_m, b.riser_m, d),
            tread_m: real(a.tread_m, b.tread_m, d),
            width_m: real(a.width_m, b.width_m, d),
            column_radius_m: real(a.column_radius_m, b.column_radius_m, d),
            revolutions: real(a.revolutions, b.revolutions, d),
            top_landing_m: real(a.top_landing_m, b.top_landing_m, d),
            turn: pick(a.turn, b.turn, d),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lerp_hits_both_ends_exactly_and_rounds_counts() {
        let a = StraightLevel {
            riser_m: 0.02,
            tread_m: 0.3,
            width_m: 2.0,
            steps: 4,
            top_landing_m: 1.5,
        };
        let b = StraightLevel {
            riser_m: 0.12,
            tread_m: 0.3,
            width_m: 1.4,
            steps: 12,
            top_landing_m: 1.5,
        };
        assert_eq!(StraightLevel::lerp(&a, &b, 0.0), a);
        assert_eq!(StraightLevel::lerp(&a, &b, 1.0), b);
        let mid = StraightLevel::lerp(&a, &b, 0.3);
        assert_eq!(mid.steps, 6); // 4 + 0.3 * 8 = 6.4
        assert!((mid.riser_m - 0.05).abs() < 1e-6);
    }

    #[test]
    fn discrete_choices_switch_at_half_difficulty() {
        assert_eq!(
            pick(TurnChoice::Left, TurnChoice::Right, 0.49),
            TurnChoice::Left
        );
        assert_eq!(
            pick(TurnChoice::Left, TurnChoice::Right, 0.5),
            TurnChoice::Right
        );
    }
}
