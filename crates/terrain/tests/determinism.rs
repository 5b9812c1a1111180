//! Pins determinism: the same kind, level, config and seed give the same terrain bit for bit
//! (pieces, parameters, centerline, mesh and every height), and the same sampling RNG gives
//! the same start and goal poses; seeds do change the seeded choices.

mod common;

use common::{rng, specs};
use rand::Rng;
use stairdog_terrain::{TerrainCfg, TerrainKind, Turn, generate};

#[test]
fn same_arguments_give_the_same_terrain_bit_for_bit() {
    let cfg = TerrainCfg::default();
    let mut r = rng(5);
    for kind in TerrainKind::ALL {
        for spec in specs() {
            let a = generate(kind, spec, &cfg, 42).unwrap();
            let b = generate(kind, spec, &cfg.clone(), 42).unwrap();
            assert_eq!(a.params, b.params);
            assert_eq!(a.pieces, b.pieces);
            assert_eq!(a.bounds, b.bounds);
            assert_eq!(a.centerline(), b.centerline());
            assert_eq!(a.mesh(), b.mesh());
            let [lo, hi] = a.bounds;
            for _ in 0..2000 {
                let (x, y) = (r.random_range(lo[0]..hi[0]), r.random_range(lo[1]..hi[1]));
                assert_eq!(a.height_at(x, y).to_bits(), b.height_at(x, y).to_bits());
            }
            let (mut ra, mut rb) = (rng(9), rng(9));
            for _ in 0..20 {
                assert_eq!(a.spawn_train(&mut ra), b.spawn_train(&mut rb));
                assert_eq!(a.spawn_eval(&mut ra), b.spawn_eval(&mut rb));
                assert_eq!(a.sample_goal(&mut ra), b.sample_goal(&mut rb));
            }
        }
    }
}

#[test]
fn seeds_draw_turn_sides_and_pyramid_senses() {
    let cfg = TerrainCfg::default();
    let spec = stairdog_terrain::LevelSpec::Train { level: 5 };
    for kind in [TerrainKind::LShaped, TerrainKind::Spiral] {
        let turns: Vec<Turn> = (0..32)
            .map(|s| {
                generate(kind, spec, &cfg, s)
                    .unwrap()
                    .params
                    .turn()
                    .unwrap()
            })
            .collect();
        let left = turns.iter().filter(|&&t| t == Turn::Left).count();
        assert!((6..=26).contains(&left), "{kind}: {left}/32 left turns");
    }
    let inverted = (0..32)
        .filter(|&s| {
            matches!(
                generate(TerrainKind::Pyramid, spec, &cfg, s)
                    .unwrap()
                    .params
                    .shape,
                stairdog_terrain::ShapeParams::Pyramid { inverted: true, .. }
            )
        })
        .count();
    assert!((6..=26).contains(&inverted), "{inverted}/32 inverted");
    let mut always = cfg.clone();
    always.pyramid.inverted_prob = 1.0;
    for s in 0..8 {
        let t = generate(TerrainKind::Pyramid, spec, &always, s).unwrap();
        assert!(matches!(
            t.params.shape,
            stairdog_terrain::ShapeParams::Pyramid { inverted: true, .. }
        ));
    }
}
