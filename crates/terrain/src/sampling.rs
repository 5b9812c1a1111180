//! Start and goal poses: the rules a terrain was built with, and drawing from them.

use crate::cfg::{GoalCfg, SpawnCfg};
use crate::terrain::Terrain;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::f32::consts::PI;

/// A planar pose: position in metres and yaw in radians (from +x, counter-clockwise).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose2 {
    /// x, m.
    pub x: f32,
    /// y, m.
    pub y: f32,
    /// Yaw, rad.
    pub yaw: f32,
}

/// Where episodes start.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Starts {
    /// Stage-2 stairs: on the lower floor before the first riser, whose middle is the origin,
    /// facing +x.
    Entry,
    /// Pyramid: at the centre (origin), uniform yaw; training adds a uniform jitter.
    Centre { jitter_m: f32 },
}

/// Where goals are drawn.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Goals {
    /// On the stair part `[s0, s1]` of the centerline, yaw along it.
    Centerline { s0: f32, s1: f32 },
    /// Pyramid: at a distance from the centre in `radius_m`, uniform bearing and yaw.
    Ring { radius_m: [f32; 2] },
}

/// The sampling rules a terrain carries (copied from the config at generation).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Sampling {
    pub starts: Starts,
    pub goals: Goals,
    pub spawn: SpawnCfg,
    pub goal: GoalCfg,
}

fn sym(rng: &mut impl Rng, half: f32) -> f32 {
    if half > 0.0 {
        rng.random_range(-half..=half)
    } else {
        0.0
    }
}

fn uniform(rng: &mut impl Rng, r: [f32; 2]) -> f32 {
    if r[1] > r[0] {
        rng.random_range(r[0]..=r[1])
    } else {
        r[0]
    }
}

/// How many times a goal is redrawn before falling back to a known-good one.
const GOAL_TRIES: usize = 32;

impl Terrain {
    /// A training start pose: stage-2 stairs `U[train_distance_m]` before the first riser,
    /// lateral `U[-train_lateral_m, train_lateral_m]`, heading `U[-train_heading_deg, ..]`
    /// from +x; pyramid: the centre plus `U[-spawn_jitter_m, spawn_jitter_m]` in x and y,
    /// uniform yaw.
    pub fn spawn_train(&self, rng: &mut impl Rng) -> Pose2 {
        let c = &self.sampling.spawn;
        match self.sampling.starts {
            Starts::Entry => Pose2 {
                x: -uniform(rng, c.train_distance_m),
                y: sym(rng, c.train_lateral_m),
                yaw: sym(rng, c.train_heading_deg.to_radians()),
            },
            Starts::Centre { jitter_m } => Pose2 {
                x: sym(rng, jitter_m),
                y: sym(rng, jitter_m),
                yaw: sym(rng, PI),
            },
        }
    }

    /// An evaluation start pose (the paper's): stage-2 stairs `eval_distance_m` (0.5 m) before
    /// the first riser, lateral `U[-0.3, 0.3]` m, heading `U[-45, 45]` degrees; pyramid: the
    /// centre, uniform yaw.
    pub fn spawn_eval(&self, rng: &mut impl Rng) -> Pose2 {
        let c = &self.sampling.spawn;
        match self.sampling.starts {
            Starts::Entry => Pose2 {
                x: -c.eval_distance_m,
                y: sym(rng, c.eval_lateral_m),
                yaw: sym(rng, c.eval_heading_deg.to_radians()),
            },
            Starts::Centre { .. } => Pose2 {
                x: 0.0,
                y: 0.0,
                yaw: sym(rng, PI),
            },
        }
    }

    /// A goal pose. Stage-2 stairs: at arc length `s0 + U[s_frac] * (s1 - s0)` of the
    /// centerline (`s0` the first riser, `s1` its end), shifted sideways by
    /// `U[-lateral_m, lateral_m]`, yaw along the centerline there. Pyramid: at a distance
    /// `U[goal_radius_m]` from the centre, uniform bearing, uniform yaw. Goals within
    /// `edge_margin_m` of a step edge or wall are redrawn (after 32 tries the centerline end,
    /// or for a pyramid the last draw, is used).
    pub fn sample_goal(&self, rng: &mut impl Rng) -> Pose2 {
        let g = &self.sampling.goal;
        let mut last = None;
        for _ in 0..GOAL_TRIES {
            let pose = match self.sampling.goals {
                Goals::Centerline { s0, s1 } => {
                    let s = s0 + uniform(rng, g.s_frac) * (s1 - s0);
                    let p = self.centerline().point_at(s);
                    let yaw = self.centerline().yaw_at(s);
                    let off = sym(rng, g.lateral_m);
                    Pose2 {
                        x: p[0] - off * yaw.sin(),
                        y: p[1] + off * yaw.cos(),
                        yaw,
                    }
                }
                Goals::Ring { radius_m } => {
                    let r = uniform(rng, radius_m);
                    let bearing = sym(rng, PI);
                    Pose2 {
                        x: r * bearing.cos(),
                        y: r * bearing.sin(),
                        yaw: sym(rng, PI),
                    }
                }
            };
            if self.is_flat_around(pose.x, pose.y, g.edge_margin_m) {
                return pose;
            }
            last = Some(pose);
        }
        match self.sampling.goals {
            Goals::Centerline { .. } => {
                let cl = self.centerline();
                let p = cl.point_at(cl.length());
                Pose2 {
                    x: p[0],
                    y: p[1],
                    yaw: cl.yaw_at(cl.length()),
                }
            }
            Goals::Ring { .. } => last.expect("at least one try"),
        }
    }

    /// The middle of the evaluation start region, m (before lateral and heading offsets).
    pub fn eval_start_centre(&self) -> [f32; 2] {
        match self.sampling.starts {
            Starts::Entry => [-self.sampling.spawn.eval_distance_m, 0.0],
            Starts::Centre { .. } => [0.0, 0.0],
        }
    }

    /// Whether the ground is one flat walkable surface (no step edge, no wall) within `r` of
    /// `(x, y)`, checked at the point and 8 points around it.
    pub fn is_flat_around(&self, x: f32, y: f32, r: f32) -> bool {
        let h = self.height_at(x, y);
        if h > self.walkable_top_m + 1e-4 {
            return false;
        }
        (0..8).all(|k| {
            let a = k as f32 * PI / 4.0;
            self.height_at(x + r * a.cos(), y + r * a.sin()) == h
        })
    }
}
