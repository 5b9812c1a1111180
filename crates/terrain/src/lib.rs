//! Procedural staircases for stairdog: pure geometry, no physics engine, no RL.
#![warn(missing_docs)]

pub mod piece;

pub use piece::{ColliderPiece, PieceShape, Pose, Surface};
