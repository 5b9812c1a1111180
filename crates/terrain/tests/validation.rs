//! Pins the errors: invalid parameters (negative heights, zero widths, spirals that would
//! overlap themselves, ...) fail with a message naming the parameter and its value, and
//! unknown kind names list the valid ones.

use stairdog_terrain::{LevelSpec, TerrainCfg, TerrainError, TerrainKind, generate};

fn err(kind: TerrainKind, spec: LevelSpec, cfg: &TerrainCfg) -> (String, String) {
    match generate(kind, spec, cfg, 0) {
        Err(e @ TerrainError::InvalidParam { .. }) => {
            let TerrainError::InvalidParam { ref param, .. } = e else {
                unreachable!()
            };
            (param.clone(), e.to_string())
        }
        other => panic!(
            "{kind} {spec:?}: expected an invalid-parameter error, got {:?}",
            other.map(|t| t.params)
        ),
    }
}

#[test]
fn negative_riser_is_named_with_its_value() {
    let mut cfg = TerrainCfg::default();
    cfg.straight.easy.riser_m = -0.05;
    let (param, msg) = err(TerrainKind::Straight, LevelSpec::Train { level: 0 }, &cfg);
    assert_eq!(param, "straight.easy.riser_m");
    assert!(msg.contains("-0.05") && msg.contains("[0, 100]"), "{msg}");
    // The hard row alone is fine; a level between them is refused at the bad end's key.
    let (param, _) = err(TerrainKind::Straight, LevelSpec::Train { level: 4 }, &cfg);
    assert_eq!(param, "straight.easy.riser_m");
    assert!(
        generate(
            TerrainKind::Straight,
            LevelSpec::Train { level: 9 },
            &cfg,
            0
        )
        .is_ok()
    );
}

#[test]
fn zero_width_and_zero_tread_are_rejected_in_test_rows() {
    let mut cfg = TerrainCfg::default();
    cfg.lshaped.test[2].width_m = 0.0;
    let (param, msg) = err(TerrainKind::LShaped, LevelSpec::Test { level: 2 }, &cfg);
    assert_eq!(param, "lshaped.test[2].width_m");
    assert!(msg.contains("= 0"), "{msg}");
    cfg.spiral.test[0].tread_m = 0.0;
    assert_eq!(
        err(TerrainKind::Spiral, LevelSpec::Test { level: 0 }, &cfg).0,
        "spiral.test[0].tread_m"
    );
    cfg.pyramid.test[1].riser_m = f32::NAN;
    assert_eq!(
        err(TerrainKind::Pyramid, LevelSpec::Test { level: 1 }, &cfg).0,
        "pyramid.test[1].riser_m"
    );
}

#[test]
fn spirals_that_would_overlap_themselves_are_rejected() {
    let mut cfg = TerrainCfg::default();
    cfg.spiral.hard.revolutions = 0.8;
    let (param, msg) = err(TerrainKind::Spiral, LevelSpec::Train { level: 9 }, &cfg);
    assert_eq!(param, "spiral.hard.revolutions");
    assert!(msg.contains("= 0.8:") && msg.contains("0.75"), "{msg}");
    // Few, wide wedges would not be convex quadrilaterals any more.
    cfg.spiral.hard.revolutions = 0.3;
    cfg.spiral.hard.tread_m = 3.0;
    let (param, msg) = err(TerrainKind::Spiral, LevelSpec::Train { level: 9 }, &cfg);
    assert_eq!(param, "spiral.hard.revolutions");
    assert!(msg.contains("90"), "{msg}");
}

#[test]
fn other_bad_settings_are_named() {
    let mut cfg = TerrainCfg::default();
    cfg.pyramid.test[0].tile_m = 3.0;
    let (param, _) = err(TerrainKind::Pyramid, LevelSpec::Test { level: 0 }, &cfg);
    assert_eq!(param, "pyramid.test[0].tile_m");

    let mut cfg = TerrainCfg::default();
    cfg.walls.thickness_m = 0.0;
    assert_eq!(
        err(TerrainKind::Straight, LevelSpec::Train { level: 0 }, &cfg).0,
        "walls.thickness_m"
    );

    let mut cfg = TerrainCfg::default();
    cfg.goal.end_margin_m = 5.0;
    assert_eq!(
        err(TerrainKind::Spiral, LevelSpec::Train { level: 0 }, &cfg).0,
        "goal.end_margin_m"
    );

    let mut cfg = TerrainCfg::default();
    cfg.spawn.train_distance_m = [1.0, 0.3];
    assert_eq!(
        err(TerrainKind::Straight, LevelSpec::Train { level: 0 }, &cfg).0,
        "spawn.train_distance_m"
    );

    let mut cfg = TerrainCfg::default();
    cfg.straight.hard.steps = 0;
    cfg.straight.easy.steps = 0;
    assert_eq!(
        err(TerrainKind::Straight, LevelSpec::Train { level: 3 }, &cfg).0,
        "straight.easy.steps"
    );
}

#[test]
fn unknown_kind_names_list_the_valid_ones() {
    let e = "spiralz".parse::<TerrainKind>().unwrap_err();
    assert_eq!(
        e,
        TerrainError::UnknownKind {
            name: "spiralz".into()
        }
    );
    assert_eq!(
        e.to_string(),
        "unknown terrain kind \"spiralz\"; valid kinds: pyramid, straight, lshaped, spiral"
    );
}
