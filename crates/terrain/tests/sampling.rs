//! Pins start and goal sampling: evaluation starts are the paper's (0.5 m before the first
//! step, lateral U[-0.3, 0.3] m, heading U[-45, 45] deg) on the lower floor; training starts
//! stay in their wider ranges; goals lie on a flat tread or landing (not on an edge, not in a
//! wall) in the upper part of the stairs, near the centerline, with yaw along it; pyramid goals
//! lie in their radius range with any yaw.

mod common;

use common::{rng, terrains};
use stairdog_terrain::{Pose2, TerrainCfg, TerrainKind};
use std::f32::consts::{FRAC_PI_4, PI};

fn spread(v: impl Iterator<Item = f32>) -> (f32, f32) {
    v.fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    })
}

#[test]
fn eval_starts_are_the_papers() {
    for t in terrains(&[
        TerrainKind::Straight,
        TerrainKind::LShaped,
        TerrainKind::Spiral,
    ]) {
        let mut r = rng(3);
        let poses: Vec<Pose2> = (0..1000).map(|_| t.spawn_eval(&mut r)).collect();
        assert!(poses.iter().all(|p| p.x == -0.5));
        let (ylo, yhi) = spread(poses.iter().map(|p| p.y));
        let (alo, ahi) = spread(poses.iter().map(|p| p.yaw));
        assert!(
            ylo >= -0.3 && yhi <= 0.3 && ylo < -0.28 && yhi > 0.28,
            "lateral {ylo}..{yhi}"
        );
        assert!(
            alo >= -FRAC_PI_4 && ahi <= FRAC_PI_4 && alo < -0.75 && ahi > 0.75,
            "heading {alo}..{ahi}"
        );
        // On the lower floor with a body length of room to the first riser.
        assert!(
            poses
                .iter()
                .all(|p| t.height_at(p.x, p.y) == 0.0 && t.is_flat_around(p.x, p.y, 0.3))
        );
    }
}

#[test]
fn training_starts_stay_in_their_ranges() {
    let cfg = TerrainCfg::default();
    for t in terrains(&[
        TerrainKind::Straight,
        TerrainKind::LShaped,
        TerrainKind::Spiral,
    ]) {
        let mut r = rng(4);
        for _ in 0..500 {
            let p = t.spawn_train(&mut r);
            assert!(
                (-cfg.spawn.train_distance_m[1]..=-cfg.spawn.train_distance_m[0]).contains(&p.x),
                "{p:?}"
            );
            assert!(
                p.y.abs() <= cfg.spawn.train_lateral_m && p.yaw.abs() <= FRAC_PI_4,
                "{p:?}"
            );
            assert_eq!(t.height_at(p.x, p.y), 0.0);
        }
    }
    for t in terrains(&[TerrainKind::Pyramid]) {
        let mut r = rng(4);
        let centre = t.height_at(0.0, 0.0);
        for _ in 0..200 {
            let p = t.spawn_train(&mut r);
            assert!(p.x.abs() <= 0.3 && p.y.abs() <= 0.3 && p.yaw.abs() <= PI);
            assert_eq!(
                t.height_at(p.x, p.y),
                centre,
                "starts on the platform or in the pit"
            );
        }
        assert_eq!(t.spawn_eval(&mut r).x, 0.0);
    }
}

#[test]
fn stair_goals_are_on_flat_treads_in_the_upper_stairs_facing_up() {
    let cfg = TerrainCfg::default();
    for t in terrains(&[
        TerrainKind::Straight,
        TerrainKind::LShaped,
        TerrainKind::Spiral,
    ]) {
        let cl = t.centerline();
        let s0 = cfg.spawn.approach_m;
        let mut r = rng(6);
        let (mut on_top, mut on_flight) = (0, 0);
        for _ in 0..300 {
            let g = t.sample_goal(&mut r);
            let h = t.height_at(g.x, g.y);
            assert!(
                t.is_flat_around(g.x, g.y, cfg.goal.edge_margin_m),
                "{} {:?}: goal {g:?} on an edge or wall",
                t.kind,
                t.params.spec
            );
            assert!(
                h > 0.0 && h <= t.walkable_top_m(),
                "{} {:?}: goal {g:?} at height {h}",
                t.kind,
                t.params.spec
            );
            let p = cl.project(g.x, g.y);
            assert!(
                p.distance <= cfg.goal.lateral_m + 1e-4,
                "{} {:?}: goal {g:?} {p:?}",
                t.kind,
                t.params.spec
            );
            let frac = (p.s - s0) / (cl.length() - s0);
            assert!(
                frac >= cfg.goal.s_frac[0] - 0.1,
                "{} {:?}: goal at fraction {frac}",
                t.kind,
                t.params.spec
            );
            let err = (g.yaw - cl.yaw_at(p.s) + PI).rem_euclid(2.0 * PI) - PI;
            // At the L's corner the nearest point can be on the other leg.
            assert!(
                err.abs() < 0.1
                    || (t.kind == TerrainKind::LShaped && (err.abs() - PI / 2.0).abs() < 1e-3),
                "{} {:?}: yaw {} vs {}",
                t.kind,
                t.params.spec,
                g.yaw,
                cl.yaw_at(p.s)
            );
            if h == t.params.total_rise_m {
                on_top += 1
            } else {
                on_flight += 1
            }
        }
        assert!(
            on_top > 0,
            "{} {:?}: no goal on the top landing",
            t.kind,
            t.params.spec
        );
        if t.params.steps >= 8 {
            assert!(
                on_flight > 0,
                "{} {:?}: no goal on the stairs",
                t.kind,
                t.params.spec
            );
        }
    }
}

#[test]
fn pyramid_goals_lie_in_their_ring_with_any_yaw() {
    for t in terrains(&[TerrainKind::Pyramid]) {
        let mut r = rng(8);
        let goals: Vec<Pose2> = (0..500).map(|_| t.sample_goal(&mut r)).collect();
        for g in &goals {
            let d = g.x.hypot(g.y);
            assert!((1.5 - 1e-5..=3.5 + 1e-5).contains(&d), "{g:?}");
        }
        let flat = goals
            .iter()
            .filter(|g| t.is_flat_around(g.x, g.y, 0.05))
            .count();
        assert!(flat > 490, "{} of 500 goals away from edges", flat);
        let (lo, hi) = spread(goals.iter().map(|g| g.yaw));
        assert!(lo < -3.0 && hi > 3.0, "yaw {lo}..{hi}");
    }
}
