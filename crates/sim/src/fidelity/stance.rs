//! Standing still: the robot holds its default pose under PD for 2 s, landing from 5 mm; the
//! last second is measured.

use std::sync::Arc;

use super::{CONTROL_DT_S, foot_penetration_m};
use crate::cfg::SimCfg;
use crate::error::SimError;
use crate::fixtures::{self, BenchScenario, BenchTerrain, START_CLEARANCE_M};
use crate::model::{LinkGroup, RobotModel};
use crate::state::{ResetState, StepStatus};
use crate::terrain_shapes::TerrainShapes;
use crate::world::World;

/// Length of a standing run, seconds.
const STAND_S: f32 = 2.0;
/// The measured tail of it, seconds: the soft (kp 25) stance has stopped bouncing by then.
const MEASURED_S: f32 = 1.0;

/// Where the robot stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StanceScenario {
    /// Flat ground, level, at the origin.
    Flat,
    /// The default [`TestStairs`]: rear feet on the first tread, front feet on the second,
    /// the trunk pitched with the stairs (0.32 rad) and the thighs turned back by as much.
    Stairs,
}

/// What a standing run measured over its last second.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stance {
    /// Mean base origin height above the mean terrain height under the four feet, metres.
    pub base_height_m: f32,
    /// Deepest foot-terrain overlap seen at the end of any control step, metres.
    pub max_penetration_m: f32,
    /// Largest horizontal travel of any foot centre over the last second, divided by its
    /// length, m/s.
    pub slip_m_s: f32,
    /// Horizontal travel of the base origin over the last second, divided by its length, m/s.
    pub base_drift_m_s: f32,
    /// Whether the four feet, and nothing else, touched the terrain at every control step.
    pub feet_only: bool,
    /// Whether the world stopped on a non-finite value (the other fields are then NaN).
    pub non_finite: bool,
}

impl StanceScenario {
    /// The benchmark scenario's terrain (flat ground or the default test stairs).
    fn bench(self) -> BenchScenario {
        BenchScenario::new(match self {
            StanceScenario::Flat => BenchTerrain::Flat,
            StanceScenario::Stairs => BenchTerrain::Stairs,
        })
    }

    fn start(self, model: &RobotModel) -> ResetState {
        match self {
            StanceScenario::Flat => ResetState::standing(model, [0.0, 0.0, 0.4]),
            StanceScenario::Stairs => fixtures::pitched_for_stairs(model, [0.95, 0.0, 0.5]),
        }
    }

    /// Stands the robot for 2 s under `cfg` (whose control step must be 20 ms).
    pub fn run(self, model: &Arc<RobotModel>, cfg: &SimCfg) -> Result<Stance, SimError> {
        let bench = self.bench();
        let terrain: Arc<TerrainShapes> = bench.terrain_shapes()?;
        let mut w = World::new(model.clone(), cfg);
        w.set_terrain(&terrain);
        let height = |x: f32, y: f32| bench.height_at(x, y);
        let start = fixtures::place_feet(&mut w, self.start(model), height, START_CLEARANCE_M);
        w.reset(&start);

        let steps = (STAND_S / CONTROL_DT_S).round() as usize;
        let first_measured = steps - (MEASURED_S / CONTROL_DT_S).round() as usize;
        let radius = model.feet()[0].radius_m;
        let mut out = Stance {
            base_height_m: 0.0,
            max_penetration_m: 0.0,
            slip_m_s: 0.0,
            base_drift_m_s: 0.0,
            feet_only: true,
            non_finite: false,
        };
        let mut at_start = *w.state();
        for k in 0..steps {
            if w.step() == StepStatus::NonFinite {
                return Ok(Stance {
                    base_height_m: f32::NAN,
                    max_penetration_m: f32::NAN,
                    slip_m_s: f32::NAN,
                    base_drift_m_s: f32::NAN,
                    feet_only: false,
                    non_finite: true,
                });
            }
            let s = w.state();
            if k + 1 == first_measured {
                at_start = *s;
            }
            if k < first_measured {
                continue;
            }
            let under_feet = s.foot_pos.iter().map(|f| height(f[0], f[1])).sum::<f32>() / 4.0;
            out.base_height_m += s.base_pos[2] - under_feet;
            for f in &s.foot_pos {
                out.max_penetration_m = out
                    .max_penetration_m
                    .max(foot_penetration_m(&terrain, *f, radius));
            }
            let c = &s.contact;
            let others = [LinkGroup::Base, LinkGroup::Head, LinkGroup::Hip]
                .into_iter()
                .chain([LinkGroup::Thigh, LinkGroup::Calf]);
            out.feet_only &= c.feet.iter().all(|&f| f) && !others.into_iter().any(|g| c.any(g));
        }
        let s = w.state();
        let n = (steps - first_measured) as f32;
        let horizontal = |a: [f32; 3], b: [f32; 3]| (a[0] - b[0]).hypot(a[1] - b[1]);
        out.base_height_m /= n;
        out.slip_m_s = (0..4)
            .map(|leg| horizontal(s.foot_pos[leg], at_start.foot_pos[leg]))
            .fold(0.0, f32::max)
            / MEASURED_S;
        out.base_drift_m_s = horizontal(s.base_pos, at_start.base_pos) / MEASURED_S;
        Ok(out)
    }
}
