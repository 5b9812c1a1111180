//! Pins the level tables: training levels run from the paper's easy to hard settings and every
//! difficulty measure is monotonic in the level; test levels have the paper's risers (4 to
//! 14 cm) and are not copies of any training level.

use stairdog_terrain::{
    LevelSpec, ShapeParams, StairParams, TerrainCfg, TerrainError, TerrainKind, generate,
};

fn train(kind: TerrainKind) -> Vec<(StairParams, f32)> {
    let cfg = TerrainCfg::default();
    (0..cfg.train_levels)
        .map(|level| {
            let t = generate(kind, LevelSpec::Train { level }, &cfg, 0).unwrap();
            let len = t.centerline().length();
            (t.params, len)
        })
        .collect()
}

/// The "longer with difficulty" measure of each kind.
fn length(p: &StairParams) -> f32 {
    match p.shape {
        ShapeParams::Pyramid { .. } => 0.0,
        ShapeParams::Straight { .. } => p.steps as f32,
        ShapeParams::LShaped { second_steps, .. } => second_steps as f32,
        ShapeParams::Spiral { revolutions, .. } => revolutions,
    }
}

#[test]
fn training_levels_get_monotonically_harder() {
    for kind in TerrainKind::ALL {
        let levels = train(kind);
        for w in levels.windows(2) {
            let ((a, la), (b, lb)) = (&w[0], &w[1]);
            assert!(
                b.riser_m > a.riser_m,
                "{kind}: riser {} -> {}",
                a.riser_m,
                b.riser_m
            );
            assert!(b.total_rise_m >= a.total_rise_m, "{kind}: rise");
            if kind.is_stair() {
                assert!(
                    b.width_m < a.width_m,
                    "{kind}: width {} -> {}",
                    a.width_m,
                    b.width_m
                );
                assert!(
                    length(b) >= length(a),
                    "{kind}: length {} -> {}",
                    length(a),
                    length(b)
                );
                assert!(b.steps >= a.steps, "{kind}: steps");
                // The L's path also shortens as its landing narrows, so only its step counts grow.
                if kind != TerrainKind::LShaped {
                    assert!(lb >= la, "{kind}: centerline {la} -> {lb}");
                }
            }
        }
        let (first, last) = (&levels[0].0, &levels[levels.len() - 1].0);
        assert!(
            length(last) > length(first) || kind == TerrainKind::Pyramid,
            "{kind}: stairs get longer"
        );
    }
}

#[test]
fn training_ranges_are_the_papers() {
    let p = train(TerrainKind::Pyramid);
    assert_eq!((p[0].0.riser_m, p[9].0.riser_m), (0.0, 0.12));
    for kind in [
        TerrainKind::Straight,
        TerrainKind::LShaped,
        TerrainKind::Spiral,
    ] {
        let l = train(kind);
        assert_eq!((l[0].0.riser_m, l[9].0.riser_m), (0.02, 0.12), "{kind}");
        assert_eq!((l[0].0.width_m, l[9].0.width_m), (2.0, 1.4), "{kind}");
    }
    let l = train(TerrainKind::LShaped);
    let second = |p: &StairParams| match p.shape {
        ShapeParams::LShaped { second_steps, .. } => second_steps as f32 * p.tread_m,
        _ => unreachable!(),
    };
    assert_eq!(
        (second(&l[0].0), second(&l[9].0)),
        (0.0, 3.0),
        "L second flight 0 -> 3 m"
    );
    let s = train(TerrainKind::Spiral);
    assert_eq!(
        (length(&s[0].0), length(&s[9].0)),
        (0.2, 0.5),
        "spiral 0.2 -> 0.5 revolutions"
    );
}

#[test]
fn flat_pyramid_level_is_flat() {
    let t = generate(
        TerrainKind::Pyramid,
        LevelSpec::Train { level: 0 },
        &TerrainCfg::default(),
        0,
    )
    .unwrap();
    assert_eq!(t.pieces.len(), 1, "only the floor");
    for i in -50..50 {
        assert_eq!(t.height_at(i as f32 * 0.1, i as f32 * -0.07), 0.0);
    }
}

#[test]
fn test_levels_have_the_papers_risers_and_are_not_training_copies() {
    let cfg = TerrainCfg::default();
    for kind in TerrainKind::ALL {
        let training = train(kind);
        for level in 0..6 {
            let t = generate(kind, LevelSpec::Test { level }, &cfg, 0).unwrap();
            let p = &t.params;
            assert!(
                (p.riser_m - (0.04 + 0.02 * level as f32)).abs() < 1e-6,
                "{kind} test {level}: riser {}",
                p.riser_m
            );
            for (q, _) in &training {
                let same = p.tread_m == q.tread_m && p.width_m == q.width_m && p.steps == q.steps;
                assert!(!same, "{kind} test {level} copies training {:?}", q.spec);
            }
        }
        assert!(matches!(
            generate(kind, LevelSpec::Test { level: 6 }, &cfg, 0),
            Err(TerrainError::LevelOutOfRange {
                table: "test",
                level: 6,
                count: 6,
                ..
            })
        ));
        assert!(matches!(
            generate(kind, LevelSpec::Train { level: 10 }, &cfg, 0),
            Err(TerrainError::LevelOutOfRange {
                table: "train",
                level: 10,
                count: 10,
                ..
            })
        ));
    }
}

#[test]
fn test_tables_use_both_turns_and_differ_from_training_in_tread() {
    let cfg = TerrainCfg::default();
    for kind in [TerrainKind::LShaped, TerrainKind::Spiral] {
        let turns: Vec<_> = (0..6)
            .map(|level| {
                generate(kind, LevelSpec::Test { level }, &cfg, 0)
                    .unwrap()
                    .params
                    .turn()
            })
            .collect();
        assert!(
            turns.contains(&Some(stairdog_terrain::Turn::Left))
                && turns.contains(&Some(stairdog_terrain::Turn::Right)),
            "{kind}"
        );
    }
    let treads: Vec<f32> = (0..6)
        .map(|level| {
            generate(TerrainKind::Straight, LevelSpec::Test { level }, &cfg, 0)
                .unwrap()
                .params
                .tread_m
        })
        .collect();
    assert!(treads.iter().all(|&t| t != 0.30), "{treads:?}");
}
