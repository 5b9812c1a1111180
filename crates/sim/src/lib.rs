//! Rapier multibody simulation of the Unitree Go2 in many independent worlds. Knows joints,
//! contacts and torques; knows nothing of rewards or episodes.
//!
//! The robot is loaded from URDF ([`RobotModel`]) with fixed links merged into 13 rigid bodies,
//! and simulated as one reduced-coordinates multibody with a free base (18 DoF). Joint torques
//! come from a PD law clipped by a DC-motor curve ([`Actuator`]), computed here and applied as
//! generalised forces, so the torque of every joint is known exactly. Terrain arrives as
//! static collider pieces ([`TerrainShapes`]), shared by all worlds. [`WorldBatch`] steps many
//! [`World`]s in parallel, with results independent of the thread count.
//!
//! ```
//! use stairdog_sim::{fixtures, ResetState, RobotModel, SimCfg, StepStatus, TerrainShapes, World};
//!
//! let model = RobotModel::go2()?;
//! let ground = TerrainShapes::new(&fixtures::flat_ground())?;
//! let mut world = World::new(model.clone(), &SimCfg::default());
//! world.set_terrain(&ground);
//! world.reset(&ResetState::standing(&model, [0.0, 0.0, 0.34]));
//! world.set_joint_targets(&model.default_pose());
//! for _ in 0..50 {
//!     assert_eq!(world.step(), StepStatus::Ok); // 50 control steps = 1 s
//! }
//! let s = world.state();
//! assert!(s.contact.feet.iter().all(|&c| c) && !s.contact.base);
//! assert!((0.25..0.33).contains(&s.base_pos[2]));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

mod actuator;
mod batch;
mod cfg;
mod contacts;
mod error;
pub mod fidelity;
pub mod fixtures;
mod frames;
mod inertia;
mod model;
mod physics;
mod state;
mod terrain_shapes;
mod urdf;
mod variation;
mod world;

#[cfg(test)]
mod alloc_count;

pub use actuator::{Actuator, Drive, Spring};
pub use batch::WorldBatch;
pub use cfg::{PdMode, SimCfg};
pub use error::{ModelError, SimError};
pub use model::{
    CollisionShape, Foot, JOINT_NAMES, Joint, LEGS, Link, LinkGroup, NUM_BODIES, NUM_JOINTS,
    Primitive, RobotModel,
};
pub use stairdog_terrain::Pose;
pub use state::{Contacts, ResetState, RobotState, StepStatus};
pub use terrain_shapes::TerrainShapes;
pub use variation::PhysicsVariation;
pub use world::World;
