//! Pins the built geometry against the level parameters, found by scanning `height_at` (not
//! read back from the generator): every riser is exactly `riser_m` tall, every tread exactly
//! `tread_m` deep (spiral: the step angle at the mid radius), the number of risers is `steps`,
//! walls stand where they should, and no two pieces leave a gap a foot could slip into.

mod common;

use common::{Reference, inside_distance, terrains};
use stairdog_terrain::{ShapeParams, Terrain, TerrainKind, Turn};

/// Positions (distance from `a`) and heights of every height change along the segment `a -> b`,
/// found by 2 mm sampling and bisection (to float precision).
fn edges(t: &Terrain, a: [f32; 2], b: [f32; 2]) -> Vec<(f32, f32, f32)> {
    let len = (b[0] - a[0]).hypot(b[1] - a[1]);
    let at = |u: f32| {
        t.height_at(
            a[0] + (b[0] - a[0]) * u / len,
            a[1] + (b[1] - a[1]) * u / len,
        )
    };
    let n = (len / 0.002).ceil() as usize;
    let mut out = Vec::new();
    for i in 0..n {
        let (mut lo, mut hi) = (i as f32 * len / n as f32, (i + 1) as f32 * len / n as f32);
        let (h0, h1) = (at(lo), at(hi));
        if h0 == h1 {
            continue;
        }
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if at(mid) == h0 { lo = mid } else { hi = mid }
        }
        out.push((0.5 * (lo + hi), h0, h1));
    }
    out
}

fn assert_flight(t: &Terrain, e: &[(f32, f32, f32)], first: f32, count: usize, z0: f32) {
    let (h, tread) = (t.params.riser_m, t.params.tread_m);
    assert_eq!(
        e.len(),
        count,
        "{} {:?}: risers {e:?}",
        t.kind,
        t.params.spec
    );
    for (k, &(u, lo, hi)) in e.iter().enumerate() {
        assert!(
            (u - (first + k as f32 * tread)).abs() < 2e-5,
            "{} {:?}: riser {k} at {u}",
            t.kind,
            t.params.spec
        );
        assert!(
            (hi - lo - h).abs() < 1e-5,
            "{} {:?}: riser {k} is {} tall, not {h}",
            t.kind,
            t.params.spec,
            hi - lo
        );
        assert!(
            (lo - (z0 + k as f32 * h)).abs() < 1e-5,
            "{} {:?}: riser {k} starts at {lo}",
            t.kind,
            t.params.spec
        );
    }
}

#[test]
fn straight_risers_and_treads_are_as_the_level_says() {
    for t in terrains(&[TerrainKind::Straight]) {
        let ShapeParams::Straight { top_landing_m } = t.params.shape else {
            panic!()
        };
        let n = t.params.steps;
        let x_end = (n - 1) as f32 * t.params.tread_m + top_landing_m;
        let e = edges(&t, [-1.0, 0.1], [x_end - 0.05, 0.1]);
        assert_flight(&t, &e, 1.0, n, 0.0);
        assert_eq!(t.height_at(x_end - 0.05, 0.1), t.params.total_rise_m);
    }
}

#[test]
fn lshaped_risers_and_treads_are_as_the_level_says_on_both_flights() {
    for t in terrains(&[TerrainKind::LShaped]) {
        let ShapeParams::LShaped {
            first_steps: n1,
            second_steps: n2,
            top_landing_m,
            turn,
        } = t.params.shape
        else {
            panic!()
        };
        let (h, tread, hw) = (t.params.riser_m, t.params.tread_m, 0.5 * t.params.width_m);
        let sign = if turn == Turn::Left { 1.0 } else { -1.0 };
        let x_l = (n1 - 1) as f32 * tread;
        let xc = x_l + hw;
        assert_flight(
            &t,
            &edges(&t, [-1.0, -0.1 * sign], [xc, -0.1 * sign]),
            1.0,
            n1,
            0.0,
        );
        let y_end = hw + n2.saturating_sub(1) as f32 * tread + top_landing_m;
        let e = edges(&t, [xc + 0.1, 0.0], [xc + 0.1, sign * (y_end - 0.05)]);
        assert_flight(&t, &e, hw, n2, n1 as f32 * h);
        assert_eq!(
            t.height_at(xc, sign * (y_end - 0.05)),
            t.params.total_rise_m
        );
    }
}

#[test]
fn spiral_risers_are_radial_and_evenly_spaced_at_every_radius() {
    for t in terrains(&[TerrainKind::Spiral]) {
        let ShapeParams::Spiral {
            column_radius_m: r_in,
            outer_radius_m: r_out,
            step_angle_rad,
            turn,
            ..
        } = t.params.shape
        else {
            panic!()
        };
        let mid = 0.5 * (r_in + r_out);
        let sign = if turn == Turn::Left { 1.0 } else { -1.0 };
        let treads = t.params.steps - 1;
        for r in [r_in + 0.05, mid, r_out - 0.05] {
            // Walk the circle of radius r in angle, 1e-4 rad at a time, and bisect each change.
            let at = |phi: f32| t.height_at(r * phi.sin(), sign * (mid - r * phi.cos()));
            let mut risers = Vec::new();
            let mut phi = -0.1f32;
            let stop = treads as f32 * step_angle_rad + 0.05;
            while phi < stop {
                let (h0, h1) = (at(phi), at(phi + 1e-3));
                if h0 != h1 {
                    let (mut lo, mut hi) = (phi, phi + 1e-3);
                    for _ in 0..40 {
                        let m = 0.5 * (lo + hi);
                        if at(m) == h0 { lo = m } else { hi = m }
                    }
                    risers.push((0.5 * (lo + hi), h0, h1));
                }
                phi += 1e-3;
            }
            assert_eq!(
                risers.len(),
                t.params.steps,
                "{:?} r={r}: {risers:?}",
                t.params.spec
            );
            for (k, &(a, lo, hi)) in risers.iter().enumerate() {
                assert!(
                    (a - k as f32 * step_angle_rad).abs() < 2e-5,
                    "{:?} r={r}: riser {k} at {a} rad",
                    t.params.spec
                );
                assert!(
                    (hi - lo - t.params.riser_m).abs() < 1e-5,
                    "{:?} r={r}: riser {k}",
                    t.params.spec
                );
            }
        }
        assert!((mid * step_angle_rad - t.params.tread_m).abs() < 1e-5);
    }
}

#[test]
fn pyramid_rings_are_as_the_level_says_in_both_senses() {
    let mut senses = [false; 2];
    for t in terrains(&[TerrainKind::Pyramid]) {
        let ShapeParams::Pyramid {
            tile_m,
            platform_m,
            rings,
            inverted,
        } = t.params.shape
        else {
            panic!()
        };
        senses[inverted as usize] = true;
        let h = t.params.riser_m;
        let e = edges(&t, [0.0, 0.07], [0.5 * tile_m + 0.5, 0.07]);
        if h == 0.0 {
            assert!(e.is_empty(), "flat level has edges {e:?}");
            continue;
        }
        // Inverted pyramids end in a drop from the last ring to the floor at the tile edge.
        assert_eq!(
            e.len(),
            rings + inverted as usize,
            "{:?}: {e:?}",
            t.params.spec
        );
        for (j, &(u, lo, hi)) in e.iter().take(rings).enumerate() {
            let expect_u = 0.5 * platform_m + j as f32 * t.params.tread_m;
            assert!(
                (u - expect_u).abs() < 2e-5,
                "{:?}: ring edge {j} at {u}, expected {expect_u}",
                t.params.spec
            );
            let step = if inverted { hi - lo } else { lo - hi };
            assert!(
                (step - h).abs() < 1e-5,
                "{:?}: edge {j} is {step} tall",
                t.params.spec
            );
        }
        if inverted {
            let (u, lo, hi) = e[rings];
            assert!(
                (u - 0.5 * tile_m).abs() < 2e-5
                    && hi == 0.0
                    && (lo - t.params.total_rise_m).abs() < 1e-5,
                "{e:?}"
            );
        }
        let centre = if inverted { 0.0 } else { t.params.total_rise_m };
        assert_eq!(t.height_at(0.0, 0.0), centre);
    }
    assert_eq!(
        senses,
        [true, true],
        "default levels and seeds build both senses"
    );
}

/// Whether some piece other than the floor holds `(x, y)` (boundary included, 1 um slack).
fn covered(r: &Reference, x: f32, y: f32) -> bool {
    r.pieces
        .iter()
        .skip(1)
        .any(|(poly, _, _)| inside_distance(poly, x, y) >= -1e-6)
}

#[test]
fn no_piece_edge_has_a_narrow_gap_behind_it() {
    for t in terrains(&TerrainKind::ALL) {
        let r = Reference::new(&t);
        for (pi, (poly, _, _)) in r.pieces.iter().enumerate().skip(1) {
            for i in 0..poly.len() {
                let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
                let len = (q[0] - p[0]).hypot(q[1] - p[1]);
                let n = [(q[1] - p[1]) / len, -(q[0] - p[0]) / len];
                for f in [0.02, 0.5, 0.98] {
                    let m = [p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1])];
                    if covered(&r, m[0] + 1e-4 * n[0], m[1] + 1e-4 * n[1]) {
                        continue;
                    }
                    // Open floor just outside this edge: it must stay open for a foot's width.
                    for d in [0.005, 0.01, 0.02, 0.04] {
                        let (x, y) = (m[0] + d * n[0], m[1] + d * n[1]);
                        assert!(
                            !covered(&r, x, y),
                            "{} {:?}: {d} m gap behind edge {i} of piece {pi} at ({x}, {y})",
                            t.kind,
                            t.params.spec
                        );
                    }
                }
            }
        }
    }
}

fn assert_wall(t: &Terrain, x: f32, y: f32) {
    let top = t.params.total_rise_m + stairdog_terrain::TerrainCfg::default().walls.height_m;
    assert_eq!(
        t.height_at(x, y),
        top,
        "{} {:?}: no wall top at ({x}, {y})",
        t.kind,
        t.params.spec
    );
    let k = t.top_piece_at(x, y).expect("inside the floor");
    assert_eq!(
        t.pieces[k].surface,
        stairdog_terrain::Surface::Wall,
        "{} {:?} at ({x}, {y})",
        t.kind,
        t.params.spec
    );
}

#[test]
fn walls_line_the_flights_and_close_the_top_landing() {
    let wt = stairdog_terrain::TerrainCfg::default().walls.thickness_m;
    for t in terrains(&[
        TerrainKind::Straight,
        TerrainKind::LShaped,
        TerrainKind::Spiral,
    ]) {
        let (tread, hw) = (t.params.tread_m, 0.5 * t.params.width_m);
        let steps = |a: f32, b: f32| (0..=20).map(move |i| a + (b - a) * i as f32 / 20.0);
        match t.params.shape {
            ShapeParams::Straight { top_landing_m } => {
                let x_end = (t.params.steps - 1) as f32 * tread + top_landing_m;
                for x in steps(0.01, x_end + wt - 0.01) {
                    assert_wall(&t, x, hw + 0.5 * wt);
                    assert_wall(&t, x, -hw - 0.5 * wt);
                }
                for y in steps(-hw, hw) {
                    assert_wall(&t, x_end + 0.5 * wt, y);
                }
            }
            ShapeParams::LShaped {
                first_steps,
                second_steps,
                top_landing_m,
                turn,
            } => {
                let s = if turn == Turn::Left { 1.0 } else { -1.0 };
                let x_l = (first_steps - 1) as f32 * tread;
                let x_far = x_l + 2.0 * hw;
                let y_end = hw + second_steps.saturating_sub(1) as f32 * tread + top_landing_m;
                for x in steps(0.01, x_far + wt - 0.01) {
                    assert_wall(&t, x, -s * (hw + 0.5 * wt));
                }
                for y in steps(-hw - wt + 0.01, y_end + wt - 0.01) {
                    assert_wall(&t, x_far + 0.5 * wt, s * y);
                }
                for x in steps(0.01, x_l - 0.01) {
                    assert_wall(&t, x, s * (hw + 0.5 * wt));
                }
                for y in steps(hw + 0.01, y_end + wt - 0.01) {
                    assert_wall(&t, x_l - 0.5 * wt, s * y);
                }
                for x in steps(x_l, x_far) {
                    assert_wall(&t, x, s * (y_end + 0.5 * wt));
                }
            }
            ShapeParams::Spiral {
                column_radius_m: r_in,
                outer_radius_m: r_out,
                landing_angle_rad,
                step_angle_rad,
                turn,
                ..
            } => {
                let s = if turn == Turn::Left { 1.0 } else { -1.0 };
                let mid = r_in + hw;
                let at = |phi: f32, r: f32| (r * phi.sin(), s * (mid - r * phi.cos()));
                let phi_end = (t.params.steps - 1) as f32 * step_angle_rad + landing_angle_rad;
                for k in 0..72 {
                    let (x, y) = at(k as f32 * std::f32::consts::TAU / 72.0, 0.9 * r_in);
                    assert_wall(&t, x, y);
                }
                for phi in steps(0.01, phi_end - 0.01) {
                    let (x, y) = at(phi, r_out + 0.5 * wt);
                    assert_wall(&t, x, y);
                }
                for r in steps(r_in, r_out) {
                    let (x, y) = at(phi_end + 0.5 * wt / r, r);
                    assert_wall(&t, x, y);
                }
            }
            ShapeParams::Pyramid { .. } => unreachable!(),
        }
    }
}

#[test]
fn walls_can_be_switched_off_for_straight_and_l_stairs() {
    let mut cfg = stairdog_terrain::TerrainCfg::default();
    cfg.straight.walls = false;
    cfg.lshaped.walls = false;
    for kind in [TerrainKind::Straight, TerrainKind::LShaped] {
        let t = stairdog_terrain::generate(
            kind,
            stairdog_terrain::LevelSpec::Train { level: 9 },
            &cfg,
            0,
        )
        .unwrap();
        assert!(!t.params.walls);
        assert!(
            t.pieces
                .iter()
                .all(|p| p.surface == stairdog_terrain::Surface::Ground),
            "{kind}"
        );
        let on = stairdog_terrain::generate(
            kind,
            stairdog_terrain::LevelSpec::Train { level: 9 },
            &Default::default(),
            0,
        )
        .unwrap();
        assert!(
            on.pieces
                .iter()
                .any(|p| p.surface == stairdog_terrain::Surface::Wall),
            "{kind}"
        );
    }
}
