//! Static collider pieces: the contract between the terrain generators and the simulator.

use serde::{Deserialize, Serialize};

/// A rigid placement in the world frame (z up): translation in metres and a unit quaternion
/// `[x, y, z, w]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Translation, metres.
    pub translation: [f32; 3],
    /// Rotation as a unit quaternion `[x, y, z, w]`.
    pub rotation: [f32; 4],
}

impl Pose {
    /// The identity placement.
    pub const IDENTITY: Pose = Pose {
        translation: [0.0; 3],
        rotation: [0.0, 0.0, 0.0, 1.0],
    };

    /// A pure translation.
    pub fn from_translation(t: [f32; 3]) -> Self {
        Pose {
            translation: t,
            rotation: [0.0, 0.0, 0.0, 1.0],
        }
    }

    /// A translation followed by a rotation of `yaw_rad` about +z.
    pub fn from_translation_yaw(t: [f32; 3], yaw_rad: f32) -> Self {
        let (s, c) = (0.5 * yaw_rad).sin_cos();
        Pose {
            translation: t,
            rotation: [0.0, 0.0, s, c],
        }
    }
}

/// What a static piece of terrain is made of, for the contact penalty groups of the
/// environment: treads/risers are walked on, walls and columns are obstacles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Surface {
    /// Floors, landings, treads and risers.
    Ground,
    /// Side walls, spiral outer wall and central column.
    Wall,
}

/// The shape of one static collider.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum PieceShape {
    /// A box with the given half extents (metres) along its local axes.
    Cuboid {
        /// Half extents `[hx, hy, hz]`, metres.
        half_extents: [f32; 3],
    },
    /// The convex hull of these points (metres, in the piece's local frame).
    ConvexHull {
        /// Hull points; at least 4, not coplanar.
        points: Vec<[f32; 3]>,
    },
    /// A triangle mesh (optional; generators prefer cuboids and hulls, which collide faster).
    TriMesh {
        /// Vertices, metres, local frame.
        vertices: Vec<[f32; 3]>,
        /// Triangles as vertex indices, counter-clockwise seen from outside.
        indices: Vec<[u32; 3]>,
    },
}

/// One static collider of a terrain: a shape placed in the world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ColliderPiece {
    /// The shape, in its local frame.
    pub shape: PieceShape,
    /// Where the local frame sits in the world.
    pub pose: Pose,
    /// Ground or wall.
    pub surface: Surface,
}
