//! The terrain types and the small discrete choices a level can make (turn side, pyramid sense).

use crate::error::TerrainError;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The four staircase types of the paper: stage 1 trains on `Pyramid`, stage 2 on the others.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TerrainKind {
    /// Concentric square steps around a flat platform (Isaac Lab's pyramid stairs), either sense.
    Pyramid,
    /// Lower floor, one straight flight, upper landing.
    Straight,
    /// A flight, a square landing, a 90 degree turn, a second flight, an upper landing.
    LShaped,
    /// Annular wedge steps around a central column, inside an outer wall.
    Spiral,
}

impl TerrainKind {
    /// Every kind, in a fixed order.
    pub const ALL: [TerrainKind; 4] = [
        TerrainKind::Pyramid,
        TerrainKind::Straight,
        TerrainKind::LShaped,
        TerrainKind::Spiral,
    ];

    /// The lowercase name used by `FromStr`, `Display`, serde and the CLI.
    pub fn name(self) -> &'static str {
        match self {
            TerrainKind::Pyramid => "pyramid",
            TerrainKind::Straight => "straight",
            TerrainKind::LShaped => "lshaped",
            TerrainKind::Spiral => "spiral",
        }
    }

    /// Whether this kind is a stage-2 staircase (entered from `x < 0`, climbed along +x first).
    pub fn is_stair(self) -> bool {
        self != TerrainKind::Pyramid
    }
}

impl fmt::Display for TerrainKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for TerrainKind {
    type Err = TerrainError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        TerrainKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| TerrainError::UnknownKind {
                name: s.to_string(),
            })
    }
}

/// Which way a staircase turns while climbing: the L's 90 degree turn, or the spiral's
/// handedness (`Left` = counter-clockwise seen from above).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Turn {
    /// Turn left (towards +y when climbing along +x); spiral: counter-clockwise.
    Left,
    /// Turn right (towards -y); spiral: clockwise.
    Right,
}

/// A turn side as a level asks for it: fixed, or drawn from the terrain seed (50/50).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TurnChoice {
    /// Drawn from the seed, left or right with equal probability.
    Random,
    /// Always left.
    Left,
    /// Always right.
    Right,
}

/// How a training level sets its flight length (the L's second flight, the spiral's revolutions)
/// or, under `train_width`, its width.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LengthRule {
    /// Interpolated between the easy and hard rows with the level, like the riser (the paper's
    /// curriculum: longer with difficulty).
    #[default]
    Level,
    /// Drawn from each terrain's seed, uniform between the easy and hard rows' lengths, at every
    /// level (ours): low risers also come with long flights, as on the test stairs.
    Uniform,
}

/// Which sense a pyramid is built in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PyramidSense {
    /// Drawn from the seed: inverted with probability `PyramidCfg::inverted_prob`.
    Random,
    /// Platform on top: the robot starts on the platform and walks down and out.
    Platform,
    /// Inverted: the robot starts in the central pit and climbs out.
    Pit,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_list_the_valid_ones() {
        for k in TerrainKind::ALL {
            assert_eq!(k.to_string().parse::<TerrainKind>().unwrap(), k);
        }
        let msg = "stairs".parse::<TerrainKind>().unwrap_err().to_string();
        assert!(msg.contains("\"stairs\""), "{msg}");
        for k in TerrainKind::ALL {
            assert!(msg.contains(k.name()), "{msg}");
        }
    }
}
