//! L-shaped stairs: a first flight climbing +x from `x = 0` (as the straight stairs), a square
//! turn landing, a 90 degree turn, a second flight, and the upper landing.
//!
//! Built for a left turn (the second flight climbs +y) and mirrored across the x axis for a
//! right turn. With `X = (first_steps - 1) * tread` the landing covers
//! `[X, X + width] x [-width/2, width/2]`; riser `j` (0-based) of the second flight stands at
//! `y = width/2 + j * tread`. With no second flight the upper landing is level with the turn
//! landing (the robot still has to turn). Walls: outside of the first flight, landing and
//! second flight; inside of both flights; an end wall behind the upper landing.

use crate::centerline::Centerline;
use crate::cfg::TerrainCfg;
use crate::geom::Prism;
use crate::kind::Turn;
use crate::params::{ShapeParams, StairParams};
use crate::piece::Surface;
use crate::sampling::{Goals, Starts};
use crate::terrain::Layout;

pub(crate) fn build(p: &StairParams, cfg: &TerrainCfg) -> Layout {
    let ShapeParams::LShaped {
        first_steps: n1,
        second_steps: n2,
        top_landing_m,
        turn,
    } = p.shape
    else {
        unreachable!("L params")
    };
    let (h, t, w, hw) = (p.riser_m, p.tread_m, p.width_m, 0.5 * p.width_m);
    let riser_x: Vec<f32> = (0..n1).map(|k| k as f32 * t).collect();
    let x_l = riser_x[n1 - 1];
    let x_far = x_l + w;
    let riser_y: Vec<f32> = (0..n2).map(|j| hw + j as f32 * t).collect();
    let y_top = riser_y.last().copied().unwrap_or(hw);
    let y_end = y_top + top_landing_m;
    let z_top = (n1 + n2) as f32 * h;

    let mut prisms = Vec::new();
    let mut ground = |x: [f32; 2], y: [f32; 2], top: f32| {
        if top > 0.0 {
            prisms.push(Prism::aabb(x, y, [0.0, top], Surface::Ground));
        }
    };
    for k in 1..n1 {
        ground([riser_x[k - 1], riser_x[k]], [-hw, hw], k as f32 * h);
    }
    ground([x_l, x_far], [-hw, hw], n1 as f32 * h);
    for j in 1..n2 {
        ground(
            [x_l, x_far],
            [riser_y[j - 1], riser_y[j]],
            (n1 + j) as f32 * h,
        );
    }
    ground([x_l, x_far], [y_top, y_end], z_top);

    if p.walls {
        let (wt, top) = (cfg.walls.thickness_m, p.total_rise_m + cfg.walls.height_m);
        let wall = |x: [f32; 2], y: [f32; 2]| Prism::aabb(x, y, [0.0, top], Surface::Wall);
        prisms.push(wall([0.0, x_far + wt], [-hw - wt, -hw])); // outside of flight 1 and landing
        prisms.push(wall([x_far, x_far + wt], [-hw, y_end + wt])); // outside of landing and flight 2
        if x_l > 0.0 {
            prisms.push(wall([0.0, x_l], [hw, hw + wt])); // inside of flight 1
        }
        prisms.push(wall(
            [x_l - wt, x_l],
            [hw + if x_l > 0.0 { wt } else { 0.0 }, y_end + wt],
        )); // inside of flight 2
        prisms.push(wall([x_l, x_far], [y_end, y_end + wt])); // end wall
    }

    let xc = x_l + hw;
    let mut line = vec![[-cfg.spawn.approach_m, 0.0, 0.0]];
    line.extend((0..n1).map(|k| [riser_x[k], 0.0, (k + 1) as f32 * h]));
    line.push([xc, 0.0, n1 as f32 * h]);
    line.extend((0..n2).map(|j| [xc, riser_y[j], (n1 + j + 1) as f32 * h]));
    line.push([xc, y_end - cfg.goal.end_margin_m, z_top]);
    let mut centerline = Centerline::new(line);
    if turn == Turn::Right {
        prisms = prisms.iter().map(Prism::mirror_y).collect();
        centerline = centerline.mirror_y();
    }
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
