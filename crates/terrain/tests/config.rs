//! Pins the config format: `TerrainCfg` round-trips through TOML, partial files override only
//! what they name, unknown keys are errors, level rows must be complete, and kinds use their
//! lowercase names.

use stairdog_terrain::{TerrainCfg, TerrainKind, TurnChoice};

#[test]
fn default_config_round_trips_through_toml() {
    let cfg = TerrainCfg::default();
    let text = toml::to_string(&cfg).unwrap();
    let back: TerrainCfg = toml::from_str(&text).unwrap();
    assert_eq!(back, cfg);
}

#[test]
fn partial_files_override_only_what_they_name() {
    let cfg: TerrainCfg = toml::from_str(
        r#"
        train_levels = 12
        [lshaped]
        walls = false
        [lshaped.hard]
        riser_m = 0.14
        tread_m = 0.28
        width_m = 1.3
        first_steps = 7
        second_flight_m = 3.5
        top_landing_m = 1.0
        turn = "left"
        [[spiral.test]]
        riser_m = 0.16
        tread_m = 0.3
        width_m = 1.5
        column_radius_m = 0.3
        revolutions = 0.4
        top_landing_m = 1.0
        turn = "random"
        "#,
    )
    .unwrap();
    let d = TerrainCfg::default();
    assert_eq!(cfg.train_levels, 12);
    assert!(!cfg.lshaped.walls);
    assert_eq!(cfg.lshaped.hard.turn, TurnChoice::Left);
    assert_eq!(cfg.lshaped.easy, d.lshaped.easy);
    assert_eq!(
        cfg.spiral.test.len(),
        1,
        "a table given replaces the default table"
    );
    assert_eq!(cfg.straight, d.straight);
    assert_eq!(cfg.goal, d.goal);
}

#[test]
fn unknown_keys_and_incomplete_rows_are_errors() {
    let e = toml::from_str::<TerrainCfg>("[straight]\nwall = true\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("wall"), "{e}");
    let e = toml::from_str::<TerrainCfg>("[straight.hard]\nriser_m = 0.1\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing field"), "{e}");
    assert!(toml::from_str::<TerrainCfg>("colour = 1\n").is_err());
}

#[test]
fn kinds_serialise_with_their_lowercase_names() {
    #[derive(serde::Serialize, serde::Deserialize)]
    struct K {
        kinds: Vec<TerrainKind>,
    }
    let text = toml::to_string(&K {
        kinds: TerrainKind::ALL.to_vec(),
    })
    .unwrap();
    assert_eq!(
        text.trim(),
        r#"kinds = ["pyramid", "straight", "lshaped", "spiral"]"#
    );
    assert!(toml::from_str::<K>("kinds = [\"Spiral\"]").is_err());
}
