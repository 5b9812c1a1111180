//! Open-loop gaits: an ensemble of worlds, each starting the gait at its own phase, run for
//! 4 s with the base trajectory sampled at every control step.

use std::sync::Arc;

use super::{CONTROL_DT_S, foot_penetration_m, mean_std, yaw_of};
use crate::batch::WorldBatch;
use crate::cfg::SimCfg;
use crate::error::SimError;
use crate::fixtures::{
    self, BenchScenario, BenchTerrain, FALLEN_HEIGHT_M, Gait, START_CLEARANCE_M,
};
use crate::model::{LinkGroup, NUM_JOINTS, RobotModel};
use crate::state::{ResetState, RobotState, StepStatus};
use crate::terrain_shapes::TerrainShapes;

/// Worlds per ensemble, their starts 1/16 of a gait period apart. Both gaits look the same
/// half a period later with left and right swapped, so half a period of starts covers them.
pub const ENSEMBLE: usize = 8;
/// Length of a gait run, seconds.
const GAIT_S: f32 = 4.0;
/// Rates are measured from this time on, seconds (the landing and the first strides are left
/// out: they depend on the start more than on the physics).
const SETTLE_S: f32 = 0.5;

/// Which gait on which terrain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GaitScenario {
    /// [`Gait::Trot`] (3 Hz) on flat ground: the robot shuffles about, feet sliding in and out
    /// of contact twice per period.
    TrotFlat,
    /// [`Gait::March`] (2 Hz) in place on the default [`TestStairs`], world `i` over step pair
    /// `i % 7`, trunk pitched with the stairs: feet land on treads and near nosings.
    MarchStairs,
}

/// One world's run.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldGait {
    /// Base `[x, y, z, yaw]` after every control step (50 Hz), metres and rad (yaw unwrapped).
    pub trajectory: Vec<[f32; 4]>,
    /// Mean base velocity along x (the start heading) after the settling time, m/s.
    pub forward_m_s: f32,
    /// Mean base velocity along y after the settling time, m/s.
    pub lateral_m_s: f32,
    /// Mean yaw rate after the settling time, rad/s.
    pub yaw_rate_rad_s: f32,
    /// Mean base origin height above the mean terrain height under the feet, metres.
    pub height_m: f32,
    /// Mean of `sum |tau * qd|` over the 12 motors, W.
    pub abs_power_w: f32,
    /// Deepest foot-terrain overlap at the end of any control step, metres.
    pub max_penetration_m: f32,
    /// Mean overlap of the feet in contact at the end of a control step, metres.
    pub stance_penetration_m: f32,
    /// Mean horizontal speed of the foot centres over control steps that a foot spends in
    /// contact from start to end, m/s.
    pub stance_slip_m_s: f32,
    /// Whether the trunk touched the terrain or the base came down (< 0.15 m above the
    /// terrain under the feet).
    pub fell: bool,
    /// Whether the head touched the terrain (on the stairs: the next riser, while standing).
    pub head_touched: bool,
    /// Share of the control steps after the settling time in which any part of each
    /// [`LinkGroup`] touched the terrain (index with [`LinkGroup::index`]).
    pub contact_share: [f32; LinkGroup::COUNT],
    /// Whether the world stopped on a non-finite value.
    pub non_finite: bool,
}

/// An ensemble's runs and their means over the worlds that stayed finite.
#[derive(Clone, Debug, PartialEq)]
pub struct GaitRun {
    /// Every world, in start order.
    pub worlds: Vec<WorldGait>,
    /// Ensemble mean and standard deviation of [`WorldGait::forward_m_s`].
    pub forward_m_s: (f32, f32),
    /// ... of [`WorldGait::lateral_m_s`].
    pub lateral_m_s: (f32, f32),
    /// ... of [`WorldGait::yaw_rate_rad_s`].
    pub yaw_rate_rad_s: (f32, f32),
    /// ... of [`WorldGait::height_m`].
    pub height_m: (f32, f32),
    /// ... of [`WorldGait::abs_power_w`].
    pub abs_power_w: (f32, f32),
    /// ... of [`WorldGait::stance_slip_m_s`].
    pub stance_slip_m_s: (f32, f32),
    /// ... of [`WorldGait::stance_penetration_m`].
    pub stance_penetration_m: (f32, f32),
    /// Largest [`WorldGait::max_penetration_m`].
    pub max_penetration_m: f32,
    /// Worlds that fell.
    pub fallen: usize,
    /// Worlds whose head touched the terrain.
    pub head_touched: usize,
    /// Mean over the finite worlds of [`WorldGait::contact_share`].
    pub contact_share: [f32; LinkGroup::COUNT],
    /// Worlds that stopped on a non-finite value.
    pub non_finite: usize,
}

impl GaitScenario {
    /// The benchmark scenario this runs: its terrain, and its gait (trot on flat ground, march
    /// on the stairs).
    fn bench(self) -> BenchScenario {
        BenchScenario::new(match self {
            GaitScenario::TrotFlat => BenchTerrain::Flat,
            GaitScenario::MarchStairs => BenchTerrain::Stairs,
        })
    }

    /// The open-loop gait.
    pub fn gait(self) -> Gait {
        self.bench().gait
    }

    fn period_s(self) -> f32 {
        match self {
            GaitScenario::TrotFlat => 1.0 / 3.0,
            GaitScenario::MarchStairs => 0.5,
        }
    }

    /// Terrain surface height at `(x, y)`, metres.
    pub fn height_at(self, x: f32, y: f32) -> f32 {
        self.bench().height_at(x, y)
    }

    /// The terrain's shapes.
    pub fn terrain(self) -> Result<Arc<TerrainShapes>, SimError> {
        self.bench().terrain_shapes()
    }

    /// World `i`'s start before its feet are put down (all on the stairs' centre line, unlike
    /// the benchmark's, which also spread across the width).
    fn start(self, model: &RobotModel, i: usize) -> ResetState {
        match self {
            GaitScenario::TrotFlat => ResetState::standing(model, [0.0, 0.0, 0.4]),
            GaitScenario::MarchStairs => {
                let pair = (i % 7) as f32;
                fixtures::pitched_for_stairs(model, [0.95 + 0.3 * pair, 0.0, 0.5 + 0.1 * pair])
            }
        }
    }

    /// Gait time of world `i` at control step `k`, seconds: the worlds of an ensemble of
    /// `ENSEMBLE` span half a gait period.
    fn time_s(self, i: usize, k: usize) -> f32 {
        let start = 0.5 * self.period_s() * (i % ENSEMBLE) as f32 / ENSEMBLE as f32;
        k as f32 * CONTROL_DT_S + start
    }

    /// `worlds` worlds on this scenario's terrain at their starts, on `threads` threads (for
    /// benchmarks; [`GaitScenario::run`] uses [`ENSEMBLE`] worlds on one thread).
    pub fn batch(
        self,
        model: &Arc<RobotModel>,
        cfg: &SimCfg,
        worlds: usize,
        threads: usize,
    ) -> Result<WorldBatch, SimError> {
        let mut batch = WorldBatch::new(model.clone(), cfg, worlds, threads)?;
        batch.set_terrain_all(&self.terrain()?);
        let height = |x: f32, y: f32| self.height_at(x, y);
        for i in 0..worlds {
            let world = &mut batch.worlds_mut()[i];
            let s = fixtures::place_feet(world, self.start(model, i), height, START_CLEARANCE_M);
            batch.reset(i, &s);
        }
        Ok(batch)
    }

    /// The targets of every world at control step `k`, 12 per world, into `out`.
    pub fn fill_targets(self, model: &RobotModel, k: usize, out: &mut [f32]) {
        let gait = self.gait();
        for (i, q) in out.chunks_exact_mut(NUM_JOINTS).enumerate() {
            q.copy_from_slice(&gait.targets(model, self.time_s(i, k)));
        }
    }

    /// Mean terrain height under the four feet, metres.
    fn under_feet(self, s: &RobotState) -> f32 {
        s.foot_pos
            .iter()
            .map(|f| self.height_at(f[0], f[1]))
            .sum::<f32>()
            / 4.0
    }

    /// Runs the ensemble for 4 s under `cfg` (whose control step must be 20 ms).
    pub fn run(self, model: &Arc<RobotModel>, cfg: &SimCfg) -> Result<GaitRun, SimError> {
        let terrain = self.terrain()?;
        let mut batch = self.batch(model, cfg, ENSEMBLE, 1)?;
        let steps = (GAIT_S / CONTROL_DT_S).round() as usize;
        let settle = (SETTLE_S / CONTROL_DT_S).round() as usize;
        let radius = model.feet()[0].radius_m;
        let mut acc: Vec<Accumulator> = (0..ENSEMBLE).map(|_| Accumulator::default()).collect();
        let mut targets = vec![0.0; ENSEMBLE * NUM_JOINTS];
        for k in 0..steps {
            self.fill_targets(model, k, &mut targets);
            let before: Vec<RobotState> = batch.states().copied().collect();
            let status = batch.step(&targets).to_vec();
            for (i, a) in acc.iter_mut().enumerate() {
                if status[i] == StepStatus::NonFinite {
                    a.non_finite = true;
                    continue;
                }
                let s = batch.state(i);
                a.sample(self, s, &before[i], k >= settle, |f| {
                    foot_penetration_m(&terrain, f, radius)
                });
            }
        }
        let worlds: Vec<WorldGait> = acc.into_iter().map(|a| a.finish(settle)).collect();
        Ok(GaitRun::from_worlds(worlds))
    }
}

/// Running sums of one world's measures.
#[derive(Default)]
struct Accumulator {
    trajectory: Vec<[f32; 4]>,
    last_raw_yaw: f32,
    height_sum: f32,
    power_sum: f32,
    samples: usize,
    max_penetration_m: f32,
    penetration_sum_m: f32,
    contact_samples: usize,
    slip_sum_m: f32,
    slip_samples: usize,
    fell: bool,
    head_touched: bool,
    contact_steps: [usize; LinkGroup::COUNT],
    non_finite: bool,
}

impl Accumulator {
    fn sample(
        &mut self,
        sc: GaitScenario,
        s: &RobotState,
        before: &RobotState,
        measured: bool,
        penetration: impl Fn([f32; 3]) -> f32,
    ) {
        if self.non_finite {
            return;
        }
        // Unwrap the heading: add the change since the last sample, taken in (-pi, pi].
        let raw = yaw_of(s.base_quat);
        let yaw = match self.trajectory.last() {
            Some(p) => {
                let pi = std::f32::consts::PI;
                p[3] + (raw - self.last_raw_yaw + pi).rem_euclid(2.0 * pi) - pi
            }
            None => raw,
        };
        self.last_raw_yaw = raw;
        self.trajectory
            .push([s.base_pos[0], s.base_pos[1], s.base_pos[2], yaw]);
        let height = s.base_pos[2] - sc.under_feet(s);
        self.fell |= s.contact.base || height < FALLEN_HEIGHT_M;
        self.head_touched |= s.contact.head;
        let depth = s.foot_pos.map(penetration);
        self.max_penetration_m = depth.iter().fold(self.max_penetration_m, |a, d| a.max(*d));
        if !measured {
            return;
        }
        for (d, touching) in depth.iter().zip(s.contact.feet) {
            if touching {
                self.penetration_sum_m += d;
                self.contact_samples += 1;
            }
        }
        self.samples += 1;
        for g in LinkGroup::ALL {
            self.contact_steps[g.index()] += s.contact.any(g) as usize;
        }
        self.height_sum += height;
        self.power_sum += s.abs_power_w;
        for leg in 0..4 {
            // In contact at the end of this control step and of the one before: a stance foot.
            if s.contact.feet[leg] && before.contact.feet[leg] {
                let (a, b) = (s.foot_pos[leg], before.foot_pos[leg]);
                self.slip_sum_m += (a[0] - b[0]).hypot(a[1] - b[1]);
                self.slip_samples += 1;
            }
        }
    }

    fn finish(self, settle: usize) -> WorldGait {
        let nan = f32::NAN;
        if self.non_finite || self.samples == 0 {
            return WorldGait {
                trajectory: self.trajectory,
                forward_m_s: nan,
                lateral_m_s: nan,
                yaw_rate_rad_s: nan,
                height_m: nan,
                abs_power_w: nan,
                max_penetration_m: nan,
                stance_penetration_m: nan,
                stance_slip_m_s: nan,
                fell: self.fell,
                head_touched: self.head_touched,
                contact_share: [nan; LinkGroup::COUNT],
                non_finite: true,
            };
        }
        let (a, b) = (
            self.trajectory[settle - 1],
            self.trajectory[self.trajectory.len() - 1],
        );
        let t = self.samples as f32 * CONTROL_DT_S;
        let n = self.samples as f32;
        WorldGait {
            forward_m_s: (b[0] - a[0]) / t,
            lateral_m_s: (b[1] - a[1]) / t,
            yaw_rate_rad_s: (b[3] - a[3]) / t,
            height_m: self.height_sum / n,
            abs_power_w: self.power_sum / n,
            max_penetration_m: self.max_penetration_m,
            stance_penetration_m: self.penetration_sum_m / self.contact_samples.max(1) as f32,
            stance_slip_m_s: self.slip_sum_m / (self.slip_samples.max(1) as f32 * CONTROL_DT_S),
            fell: self.fell,
            head_touched: self.head_touched,
            contact_share: self.contact_steps.map(|c| c as f32 / n),
            non_finite: false,
            trajectory: self.trajectory,
        }
    }
}

impl GaitRun {
    fn from_worlds(worlds: Vec<WorldGait>) -> GaitRun {
        let finite: Vec<&WorldGait> = worlds.iter().filter(|w| !w.non_finite).collect();
        let stat = |f: fn(&WorldGait) -> f32| {
            let v: Vec<f32> = finite.iter().map(|w| f(w)).collect();
            mean_std(&v)
        };
        GaitRun {
            forward_m_s: stat(|w| w.forward_m_s),
            lateral_m_s: stat(|w| w.lateral_m_s),
            yaw_rate_rad_s: stat(|w| w.yaw_rate_rad_s),
            height_m: stat(|w| w.height_m),
            abs_power_w: stat(|w| w.abs_power_w),
            stance_slip_m_s: stat(|w| w.stance_slip_m_s),
            stance_penetration_m: stat(|w| w.stance_penetration_m),
            max_penetration_m: finite
                .iter()
                .map(|w| w.max_penetration_m)
                .fold(0.0, f32::max),
            fallen: worlds.iter().filter(|w| w.fell).count(),
            head_touched: worlds.iter().filter(|w| w.head_touched).count(),
            contact_share: std::array::from_fn(|g| {
                let v: Vec<f32> = finite.iter().map(|w| w.contact_share[g]).collect();
                mean_std(&v).0
            }),
            non_finite: worlds.len() - finite.len(),
            worlds,
        }
    }
}
