//! Procedural staircases for stairdog: pure geometry, no physics engine, no RL.
//!
//! [`generate`] builds one [`Terrain`] of a [`TerrainKind`] at a [`LevelSpec`] from the level
//! tables in [`TerrainCfg`]: static collider [`pieces`](Terrain::pieces) for the simulator
//! (the floor included), an exact [`height_at`](Terrain::height_at), a [`mesh`](Terrain::mesh),
//! the stair [`centerline`](Terrain::centerline), and start and goal sampling.
//!
//! Conventions (world frame, z up, metres, yaw from +x counter-clockwise):
//! - The floor is at z = 0 everywhere outside the stairs.
//! - Stage-2 stairs (straight, L-shaped, spiral) are entered from `x < 0`: the first riser
//!   lies on `x = 0`, centred on `y = 0`, and the flight climbs +x. The centerline starts
//!   `spawn.approach_m` (1.5 m) before it, at `(-1.5, 0)`.
//! - Pyramids are centred on the origin.
//!
//! ```
//! use stairdog_terrain::{generate, LevelSpec, TerrainCfg, TerrainKind};
//! use rand::SeedableRng;
//!
//! let cfg = TerrainCfg::default();
//! let t = generate(TerrainKind::Straight, LevelSpec::Train { level: 9 }, &cfg, 7)?;
//! // The lower floor, then the first tread just past the first riser at x = 0.
//! assert_eq!(t.height_at(-0.5, 0.0), 0.0);
//! assert_eq!(t.height_at(0.15, 0.0), t.params.riser_m);
//! // A robot 0.3 m left of the centerline, 0.4 m up the flight.
//! let p = t.centerline().project(0.4, 0.3);
//! assert!((p.distance - 0.3).abs() < 1e-5);
//! assert!((p.s - (cfg.spawn.approach_m + 0.4)).abs() < 1e-5);
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
//! let start = t.spawn_eval(&mut rng);
//! assert_eq!(start.x, -0.5);
//! let goal = t.sample_goal(&mut rng);
//! assert!(t.height_at(goal.x, goal.y) > 0.0);
//! # Ok::<(), stairdog_terrain::TerrainError>(())
//! ```
#![warn(missing_docs)]

mod centerline;
mod cfg;
mod error;
mod geom;
mod height;
mod kind;
mod levels;
mod lshaped;
mod mesh;
mod params;
pub mod piece;
pub mod preview;
mod pyramid;
mod sampling;
mod spiral;
mod straight;
mod terrain;

pub use centerline::{Centerline, Projection};
pub use cfg::{
    GoalCfg, LShapedCfg, PyramidCfg, SpawnCfg, SpiralCfg, StraightCfg, TerrainCfg, WallCfg,
};
pub use error::TerrainError;
pub use kind::{LengthRule, PyramidSense, TerrainKind, Turn, TurnChoice};
pub use levels::{LShapedLevel, Lerp, PyramidLevel, SpiralLevel, StraightLevel};
pub use mesh::TriMesh;
pub use params::{LevelSpec, ShapeParams, StairParams};
pub use piece::{ColliderPiece, PieceShape, Pose, Surface};
pub use sampling::Pose2;
pub use terrain::{FLOOR_MARGIN_M, Terrain, generate};
