//! Straight stairs: the lower floor at `x < 0`, one flight climbing +x with its first riser at
//! `x = 0`, then the upper landing; side walls along the flight and the landing and an end
//! wall behind it.
//!
//! Riser `k` (0-based) stands at `x = k * tread`; the tread behind it is at `(k + 1) * riser`.
//! The last riser (`k = steps - 1`) leads onto the upper landing.

use crate::centerline::Centerline;
use crate::cfg::TerrainCfg;
use crate::geom::Prism;
use crate::params::{ShapeParams, StairParams};
use crate::piece::Surface;
use crate::sampling::{Goals, Starts};
use crate::terrain::Layout;

pub(crate) fn build(p: &StairParams, cfg: &TerrainCfg) -> Layout {
    let ShapeParams::Straight { top_landing_m } = p.shape else {
        unreachable!("straight params")
    };
    let (n, h, t, hw) = (p.steps, p.riser_m, p.tread_m, 0.5 * p.width_m);
    let riser_x: Vec<f32> = (0..n).map(|k| k as f32 * t).collect();
    let x_end = riser_x[n - 1] + top_landing_m;
    let mut prisms = Vec::new();
    let mut ground = |x: [f32; 2], top: f32| {
        if top > 0.0 {
            prisms.push(Prism::aabb(x, [-hw, hw], [0.0, top], Surface::Ground));
        }
    };
    for k in 1..n {
        ground([riser_x[k - 1], riser_x[k]], k as f32 * h);
    }
    ground([riser_x[n - 1], x_end], n as f32 * h);

    if p.walls {
        let (wt, top) = (cfg.walls.thickness_m, p.total_rise_m + cfg.walls.height_m);
        let wall = |x: [f32; 2], y: [f32; 2]| Prism::aabb(x, y, [0.0, top], Surface::Wall);
        prisms.push(wall([0.0, x_end + wt], [-hw - wt, -hw]));
        prisms.push(wall([0.0, x_end + wt], [hw, hw + wt]));
        prisms.push(wall([x_end, x_end + wt], [-hw, hw]));
    }

    let mut line = vec![[-cfg.spawn.approach_m, 0.0, 0.0]];
    line.extend((0..n).map(|k| [riser_x[k], 0.0, (k + 1) as f32 * h]));
    line.push([x_end - cfg.goal.end_margin_m, 0.0, n as f32 * h]);
    let centerline = Centerline::new(line);
    let goals = Goals::Centerline {
        s0: cfg.spawn.approach_m,
        s1: centerline.length(),
    };
    Layout {
        prisms,
        centerline,
        starts: Starts::Entry,
        goals,
        extent: Vec::new(),
    }
}
