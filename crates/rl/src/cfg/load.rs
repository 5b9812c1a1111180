//! Loading an [`EnvCfg`] from TOML: `base = "other.toml"` inheritance (or `base = ["a.toml",
//! "b.toml"]`: each base's chain in turn, later over earlier, the file over all), deep merge,
//! strict keys.

use super::EnvCfg;
use crate::error::ConfigError;
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// Top-level tables that belong to the Python learner; the environment accepts and ignores them.
pub const LEARNER_TABLES: [&str; 2] = ["ppo", "runner"];

/// Load a config file, resolving `base` files relative to the file that names them.
pub fn load_config(path: impl AsRef<Path>) -> Result<EnvCfg, ConfigError> {
    let path = path.as_ref();
    let table = resolve_table(path, &mut Vec::new())?;
    from_table(table, &path.display().to_string())
}

/// Parse a config from TOML text; `base` paths resolve against `base_dir`.
pub fn load_config_str(text: &str, base_dir: &Path) -> Result<EnvCfg, ConfigError> {
    let table = parse(text, "<string>")?;
    let table = apply_base(table, base_dir, "<string>", &mut Vec::new())?;
    from_table(table, "<string>")
}

fn from_table(mut table: Table, label: &str) -> Result<EnvCfg, ConfigError> {
    for t in LEARNER_TABLES {
        table.remove(t);
    }
    // Files override the defaults key by key (so `[reward.weights]` in a file changes only the
    // weights it names); unknown keys survive the merge and are rejected below.
    let mut full = match toml::Value::try_from(EnvCfg::default()) {
        Ok(Value::Table(t)) => t,
        _ => unreachable!("EnvCfg serialises to a table"),
    };
    merge_into(&mut full, table);
    let de = toml::Value::Table(full);
    let cfg: EnvCfg = serde_path_to_error::deserialize(de).map_err(|e| ConfigError::BadKey {
        path: label.to_string(),
        key: e.path().to_string(),
        message: e.inner().to_string(),
    })?;
    cfg.validate()?;
    Ok(cfg)
}

fn parse(text: &str, label: &str) -> Result<Table, ConfigError> {
    text.parse::<Table>().map_err(|e| ConfigError::Parse {
        path: label.to_string(),
        message: e.to_string(),
    })
}

/// The files of a config's `base` chain, the base-most first, each with its own tables (its
/// `base` key removed): what [`config_document`] merges. Cycles and unreadable files are errors
/// naming the file.
pub fn config_layers(path: impl AsRef<Path>) -> Result<Vec<(PathBuf, Table)>, ConfigError> {
    let mut out = Vec::new();
    collect_layers(path.as_ref(), &mut Vec::new(), &mut out)?;
    Ok(out)
}

/// The whole document of a config file, learner tables included: its `base` chain deep-merged
/// ([`merge_into`], the file over its base), `base` removed. Python's learner reads its
/// `[ppo]` and `[runner]` tables from this (through the binding).
pub fn config_document(path: impl AsRef<Path>) -> Result<Table, ConfigError> {
    resolve_table(path.as_ref(), &mut Vec::new())
}

fn resolve_table(path: &Path, stack: &mut Vec<PathBuf>) -> Result<Table, ConfigError> {
    let mut layers = Vec::new();
    collect_layers(path, stack, &mut layers)?;
    let mut merged = Table::new();
    for (_, t) in layers {
        merge_into(&mut merged, t);
    }
    Ok(merged)
}

/// Push the layers of `path`'s chain onto `out`, base-most first.
fn collect_layers(
    path: &Path,
    stack: &mut Vec<PathBuf>,
    out: &mut Vec<(PathBuf, Table)>,
) -> Result<(), ConfigError> {
    let label = path.display().to_string();
    let canon = path.canonicalize().map_err(|e| ConfigError::Io {
        path: label.clone(),
        source: e,
    })?;
    if stack.contains(&canon) {
        return Err(ConfigError::BaseCycle { path: label });
    }
    let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Io {
        path: label.clone(),
        source: e,
    })?;
    let mut table = parse(&text, &label)?;
    let bases = take_bases(&mut table, &label)?;
    if !bases.is_empty() {
        stack.push(canon);
        let dir = path.parent().unwrap_or(Path::new("."));
        let r = bases
            .iter()
            .try_for_each(|b| collect_layers(&dir.join(b), stack, out));
        stack.pop();
        r?;
    }
    out.push((path.to_path_buf(), table));
    Ok(())
}

/// Remove and return `table`'s `base` paths, in merge order: none, one (`base = "a.toml"`) or
/// several (`base = ["a.toml", "b.toml"]`).
fn take_bases(table: &mut Table, label: &str) -> Result<Vec<String>, ConfigError> {
    let bad = || ConfigError::BadKey {
        path: label.to_string(),
        key: "base".into(),
        message: "must be a path string or an array of path strings".into(),
    };
    match table.remove("base") {
        None => Ok(vec![]),
        Some(Value::String(b)) => Ok(vec![b]),
        Some(Value::Array(items)) => items
            .into_iter()
            .map(|v| match v {
                Value::String(b) => Ok(b),
                _ => Err(bad()),
            })
            .collect(),
        Some(_) => Err(bad()),
    }
}

fn apply_base(
    mut table: Table,
    dir: &Path,
    label: &str,
    stack: &mut Vec<PathBuf>,
) -> Result<Table, ConfigError> {
    let mut merged = Table::new();
    for base in take_bases(&mut table, label)? {
        merge_into(&mut merged, resolve_table(&dir.join(base), stack)?);
    }
    merge_into(&mut merged, table);
    Ok(merged)
}

/// One `KEY=VALUE` override (`reward.weights.termination=-100`, `task.terrains=["spiral"]`) as
/// the table it stands for: `KEY = VALUE` read as TOML (a dotted key is nested tables), or with
/// the value as a bare string when it is not TOML (`runner.device=cuda`).
pub fn parse_override(item: &str) -> Result<Table, ConfigError> {
    let bad = || {
        ConfigError::Invalid(format!(
            "--set {item:?}: expected KEY=VALUE with a dotted key, e.g. runner.num_envs=512"
        ))
    };
    let (key, value) = item.split_once('=').ok_or_else(bad)?;
    let (key, value) = (key.trim(), value.trim());
    format!("{key} = {value}")
        .parse::<Table>()
        .or_else(|_| format!("{key} = {}", Value::String(value.into())).parse::<Table>())
        .map_err(|_| bad())
}

/// `cfg` with the overrides applied, checked like a file: an unknown key or a bad value is an
/// error naming it.
pub fn apply_overrides(cfg: &EnvCfg, overrides: &[Table]) -> Result<EnvCfg, ConfigError> {
    if overrides.is_empty() {
        return Ok(cfg.clone());
    }
    let mut table: Table = cfg
        .to_toml()
        .parse()
        .expect("a resolved config is valid TOML");
    for over in overrides {
        merge_into(&mut table, over.clone());
    }
    from_table(table, "--set")
}

/// The registry of task names (`configs/tasks.toml`, shared with `stairdog.tasks`): the config
/// file a name stands for, relative to `configs_dir`; `None` for a name it does not list.
pub fn task_config(name: &str, configs_dir: &Path) -> Result<Option<PathBuf>, ConfigError> {
    let file = configs_dir.join("tasks.toml");
    let text = std::fs::read_to_string(&file).map_err(|e| ConfigError::Io {
        path: file.display().to_string(),
        source: e,
    })?;
    let doc = parse(&text, &file.display().to_string())?;
    Ok(doc
        .get("tasks")
        .and_then(Value::as_table)
        .and_then(|t| t.get(name))
        .and_then(Value::as_str)
        .map(|f| configs_dir.join(f)))
}

/// Deep merge: tables merge key by key, every other value in `over` replaces the base's.
pub fn merge_into(base: &mut Table, over: Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(Value::Table(b)), Value::Table(o)) => merge_into(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    fn tmpdir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("stairdog-cfg-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn override_file_changes_only_what_it_names() {
        let d = tmpdir("override");
        write(
            &d,
            "base.toml",
            "[task]\nepisode_length_s = 12.0\n[reward.weights]\ntermination = -5.0\n",
        );
        let p = write(
            &d,
            "child.toml",
            "base = \"base.toml\"\n[reward.weights]\nflying_all_feet = -2.0\n",
        );
        let c = load_config(&p).unwrap();
        assert_eq!(c.task.episode_length_s, 12.0);
        assert_eq!(c.reward.weights["termination"], -5.0);
        assert_eq!(c.reward.weights["flying_all_feet"], -2.0);
        // untouched defaults survive the merge
        assert_eq!(c.reward.weights["action_rate_l2"], -0.01);
    }

    #[test]
    fn layers_come_base_first_and_the_document_merges_them_file_over_base() {
        let d = tmpdir("layers");
        write(
            &d,
            "a.toml",
            "[ppo]\ngamma = 0.9\nlam = 0.8\n[task]\nepisode_length_s = 7.0\n",
        );
        std::fs::create_dir_all(d.join("sub")).unwrap();
        let b = write(
            &d.join("sub"),
            "b.toml",
            "base = \"../a.toml\"\n[ppo]\nlam = 0.7\n",
        );
        let layers = config_layers(&b).unwrap();
        let names: Vec<_> = layers
            .iter()
            .map(|(p, _)| p.file_name().unwrap().to_owned())
            .collect();
        assert_eq!(names, ["a.toml", "b.toml"]);
        assert!(layers.iter().all(|(_, t)| !t.contains_key("base")));
        let doc = config_document(&b).unwrap();
        let ppo = doc["ppo"].as_table().unwrap();
        assert_eq!(
            (ppo["gamma"].as_float(), ppo["lam"].as_float()),
            (Some(0.9), Some(0.7))
        );
        assert_eq!(doc["task"]["episode_length_s"].as_float(), Some(7.0));
        // The env part of the document is what load_config reads.
        assert_eq!(load_config(&b).unwrap().task.episode_length_s, 7.0);
    }

    #[test]
    fn several_bases_merge_in_order_under_the_file_and_a_bad_one_is_an_error() {
        let d = tmpdir("bases");
        write(
            &d,
            "root.toml",
            "[task]\nepisode_length_s = 9.0\nmax_tilt_rad = 0.9\n",
        );
        write(
            &d,
            "recipe.toml",
            "base = \"root.toml\"\n[task]\nmax_tilt_rad = 0.8\n[randomization]\npush_max_mps = 0.1\n",
        );
        write(
            &d,
            "dr.toml",
            "[randomization]\nenabled = true\npush_max_mps = 0.5\n",
        );
        let p = write(
            &d,
            "arm.toml",
            "base = [\"recipe.toml\", \"dr.toml\"]\n[task]\nepisode_length_s = 11.0\n",
        );
        let names: Vec<_> = config_layers(&p)
            .unwrap()
            .iter()
            .map(|(p, _)| p.file_name().unwrap().to_owned())
            .collect();
        assert_eq!(names, ["root.toml", "recipe.toml", "dr.toml", "arm.toml"]);
        let c = load_config(&p).unwrap();
        assert_eq!(c.task.episode_length_s, 11.0); // the file over its bases
        assert_eq!(c.task.max_tilt_rad, 0.8); // the first base's chain, its own file over its root
        assert!(c.randomization.enabled);
        assert_eq!(c.randomization.push_max_mps, 0.5); // the later base over the earlier
        let text = "base = [\"recipe.toml\", \"dr.toml\"]\n";
        assert_eq!(load_config_str(text, &d).unwrap(), {
            let mut want = c.clone();
            want.task.episode_length_s = 9.0;
            want
        });
        for bad in ["base = [\"dr.toml\", 3]\n", "base = 3\n"] {
            let e = load_config_str(bad, &d).unwrap_err().to_string();
            assert!(
                e.contains("base") && e.contains("array of path strings"),
                "{e}"
            );
        }
    }

    #[test]
    fn unknown_key_is_an_error_naming_its_path() {
        let d = tmpdir("unknown");
        let p = write(&d, "bad.toml", "[reward]\nsigma_nav_fin_m = 1.0\n");
        let e = load_config(&p).unwrap_err().to_string();
        assert!(e.contains("sigma_nav_fin_m") && e.contains("reward"), "{e}");
    }

    #[test]
    fn learner_tables_are_ignored() {
        let c = load_config_str(
            "[ppo]\nlearning_rate = 1e-3\n[runner]\nmax_iterations = 3\n",
            Path::new("."),
        )
        .unwrap();
        assert_eq!(c, EnvCfg::default());
    }

    #[test]
    fn a_progress_bar_outside_zero_to_one_or_without_its_switch_is_an_error_naming_the_keys() {
        let error = |text: &str| {
            load_config_str(text, Path::new("."))
                .unwrap_err()
                .to_string()
        };
        let e = error("[curriculum]\ndemote_below_progress = 1.5\n");
        assert!(e.contains("curriculum.demote_below_progress"), "{e}");
        let ignored = error("[curriculum]\ndemote_below_progress = 0.5\n");
        assert!(ignored.contains("demote_on_failure"), "{ignored}");
        let ok = load_config_str(
            "[curriculum]\ndemote_on_failure = false\ndemote_below_progress = 0.5\n",
            Path::new("."),
        )
        .unwrap();
        assert_eq!(ok.curriculum.demote_below_progress, 0.5);
    }

    #[test]
    fn overrides_change_what_they_name_and_bad_ones_are_errors_naming_the_key() {
        let base = EnvCfg::default();
        let sets = [
            parse_override("reward.weights.termination=-100").unwrap(),
            parse_override("task.terrains=[\"spiral\"]").unwrap(),
            parse_override("randomization.enabled = true").unwrap(),
        ];
        let c = apply_overrides(&base, &sets).unwrap();
        assert_eq!(c.reward.weights["termination"], -100.0);
        assert_eq!(c.task.terrains, vec![stairdog_terrain::TerrainKind::Spiral]);
        assert!(c.randomization.enabled);
        assert_eq!(c.sim, base.sim);
        for (item, key) in [
            ("task.no_such=1", "no_such"),
            ("sim.decimation=0", "decimation"),
            ("task.terrains=[\"ladder\"]", "terrains"),
        ] {
            let e = apply_overrides(&base, &[parse_override(item).unwrap()])
                .unwrap_err()
                .to_string();
            assert!(e.contains(key), "{item}: {e}");
        }
        for bad in ["novalue", "=1", "a..b=1"] {
            assert!(parse_override(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn shipped_task_names_find_their_configs() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        let p = task_config("Stairdog-Spiral-v0", &dir).unwrap().unwrap();
        assert!(p.ends_with("stage2_spiral.toml") && p.is_file());
        assert_eq!(task_config("Stairdog-Ladder-v0", &dir).unwrap(), None);
    }

    #[test]
    fn base_cycle_is_detected() {
        let d = tmpdir("cycle");
        write(&d, "a.toml", "base = \"b.toml\"\n");
        let p = write(&d, "b.toml", "base = \"a.toml\"\n");
        let e = load_config(&p).unwrap_err();
        assert!(matches!(e, ConfigError::BaseCycle { .. }), "{e}");
    }

    #[test]
    fn missing_file_names_it() {
        let e = load_config("/no/such/stairdog.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("/no/such/stairdog.toml"), "{e}");
    }
}
