//! Pins the centerline contract: it runs from the approach floor (before the first riser) to
//! the top landing along the middle of the stairs, stays on tread and landing surfaces with its
//! z equal to `height_at` below it, keeps clear of the walls, has strictly increasing arc
//! length, and `project` / `point_at` / `yaw_at` agree with each other.

mod common;

use common::terrains;
use stairdog_terrain::{ShapeParams, TerrainCfg, TerrainKind};

#[test]
fn centerline_stays_on_treads_in_the_middle_of_the_stairs() {
    let cfg = TerrainCfg::default();
    for t in terrains(&[
        TerrainKind::Straight,
        TerrainKind::LShaped,
        TerrainKind::Spiral,
    ]) {
        let cl = t.centerline();
        let risers = cl.step_positions();
        assert_eq!(
            risers.len(),
            t.params.steps,
            "{} {:?}: the centerline crosses every riser once",
            t.kind,
            t.params.spec
        );
        assert!(
            (risers[0] - cfg.spawn.approach_m).abs() < 1e-5,
            "first riser at s = approach"
        );
        assert_eq!(cl.points()[0], [-cfg.spawn.approach_m, 0.0, 0.0]);
        assert_eq!(
            cl.point_at(cl.length())[2],
            t.params.total_rise_m,
            "ends on the top landing"
        );
        // Half the width less a margin: spiral chords cut a little into the wedges.
        let clear = 0.5 * t.params.width_m
            - if t.kind == TerrainKind::Spiral {
                0.05
            } else {
                0.02
            };
        let n = (cl.length() / 0.01) as usize;
        for i in 0..=n {
            let s = i as f32 * cl.length() / n as f32;
            if risers.iter().any(|&r| (s - r).abs() < 1e-3) {
                continue;
            }
            let p = cl.point_at(s);
            assert_eq!(
                t.height_at(p[0], p[1]),
                p[2],
                "{} {:?}: s={s} at {p:?}",
                t.kind,
                t.params.spec
            );
            if s < cfg.spawn.approach_m {
                continue;
            }
            let yaw = cl.yaw_at(s);
            for side in [-clear, clear] {
                let (x, y) = (p[0] - side * yaw.sin(), p[1] + side * yaw.cos());
                assert!(
                    t.height_at(x, y) <= t.walkable_top_m(),
                    "{} {:?}: wall {side} m beside s={s}",
                    t.kind,
                    t.params.spec
                );
            }
        }
    }
}

#[test]
fn arc_length_is_strictly_increasing_and_matches_the_points() {
    for t in terrains(&TerrainKind::ALL) {
        let cl = t.centerline();
        let (pts, s) = (cl.points(), cl.arc_lengths());
        assert_eq!(pts.len(), s.len());
        assert_eq!(s[0], 0.0);
        for i in 1..pts.len() {
            assert!(
                s[i] > s[i - 1],
                "{} {:?}: s not increasing at {i}",
                t.kind,
                t.params.spec
            );
            let d = (pts[i][0] - pts[i - 1][0]).hypot(pts[i][1] - pts[i - 1][1]);
            assert!((s[i] - s[i - 1] - d).abs() < 1e-5);
        }
        assert_eq!(cl.length(), s[s.len() - 1]);
    }
}

#[test]
fn project_inverts_point_at_and_yaw_follows_the_line() {
    for t in terrains(&TerrainKind::ALL) {
        let cl = t.centerline();
        for i in 1..100 {
            let s = cl.length() * i as f32 / 100.0;
            let p = cl.point_at(s);
            let pr = cl.project(p[0], p[1]);
            assert!(
                pr.distance < 1e-4 && (pr.s - s).abs() < 1e-3,
                "{} {:?}: s={s} projects to {pr:?}",
                t.kind,
                t.params.spec
            );
            // A point beside the line projects back onto it at the side distance.
            let yaw = cl.yaw_at(s);
            let (x, y) = (p[0] - 0.2 * yaw.sin(), p[1] + 0.2 * yaw.cos());
            let side = cl.project(x, y);
            assert!(
                side.distance <= 0.2 + 1e-4,
                "{} {:?}: {side:?}",
                t.kind,
                t.params.spec
            );
            // Heading: the direction to a point a little further on.
            let q = cl.point_at(s + 1e-3);
            if (q[0] - p[0]).hypot(q[1] - p[1]) > 5e-4 {
                let dir = (q[1] - p[1]).atan2(q[0] - p[0]);
                let err = (dir - yaw + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU)
                    - std::f32::consts::PI;
                assert!(
                    err.abs() < 0.1,
                    "{} {:?}: yaw {yaw} vs direction {dir} at s={s}",
                    t.kind,
                    t.params.spec
                );
            }
        }
    }
}

#[test]
fn spiral_centerline_follows_the_mid_radius() {
    for t in terrains(&[TerrainKind::Spiral]) {
        let ShapeParams::Spiral {
            column_radius_m,
            outer_radius_m,
            ..
        } = t.params.shape
        else {
            panic!()
        };
        let mid = 0.5 * (column_radius_m + outer_radius_m);
        let cy = if t.params.turn() == Some(stairdog_terrain::Turn::Left) {
            mid
        } else {
            -mid
        };
        for p in t
            .centerline()
            .points()
            .iter()
            .filter(|p| p[0] > 0.0 || p[1].abs() > 1e-6)
        {
            assert!(
                ((p[0]).hypot(p[1] - cy) - mid).abs() < 1e-4,
                "{:?}: {p:?} off the mid radius",
                t.params.spec
            );
        }
    }
}

#[test]
fn pyramid_centerline_is_a_ray_from_the_centre() {
    for t in terrains(&[TerrainKind::Pyramid]) {
        let ShapeParams::Pyramid { tile_m, .. } = t.params.shape else {
            panic!()
        };
        let cl = t.centerline();
        assert_eq!(cl.points()[0][..2], [0.0, 0.0]);
        assert!((cl.length() - 0.5 * tile_m).abs() < 1e-5);
        assert!(cl.points().iter().all(|p| p[1] == 0.0));
    }
}
