//! Pyramid stairs (stage 1): concentric square rings around a square platform, centred on the
//! origin, in either sense.
//!
//! Ring `j` (1-based, counted outwards) covers Chebyshev radii `(p + (j-1) t, p + j t]`
//! around the platform of half side `p`, with `rings = floor((tile/2 - p) / t)`.
//! - Platform on top: the platform is at `rings * h`, ring `j` at `(rings - j) * h`, so the
//!   outermost ring is the floor itself; the robot walks down and out.
//! - Inverted: the pit is the floor (0), ring `j` is at `j * h`, and the outermost ring
//!   reaches the tile edge (a drop to the floor beyond it); the robot climbs out.
//!
//! The centerline (unused by stage-1 rewards) is the ray from the centre along +x to the tile
//! edge.

use crate::centerline::Centerline;
use crate::cfg::TerrainCfg;
use crate::geom::Prism;
use crate::params::{ShapeParams, StairParams};
use crate::piece::Surface;
use crate::sampling::{Goals, Starts};
use crate::terrain::Layout;

pub(crate) fn build(p: &StairParams, cfg: &TerrainCfg) -> Layout {
    let ShapeParams::Pyramid {
        tile_m,
        platform_m,
        rings,
        inverted,
    } = p.shape
    else {
        unreachable!("pyramid params")
    };
    let (h, t) = (p.riser_m, p.tread_m);
    let half = 0.5 * tile_m;
    // edge[j]: outer Chebyshev radius of ring j (edge[0]: the platform's).
    let mut edge: Vec<f32> = (0..=rings)
        .map(|j| 0.5 * platform_m + j as f32 * t)
        .collect();
    if inverted {
        edge[rings] = edge[rings].max(half);
    }
    let height = |j: usize| {
        if inverted {
            j as f32 * h
        } else {
            (rings - j) as f32 * h
        }
    };

    let mut prisms = Vec::new();
    let ground =
        |x: [f32; 2], y: [f32; 2], top: f32| Prism::aabb(x, y, [0.0, top], Surface::Ground);
    if height(0) > 0.0 {
        prisms.push(ground([-edge[0], edge[0]], [-edge[0], edge[0]], height(0)));
    }
    for j in 1..=rings {
        let (i, o, z) = (edge[j - 1], edge[j], height(j));
        if z <= 0.0 {
            continue;
        }
        // The square annulus as four boxes: full-width strips below and above, side strips
        // between them.
        prisms.push(ground([-o, o], [-o, -i], z));
        prisms.push(ground([-o, o], [i, o], z));
        prisms.push(ground([-o, -i], [-i, i], z));
        prisms.push(ground([i, o], [-i, i], z));
    }

    let mut line = vec![[0.0, 0.0, height(0)]];
    line.extend((0..rings).map(|j| [edge[j], 0.0, height(j + 1)]));
    line.push([half.max(edge[rings]), 0.0, height(rings)]);
    Layout {
        prisms,
        centerline: Centerline::new(line),
        starts: Starts::Centre {
            jitter_m: cfg.pyramid.spawn_jitter_m,
        },
        goals: Goals::Ring {
            radius_m: cfg.pyramid.goal_radius_m,
        },
        extent: vec![[-half, -half], [half, half]],
    }
}
