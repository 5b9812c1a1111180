//! Small terrains and open-loop gaits for tests and benchmarks, built directly from collider
//! pieces. Training terrains come from `stairdog-terrain`'s generators, not from here.

use std::sync::Arc;

use stairdog_terrain::{ColliderPiece, PieceShape, Pose, Surface};

use crate::batch::WorldBatch;
use crate::error::SimError;
use crate::model::{NUM_JOINTS, RobotModel};
use crate::state::{ResetState, RobotState};
use crate::terrain_shapes::TerrainShapes;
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
    /// `"stand"`, `"trot"` or `"march"`.
    pub fn name(self) -> &'static str {
        match self {
            Gait::Stand => "stand",
            Gait::Trot => "trot",
            Gait::March => "march",
        }
    }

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

/// Where the worlds of a [`BenchScenario`] stand.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BenchTerrain {
    /// Flat ground, robots on a grid 1.5 m x 0.3 m apart (worlds are independent; the grid
    /// only varies where each one stands).
    Flat,
    /// The default [`TestStairs`], robots standing on its first seven step pairs.
    Stairs,
}

impl BenchTerrain {
    /// `"flat"` or `"stairs"`.
    pub fn name(self) -> &'static str {
        match self {
            BenchTerrain::Flat => "flat",
            BenchTerrain::Stairs => "stairs",
        }
    }
}

impl std::str::FromStr for BenchTerrain {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "flat" => Ok(BenchTerrain::Flat),
            "stairs" => Ok(BenchTerrain::Stairs),
            _ => Err(format!(
                "unknown benchmark terrain `{s}` (expected `flat` or `stairs`)"
            )),
        }
    }
}

impl std::str::FromStr for Gait {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        [Gait::Stand, Gait::Trot, Gait::March]
            .into_iter()
            .find(|g| g.name() == s)
            .ok_or_else(|| format!("unknown gait `{s}` (expected `stand`, `trot` or `march`)"))
    }
}

/// Trunk pitch of a robot standing on the default [`TestStairs`], rad: they rise 1 in 3
/// (0.10 / 0.30), about 0.32 rad, nose up (a negative rotation about y).
pub const STAIRS_PITCH_RAD: f32 = -0.32;

/// A start at `base_pos` on the default [`TestStairs`]: trunk pitched with them
/// ([`STAIRS_PITCH_RAD`]) and the thighs turned back by as much, so the legs stay upright.
pub fn pitched_for_stairs(model: &RobotModel, base_pos: [f32; 3]) -> ResetState {
    let pitch = STAIRS_PITCH_RAD;
    let mut q = model.default_pose();
    for leg in 0..4 {
        q[3 * leg + 1] -= pitch;
    }
    ResetState {
        base_quat: [0.0, (pitch / 2.0).sin(), 0.0, (pitch / 2.0).cos()],
        q,
        ..ResetState::standing(model, base_pos)
    }
}

/// Seconds between the gait phases of consecutive worlds, so that contacts come and go at
/// different times in different worlds.
const PHASE_STEP_S: f32 = 0.037;

/// Clearance of the lowest foot above the terrain at the start of a benchmark or fidelity run,
/// metres.
pub const START_CLEARANCE_M: f32 = 0.005;

/// A base origin lower than this above the terrain counts as fallen, metres (the Go2 stands at
/// about 0.3 m, marches at about 0.22 m).
pub const FALLEN_HEIGHT_M: f32 = 0.15;

/// The physics benchmark: many Go2 worlds on flat ground or on the test staircase, each under
/// an open-loop gait on its own phase. `bench sim` times it with Rapier; `python -m
/// stairdog.bench --vs-mujoco` replays the same starts, terrain and targets in MuJoCo.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BenchScenario {
    /// Where the robots stand.
    pub terrain: BenchTerrain,
    /// The open-loop gait.
    pub gait: Gait,
    /// The staircase (used when `terrain` is [`BenchTerrain::Stairs`]).
    pub stairs: TestStairs,
}

impl BenchScenario {
    /// The scenario on `terrain` with its usual gait: a trot on flat ground, marching in place
    /// on the stairs (a trot walks the robots off their steps).
    pub fn new(terrain: BenchTerrain) -> BenchScenario {
        let gait = match terrain {
            BenchTerrain::Flat => Gait::Trot,
            BenchTerrain::Stairs => Gait::March,
        };
        BenchScenario {
            terrain,
            gait,
            stairs: TestStairs::default(),
        }
    }

    /// The terrain's collider pieces (all cuboids).
    pub fn pieces(&self) -> Vec<ColliderPiece> {
        match self.terrain {
            BenchTerrain::Flat => flat_ground(),
            BenchTerrain::Stairs => self.stairs.pieces(),
        }
    }

    /// The terrain as boxes, `(half_extents_m, pose)` per piece, for building it in another
    /// engine.
    pub fn boxes(&self) -> Vec<([f32; 3], Pose)> {
        self.pieces()
            .into_iter()
            .map(|p| match p.shape {
                PieceShape::Cuboid { half_extents } => (half_extents, p.pose),
                _ => unreachable!("flat_ground and TestStairs are made of cuboids only"),
            })
            .collect()
    }

    /// Height of the terrain surface at `(x, y)`, metres.
    pub fn height_at(&self, x: f32, y: f32) -> f32 {
        match self.terrain {
            BenchTerrain::Flat => 0.0,
            BenchTerrain::Stairs => self.stairs.height_at(x, y),
        }
    }

    /// World `i`'s start before its feet are put on the terrain: on the stairs, trunk pitched
    /// with them and legs upright, spread over the first seven step pairs and across the width;
    /// on flat ground, level, on a grid.
    pub fn start_state(&self, model: &RobotModel, i: usize) -> ResetState {
        let y = -0.4 + 0.1 * (i % 9) as f32;
        match self.terrain {
            BenchTerrain::Flat => ResetState::standing(model, [1.5 * (i / 9) as f32, 3.0 * y, 0.5]),
            BenchTerrain::Stairs => {
                let pair = (i % 7) as f32;
                pitched_for_stairs(model, [0.95 + 0.3 * pair, y, 0.5 + 0.1 * pair])
            }
        }
    }

    /// The terrain, ready for [`WorldBatch::set_terrain_all`].
    pub fn terrain_shapes(&self) -> Result<Arc<TerrainShapes>, SimError> {
        TerrainShapes::new(&self.pieces())
    }

    /// Resets every world of `batch` to its start, the lowest foot 5 mm above the terrain, at
    /// rest. Give the worlds [`BenchScenario::terrain_shapes`] first: the reset keeps the
    /// terrain a world has.
    pub fn reset_batch(&self, batch: &mut WorldBatch) {
        let height = |x: f32, y: f32| self.height_at(x, y);
        for i in 0..batch.len() {
            let world = &mut batch.worlds_mut()[i];
            let s = self.start_state(world.model(), i);
            let s = place_feet(world, s, height, START_CLEARANCE_M);
            batch.reset(i, &s);
        }
    }

    /// The joint targets of world `i` at control step `k` (steps of `control_dt_s` seconds).
    pub fn targets(
        &self,
        model: &RobotModel,
        i: usize,
        k: usize,
        control_dt_s: f32,
    ) -> [f32; NUM_JOINTS] {
        let t = k as f32 * control_dt_s + PHASE_STEP_S * i as f32;
        self.gait.targets(model, t)
    }

    /// The targets of every world at control step `k`, 12 per world, into `out`.
    ///
    /// # Panics
    /// If `out.len()` is not a multiple of 12.
    pub fn fill_targets(&self, model: &RobotModel, k: usize, control_dt_s: f32, out: &mut [f32]) {
        assert_eq!(out.len() % NUM_JOINTS, 0, "12 targets per world");
        for (i, q) in out.chunks_exact_mut(NUM_JOINTS).enumerate() {
            q.copy_from_slice(&self.targets(model, i, k, control_dt_s));
        }
    }

    /// Whether a base origin at `base_pos` is less than 0.15 m above the terrain under it: the
    /// fall test both engines of the MuJoCo side-by-side can answer from their states.
    pub fn is_down(&self, base_pos: [f32; 3]) -> bool {
        base_pos[2] - self.height_at(base_pos[0], base_pos[1]) < FALLEN_HEIGHT_M
    }

    /// Whether the robot has fallen: trunk or head touched the terrain in the last control
    /// step, or the base is down ([`BenchScenario::is_down`]).
    pub fn fallen(&self, s: &RobotState) -> bool {
        s.contact.base || s.contact.head || self.is_down(s.base_pos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cfg::SimCfg;
    use crate::state::StepStatus;

    #[test]
    fn terrain_names_round_trip_and_unknown_names_fail() {
        for t in [BenchTerrain::Flat, BenchTerrain::Stairs] {
            assert_eq!(t.name().parse::<BenchTerrain>(), Ok(t));
        }
        let err = "ramp".parse::<BenchTerrain>().unwrap_err();
        assert!(err.contains("ramp") && err.contains("stairs"), "{err}");
    }

    #[test]
    fn gait_names_round_trip_and_unknown_names_fail() {
        for g in [Gait::Stand, Gait::Trot, Gait::March] {
            assert_eq!(g.name().parse::<Gait>(), Ok(g));
        }
        let err = "gallop".parse::<Gait>().unwrap_err();
        assert!(err.contains("gallop") && err.contains("march"), "{err}");
    }

    #[test]
    fn phases_differ_between_worlds_and_repeat_with_the_gait() {
        let model = RobotModel::go2().unwrap();
        let sc = BenchScenario::new(BenchTerrain::Stairs);
        assert_eq!(sc.gait, Gait::March);
        let dt = SimCfg::default().control_dt_s();
        assert_ne!(sc.targets(&model, 0, 3, dt), sc.targets(&model, 1, 3, dt));
        // March at 2 Hz: 25 control steps of 0.02 s later the targets are back.
        let (a, b) = (sc.targets(&model, 5, 3, dt), sc.targets(&model, 5, 28, dt));
        assert!(
            a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-4),
            "{a:?} {b:?}"
        );
        let mut all = vec![0.0; 3 * NUM_JOINTS];
        sc.fill_targets(&model, 3, dt, &mut all);
        assert_eq!(
            all[NUM_JOINTS..2 * NUM_JOINTS],
            sc.targets(&model, 1, 3, dt)
        );
    }

    /// The stair starts stand 5 mm above the step under each foot, and nobody falls within a
    /// second of marching: the scenario measures walking robots, not heaps on the floor.
    #[test]
    fn stair_starts_touch_down_and_stay_up_while_marching() {
        let model = RobotModel::go2().unwrap();
        let cfg = SimCfg::default();
        let sc = BenchScenario::new(BenchTerrain::Stairs);
        let worlds = 7;
        let mut batch = WorldBatch::new(model.clone(), &cfg, worlds, 1).unwrap();
        batch.set_terrain_all(&sc.terrain_shapes().unwrap());
        sc.reset_batch(&mut batch);
        let radius = model.feet()[0].radius_m;
        for (i, s) in batch.states().enumerate() {
            // Start i has its base over step i + 2 (from 1).
            let under = sc.height_at(s.base_pos[0], s.base_pos[1]);
            assert!(
                (under - 0.1 * (i + 2) as f32).abs() < 1e-5,
                "world {i}: {under}"
            );
            let gap = s
                .foot_pos
                .iter()
                .map(|p| p[2] - radius - sc.height_at(p[0], p[1]))
                .fold(f32::INFINITY, f32::min);
            assert!(
                (gap - START_CLEARANCE_M).abs() < 1e-4,
                "world {i}: gap {gap}"
            );
        }
        let mut targets = vec![0.0; worlds * NUM_JOINTS];
        for k in 0..50 {
            sc.fill_targets(&model, k, cfg.control_dt_s(), &mut targets);
            assert!(batch.step(&targets).iter().all(|s| *s == StepStatus::Ok));
        }
        for (i, s) in batch.states().enumerate() {
            assert!(!sc.fallen(s), "world {i} fell: {:?}", s.base_pos);
        }
        assert!(sc.is_down([0.7, 0.0, 0.1 + 0.149]) && !sc.is_down([0.7, 0.0, 0.1 + 0.151]));
    }
}
