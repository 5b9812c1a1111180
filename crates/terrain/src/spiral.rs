//! Spiral stairs: wedge steps between a central column and an outer wall.
//!
//! Placement (built counter-clockwise, mirrored across the x axis for clockwise): the circle's
//! centre is `C = (0, r_mid)`, with `r_mid` the mid radius of the treads, and angles `phi` are
//! measured from the entry, direction `(sin phi, -cos phi)` from `C`. So `phi = 0` is the ray
//! from `C` through the origin: the first riser lies on `x = 0`, and the mid-radius circle
//! leaves the origin tangent to +x, continuing the straight approach from `x < 0`.
//!
//! Riser `k` (0-based) lies on the ray `phi = k * step_angle`; the wedge behind it (a convex
//! quadrilateral: inner chord on the column, outer chord on the outer wall) is at
//! `(k + 1) * riser`. The last riser leads onto the top landing (wedges of at most one step
//! angle), closed by a radial end wall. Neighbouring wedges share their corner points bit for
//! bit, the column is the convex polygon through all inner corners (plus more points round the
//! rest of the circle), and each outer-wall box has its inner face on a wedge's outer chord,
//! so there is no gap anywhere.

use crate::centerline::Centerline;
use crate::cfg::TerrainCfg;
use crate::geom::Prism;
use crate::kind::Turn;
use crate::params::{ShapeParams, StairParams};
use crate::piece::Surface;
use crate::sampling::{Goals, Starts};
use crate::terrain::Layout;
use std::f32::consts::TAU;

/// Largest angle between column points away from the stairs, rad (15 degrees).
const COLUMN_STEP_RAD: f32 = 0.2618;

/// Largest angle of one centerline segment, rad (5 degrees: 1.3 mm off the arc at 1.4 m).
const CENTERLINE_STEP_RAD: f32 = 0.0873;

pub(crate) fn build(p: &StairParams, cfg: &TerrainCfg) -> Layout {
    let ShapeParams::Spiral {
        column_radius_m: r_in,
        outer_radius_m: r_out,
        step_angle_rad: dphi,
        landing_angle_rad,
        turn,
        ..
    } = p.shape
    else {
        unreachable!("spiral params")
    };
    let h = p.riser_m;
    let treads = p.steps - 1;
    let r_mid = r_in + 0.5 * p.width_m;
    let centre = [0.0, r_mid];
    let at = |phi: f32, r: f32| [centre[0] + r * phi.sin(), centre[1] - r * phi.cos()];

    // Boundary angles: risers, then the top landing's sub-wedges.
    let mut phis: Vec<f32> = (0..=treads).map(|k| k as f32 * dphi).collect();
    let phi_top = phis[treads];
    let q = (landing_angle_rad / dphi).ceil().max(1.0) as usize;
    phis.extend((1..=q).map(|i| phi_top + landing_angle_rad * i as f32 / q as f32));
    let phi_end = *phis.last().expect("non-empty");
    let inner: Vec<[f32; 2]> = phis.iter().map(|&a| at(a, r_in)).collect();
    let outer: Vec<[f32; 2]> = phis.iter().map(|&a| at(a, r_out)).collect();
    let z_top = p.total_rise_m;
    let wall_top = z_top + cfg.walls.height_m;
    let wt = cfg.walls.thickness_m;

    let mut prisms = Vec::new();
    for i in 0..phis.len() - 1 {
        let z = if i < treads {
            (i + 1) as f32 * h
        } else {
            z_top
        };
        if z > 0.0 {
            prisms.push(Prism::polygon(
                vec![inner[i], outer[i], outer[i + 1], inner[i + 1]],
                [0.0, z],
                Surface::Ground,
            ));
        }
    }

    // Column: every inner corner, then round the rest of the circle.
    let rest = TAU - phi_end;
    let m = (rest / COLUMN_STEP_RAD).ceil().max(1.0) as usize;
    let mut column = inner.clone();
    column.extend((1..m).map(|j| at(phi_end + rest * j as f32 / m as f32, r_in)));
    prisms.push(Prism::polygon(column, [0.0, wall_top], Surface::Wall));

    // Outer wall: one box per chord, lengthened so neighbours meet on the outside too.
    for i in 0..phis.len() - 1 {
        let (a, b) = (outer[i], outer[i + 1]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        let (ux, uy) = (dx / len, dy / len);
        let ext = wt * (0.5 * (phis[i + 1] - phis[i])).tan();
        let c = [
            0.5 * (a[0] + b[0]) + 0.5 * wt * uy,
            0.5 * (a[1] + b[1]) - 0.5 * wt * ux,
        ];
        prisms.push(Prism::rotated_box(
            c,
            [0.5 * len + ext, 0.5 * wt],
            uy.atan2(ux),
            [0.0, wall_top],
            Surface::Wall,
        ));
    }

    // End wall: radial, just past the landing, from inside the column to the outer wall's back.
    let (s, co) = phi_end.sin_cos();
    let (r0, r1) = (0.5 * r_in, r_out + wt);
    let c = [
        centre[0] + 0.5 * (r0 + r1) * s + 0.5 * wt * co,
        centre[1] - 0.5 * (r0 + r1) * co + 0.5 * wt * s,
    ];
    prisms.push(Prism::rotated_box(
        c,
        [0.5 * (r1 - r0), 0.5 * wt],
        (-co).atan2(s),
        [0.0, wall_top],
        Surface::Wall,
    ));

    // Centerline: the approach, then the mid-radius arc with a point on every riser.
    let phi_stop = phi_end - cfg.goal.end_margin_m / r_mid;
    let mut line = vec![[-cfg.spawn.approach_m, 0.0, 0.0]];
    for i in 0..phis.len() - 1 {
        if phis[i] >= phi_stop {
            break;
        }
        let z = if i < treads {
            (i + 1) as f32 * h
        } else {
            z_top
        };
        let b = phis[i + 1].min(phi_stop);
        let sub = ((b - phis[i]) / CENTERLINE_STEP_RAD).ceil().max(1.0) as usize;
        line.extend((0..sub).map(|j| {
            let a = if j == 0 {
                phis[i]
            } else {
                phis[i] + (b - phis[i]) * j as f32 / sub as f32
            };
            let xy = at(a, r_mid);
            [xy[0], xy[1], z]
        }));
    }
    let end = at(phi_stop, r_mid);
    line.push([end[0], end[1], z_top]);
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
