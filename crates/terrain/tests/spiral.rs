//! Pins the spiral's wedges: consecutive wedges share their boundary corners exactly, the
//! wedges span exactly the stated revolutions from the first riser at angle 0, a walk round the
//! circle at any radius between column and outer wall never meets the floor (no gap) or a
//! wall, and both handedness occur.

mod common;

use common::{footprint, terrains};
use stairdog_terrain::{PieceShape, ShapeParams, Surface, TerrainKind, Turn};
use std::f32::consts::TAU;

#[test]
fn wedges_tile_the_stated_revolutions_without_gaps() {
    let mut hands = [false; 2];
    for t in terrains(&[TerrainKind::Spiral]) {
        let ShapeParams::Spiral {
            column_radius_m: r_in,
            outer_radius_m: r_out,
            revolutions,
            step_angle_rad,
            landing_angle_rad,
            turn,
            ..
        } = t.params.shape
        else {
            panic!()
        };
        hands[(turn == Turn::Left) as usize] = true;
        let s = if turn == Turn::Left { 1.0 } else { -1.0 };
        let mid = 0.5 * (r_in + r_out);
        let treads = t.params.steps - 1;
        assert!((treads as f32 * step_angle_rad - TAU * revolutions).abs() < 1e-5);

        // Wedge pieces (ground hulls), in build order, with their footprints in world xy.
        let wedges: Vec<(Vec<[f32; 2]>, f32)> = t
            .pieces
            .iter()
            .filter(|p| {
                p.surface == Surface::Ground && matches!(p.shape, PieceShape::ConvexHull { .. })
            })
            .map(footprint)
            .collect();
        assert!(
            wedges.len() > treads,
            "{:?}: {} wedges",
            t.params.spec,
            wedges.len()
        );
        // Angle of a world point about the centre, measured from the entry in the climbing sense.
        let angle = |p: [f32; 2]| (p[0]).atan2(-(s * p[1] - mid)).rem_euclid(TAU);
        let mut spans: Vec<(f32, f32)> = wedges
            .iter()
            .map(|(poly, _)| {
                let a: Vec<f32> = poly.iter().map(|&p| angle(p)).collect();
                (
                    a.iter().copied().fold(f32::INFINITY, f32::min),
                    a.iter().copied().fold(f32::NEG_INFINITY, f32::max),
                )
            })
            .collect();
        spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert!(
            spans[0].0.abs() < 1e-5,
            "{:?}: first wedge starts at {}",
            t.params.spec,
            spans[0].0
        );
        for w in spans.windows(2) {
            assert!(
                (w[1].0 - w[0].1).abs() < 1e-5,
                "{:?}: gap or overlap between wedges {w:?}",
                t.params.spec
            );
        }
        let end = spans[spans.len() - 1].1;
        assert!(
            (end - (TAU * revolutions + landing_angle_rad)).abs() < 1e-4,
            "{:?}: wedges end at {end}",
            t.params.spec
        );
        // Shared corners, bit for bit: every wedge corner is a corner of its neighbour too.
        let corners: Vec<Vec<[f32; 2]>> = wedges.iter().map(|w| w.0.clone()).collect();
        for i in 1..corners.len() {
            let shared = corners[i]
                .iter()
                .filter(|c| {
                    corners
                        .iter()
                        .enumerate()
                        .any(|(j, o)| j != i && o.contains(c))
                })
                .count();
            assert!(
                shared >= 2,
                "{:?}: wedge {i} shares {shared} corners",
                t.params.spec
            );
        }

        for r in [r_in + 0.06, mid, r_out - 0.06] {
            for k in 1..2000 {
                let phi = end * k as f32 / 2000.0;
                let (x, y) = (r * phi.sin(), s * (mid - r * phi.cos()));
                let h = t.height_at(x, y);
                assert!(
                    h > 0.0 && h <= t.walkable_top_m(),
                    "{:?}: height {h} at r={r}, phi={phi}",
                    t.params.spec
                );
            }
        }
    }
    assert_eq!(hands, [true, true]);
}
