//! Pins that `height_at` is the top of the collider pieces the simulator gets: at random points
//! on every piece's top face (away from edges) and anywhere on and around the terrain it
//! matches a reference computed from the pieces alone, and across every riser it is exact on
//! both sides (1e-4 m away) and takes the higher tread on the edge itself.

mod common;

use common::{Reference, rng, terrains};
use rand::Rng;
use stairdog_terrain::TerrainKind;

/// Points closer than this to any piece edge are skipped by the random comparisons, m.
const EDGE_MARGIN_M: f32 = 1e-3;

#[test]
fn every_piece_top_matches_height_at_inside_its_footprint() {
    let mut r = rng(11);
    for t in terrains(&TerrainKind::ALL) {
        let reference = Reference::new(&t);
        for (pi, (poly, top, _)) in reference.pieces.iter().enumerate().skip(1) {
            let (mut visible, mut checked) = (0, 0);
            let lo = [
                poly.iter().map(|p| p[0]).fold(f32::INFINITY, f32::min),
                poly.iter().map(|p| p[1]).fold(f32::INFINITY, f32::min),
            ];
            let hi = [
                poly.iter().map(|p| p[0]).fold(f32::NEG_INFINITY, f32::max),
                poly.iter().map(|p| p[1]).fold(f32::NEG_INFINITY, f32::max),
            ];
            for _ in 0..40 {
                let (x, y) = (r.random_range(lo[0]..hi[0]), r.random_range(lo[1]..hi[1]));
                if common::inside_distance(poly, x, y) < EDGE_MARGIN_M {
                    continue;
                }
                let Some(expect) = reference.height(x, y, EDGE_MARGIN_M) else {
                    continue;
                };
                let got = t.height_at(x, y);
                assert!(
                    (got - expect).abs() <= 1e-3,
                    "{} {:?}: piece {pi} at ({x}, {y}): height_at {got}, pieces say {expect}",
                    t.kind,
                    t.params.spec
                );
                checked += 1;
                if expect == *top {
                    visible += 1;
                }
            }
            // Spiral wedges overlap the outer wall by a sliver; everything else is seen from above.
            assert!(
                checked == 0 || visible > 0,
                "{} {:?}: piece {pi} is never the top surface",
                t.kind,
                t.params.spec
            );
        }
    }
}

#[test]
fn height_at_matches_the_pieces_everywhere_and_is_the_floor_outside() {
    let mut r = rng(12);
    for t in terrains(&TerrainKind::ALL) {
        let reference = Reference::new(&t);
        let [lo, hi] = t.bounds;
        for _ in 0..3000 {
            let x = r.random_range(lo[0] - 2.0..hi[0] + 2.0);
            let y = r.random_range(lo[1] - 2.0..hi[1] + 2.0);
            let Some(expect) = reference.height(x, y, EDGE_MARGIN_M) else {
                continue;
            };
            let got = t.height_at(x, y);
            assert!(
                (got - expect).abs() <= 1e-3,
                "{} {:?} at ({x}, {y}): height_at {got}, pieces say {expect}",
                t.kind,
                t.params.spec
            );
        }
        for (x, y) in [
            (lo[0] - 0.01, 0.0),
            (hi[0] + 0.01, 0.0),
            (0.0, lo[1] - 0.01),
            (0.0, hi[1] + 0.01),
            (1e6, -1e6),
        ] {
            assert_eq!(t.height_at(x, y), t.floor_height_m);
        }
    }
}

#[test]
fn risers_are_exact_on_both_sides_and_the_edge_takes_the_higher_tread() {
    for t in terrains(&TerrainKind::ALL) {
        let cl = t.centerline();
        for s in cl.step_positions() {
            let p = cl.point_at(s);
            let yaw = cl.yaw_at(s + 1e-3);
            let (dx, dy) = (yaw.cos(), yaw.sin());
            let before = cl.point_at(s - 1e-3)[2];
            let after = p[2];
            // Spiral risers are radial and the centerline crosses them square; the others are
            // axis-aligned. Either way 1e-4 m either side is on the neighbouring tread.
            assert_eq!(
                t.height_at(p[0] - 1e-4 * dx, p[1] - 1e-4 * dy),
                before,
                "{} {:?} s={s}",
                t.kind,
                t.params.spec
            );
            assert_eq!(
                t.height_at(p[0] + 1e-4 * dx, p[1] + 1e-4 * dy),
                after,
                "{} {:?} s={s}",
                t.kind,
                t.params.spec
            );
            if t.kind != TerrainKind::Spiral {
                // Axis-aligned edges are representable exactly: the edge itself is the higher side.
                assert_eq!(
                    t.height_at(p[0], p[1]),
                    before.max(after),
                    "{} {:?} s={s}",
                    t.kind,
                    t.params.spec
                );
            }
        }
    }
}
