//! Small terrains and open-loop gaits for tests and benchmarks, built directly from collider
//! pieces. Training terrains come from `stairdog-terrain`'s generators, not from here.

use stairdog_terrain::{ColliderPiece, PieceShape, Pose, Surface};

use crate::model::{NUM_JOINTS, RobotModel};
use crate::state::ResetState;
use crate::world::World;

/// Half extent of the ground slab, metres (a 100 m x 100 m floor).
const GROUND_HALF_M: f32 = 50.0;

/// A 1 m thick slab whose top is the plane z = 0.
pub fn flat_ground() -> Vec<ColliderPiece> {
    vec![ColliderPiece {
        shape: PieceShape::Cuboid {
            half_extents: [GROUND_HALF_M, GROUND_HALF_M, 0.5],
        },
        pose: Pose::from_translation([0.0, 0.0, -0.5]),
        surface: Surface::Ground,
    }]
}

/// A straight staircase going up along +x, centred on y = 0, on the flat ground: step `k`
/// (from 0) is a solid block from the floor to `(k + 1) * riser_m`; the top step carries a
/// landing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TestStairs {
    /// x of the first riser, metres.
    pub start_x_m: f32,
    /// Number of steps.
    pub steps: usize,
    /// Riser height, metres.
    pub riser_m: f32,
    /// Tread depth, metres.
    pub tread_m: f32,
    /// Width along y, metres.
    pub width_m: f32,
    /// Depth of the landing on the top step, metres.
    pub landing_m: f32,
}

impl Default for TestStairs {
    /// 10 steps of 0.10 m x 0.30 m, 1.5 m wide, starting at x = 0.6 m, 1 m landing.
    fn default() -> Self {
        TestStairs {
            start_x_m: 0.6,
            steps: 10,
            riser_m: 0.10,
            tread_m: 0.30,
            width_m: 1.5,
            landing_m: 1.0,
        }
    }
}

impl TestStairs {
    /// The ground slab and one cuboid per step.
    pub fn pieces(&self) -> Vec<ColliderPiece> {
        let mut pieces = flat_ground();
        for k in 0..self.steps {
            let top = (k + 1) as f32 * self.riser_m;
            let depth = if k + 1 == self.steps {
                self.tread_m + self.landing_m
            } else {
                self.tread_m
            };
            let x = self.start_x_m + k as f32 * self.tread_m + depth / 2.0;
            pieces.push(ColliderPiece {
                shape: PieceShape::Cuboid {
                    half_extents: [depth / 2.0, self.width_m / 2.0, top / 2.0],
                },
                pose: Pose::from_translation([x, 0.0, top / 2.0]),
                surface: Surface::Ground,
            });
        }
        pieces
    }

    /// Height of the top surface at `(x, y)`, metres.
    pub fn height_at(&self, x: f32, y: f32) -> f32 {
        let end = self.start_x_m + self.steps as f32 * self.tread_m + self.landing_m;
        if x < self.start_x_m || x > end || y.abs() > self.width_m / 2.0 {
            return 0.0;
        }
        let k = (((x - self.start_x_m) / self.tread_m) as usize).min(self.steps - 1);
        (k + 1) as f32 * self.riser_m
    }
}

/// Open-loop gaits around the default pose, for benchmarks and tests that need contacts to
/// come and go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Gait {
    /// Hold the default pose.
    Stand,
    /// Diagonal legs (FL+RR, FR+RL) swing in anti-phase at 3 Hz, feet lifted in swing.
    Trot,
    /// Marching in place at 2 Hz: diagonal pairs lift their feet alternately.
    March,
}

impl Gait {
    /// Joint targets at time `t_s`.
    pub fn targets(self, model: &RobotModel, t_s: f32) -> [f32; NUM_JOINTS] {
        let mut q = model.default_pose();
        let (freq_hz, thigh_amp, lift) = match self {
            Gait::Stand => return q,
            Gait::Trot => (3.0, 0.2, 0.4),
            Gait::March => (2.0, 0.0, 0.3),
        };
        for leg in 0..4 {
            // FL and RR in phase, FR and RL half a period later.
            let offset = if leg == 0 || leg == 3 {
                0.0
            } else {
                std::f32::consts::PI
            };
            let phase = 2.0 * std::f32::consts::PI * freq_hz * t_s + offset;
            // The thigh angle falls while the foot swings forward (cos < 0): fold the knee then.
            q[3 * leg + 1] += thigh_amp * phase.sin();
            q[3 * leg + 2] -= lift * (-phase.cos()).max(0.0);
        }
        q
    }
}

/// `s` moved up or down so that the lowest foot sphere clears the terrain surface given by
/// `height_at` by `clearance_m` (uses `world`, which is reset on the way).
pub fn place_feet(
    world: &mut World,
    mut s: ResetState,
    height_at: impl Fn(f32, f32) -> f32,
    clearance_m: f32,
) -> ResetState {
    world.reset(&s);
    let radius = world.model().feet()[0].radius_m;
    let gap = world
        .state()
        .foot_pos
        .iter()
        .map(|p| p[2] - radius - height_at(p[0], p[1]))
        .fold(f32::INFINITY, f32::min);
    s.base_pos[2] += clearance_m - gap;
    s
}
