//! Every value of every shipped config, set to something bad (zero, negative, NaN, huge, the
//! wrong type), either loads and runs, or is an error that names its key: never a panic.

use stairdog_rl::cfg::load_config_str;
use stairdog_rl::{VecEnv, load_config};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use toml::{Table, Value};

fn configs_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs")
}

/// Leaves of a resolved config: (dotted path, value). Arrays of tables are walked element by
/// element (`test[2].riser_m`); in an array of plain values only the first element is mutated.
fn leaves(t: &Table, out: &mut Vec<(Vec<Seg>, Value)>, path: &mut Vec<Seg>) {
    for (k, v) in t {
        path.push(Seg::Key(k.clone()));
        match v {
            Value::Table(inner) => leaves(inner, out, path),
            Value::Array(items) if items.iter().all(|x| x.is_table()) && !items.is_empty() => {
                for (i, item) in items.iter().enumerate() {
                    path.push(Seg::Index(i));
                    leaves(item.as_table().unwrap(), out, path);
                    path.pop();
                }
            }
            Value::Array(items) if !items.is_empty() => {
                path.push(Seg::Index(0));
                out.push((path.clone(), items[0].clone()));
                path.pop();
            }
            _ => out.push((path.clone(), v.clone())),
        }
        path.pop();
    }
}

#[derive(Clone, Debug)]
enum Seg {
    Key(String),
    Index(usize),
}

fn set(t: &mut Table, path: &[Seg], v: Value) {
    let mut cur: &mut Value = match &path[0] {
        Seg::Key(k) => t.get_mut(k).unwrap(),
        Seg::Index(_) => unreachable!(),
    };
    for s in &path[1..] {
        cur = match s {
            Seg::Key(k) => cur.as_table_mut().unwrap().get_mut(k).unwrap(),
            Seg::Index(i) => &mut cur.as_array_mut().unwrap()[*i],
        };
    }
    *cur = v;
}

fn dotted(path: &[Seg]) -> String {
    let mut s = String::new();
    for p in path {
        match p {
            Seg::Key(k) if s.is_empty() => s.push_str(k),
            Seg::Key(k) => {
                s.push('.');
                s.push_str(k)
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

fn last_key(path: &[Seg]) -> &str {
    path.iter()
        .rev()
        .find_map(|s| match s {
            Seg::Key(k) => Some(k.as_str()),
            Seg::Index(_) => None,
        })
        .unwrap()
}

fn bad_values(v: &Value) -> Vec<Value> {
    let s = || Value::String("x".into());
    match v {
        Value::Float(_) => vec![
            Value::Float(0.0),
            Value::Float(-1.0),
            Value::Float(f64::NAN),
            Value::Float(1.0e30),
            s(),
        ],
        Value::Integer(_) => vec![
            Value::Integer(0),
            Value::Integer(-1),
            Value::Integer(1 << 40),
            s(),
        ],
        Value::Boolean(_) => vec![s()],
        Value::String(_) => vec![Value::String("no_such_value".into()), Value::Integer(1)],
        _ => vec![],
    }
}

/// Build one env from `cfg` and step it a few times with zero and large actions.
fn run_briefly(cfg: stairdog_rl::EnvCfg) -> Result<(), String> {
    let mut env = VecEnv::new(cfg, 1, 0, 1).map_err(|e| e.to_string())?;
    let d = env.obs_dim();
    let (mut obs, mut rew) = (vec![0.0; d], vec![0.0; 1]);
    let (mut term, mut trunc) = (vec![false; 1], vec![false; 1]);
    env.reset(&mut obs).map_err(|e| e.to_string())?;
    for k in 0..4 {
        let a = if k % 2 == 0 { 0.0 } else { 1.0e6 };
        env.step(&[a; 12], &mut obs, &mut rew, &mut term, &mut trunc)
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The configs to mutate: each shipped training config, whose resolved tables cover every key
/// the env reads (each terrain type's tables are exercised by the config that trains on it).
fn shipped() -> Vec<PathBuf> {
    [
        "stage1_pyramid.toml",
        "stage2_straight.toml",
        "stage2_lshaped.toml",
        "stage2_spiral.toml",
    ]
    .iter()
    .map(|f| configs_dir().join(f))
    .collect()
}

#[test]
fn every_bad_value_of_every_shipped_config_is_an_error_naming_its_key_or_runs() {
    // The panics are collected and listed below; their default messages would only be noise.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut panics = vec![];
    let mut unnamed = vec![];
    let (mut tried, mut refused) = (0, 0);
    for file in shipped() {
        let cfg = load_config(&file).unwrap();
        let mut resolved: Table = cfg.to_toml().parse().unwrap();
        // One terrain seed per level keeps each env build small; the key is mutated like the rest.
        set(
            &mut resolved,
            &[
                Seg::Key("task".into()),
                Seg::Key("variants_per_level".into()),
            ],
            Value::Integer(1),
        );
        let kinds: Vec<String> = cfg
            .task
            .terrains
            .iter()
            .map(|k| format!("{k:?}").to_lowercase())
            .collect();
        let mut all = vec![];
        leaves(&resolved, &mut all, &mut vec![]);
        for (path, value) in all {
            // Each stair type's table is mutated in the config that trains on it; the other
            // tables are the same in every shipped config, so the stage-1 file covers them.
            let own_terrain = matches!(&path[..], [Seg::Key(t), Seg::Key(kind), ..]
                if t == "terrain" && kinds.contains(kind));
            let other_terrain = matches!(&path[..], [Seg::Key(t), Seg::Key(kind), ..]
                if t == "terrain" && ["pyramid", "straight", "lshaped", "spiral"].contains(&kind.as_str()));
            let stage1 = file.ends_with("stage1_pyramid.toml");
            if !(own_terrain || (stage1 && !other_terrain)) {
                continue;
            }
            for bad in bad_values(&value) {
                tried += 1;
                let mut t = resolved.clone();
                set(&mut t, &path, bad.clone());
                let text = toml::to_string(&t).unwrap();
                let label = format!(
                    "{} {} = {bad}",
                    file.file_name().unwrap().to_string_lossy(),
                    dotted(&path)
                );
                if std::env::var_os("STAIRDOG_TRACE").is_some() {
                    eprintln!("{label}");
                }
                let outcome = catch_unwind(AssertUnwindSafe(|| {
                    match load_config_str(&text, Path::new(".")) {
                        Err(e) => Err(e.to_string()),
                        Ok(c) => run_briefly(c),
                    }
                }));
                match outcome {
                    Err(_) => panics.push(label),
                    Ok(Err(msg)) => {
                        refused += 1;
                        if !msg.contains(last_key(&path)) {
                            unnamed.push(format!("{label}: {msg}"));
                        }
                    }
                    Ok(Ok(())) => {}
                }
            }
        }
    }
    std::panic::set_hook(hook);
    assert!(
        tried > 500,
        "only {tried} mutations tried: the walk over the configs is broken"
    );
    assert!(
        refused > 100,
        "only {refused} of {tried} refused: is validation running?"
    );
    assert!(
        panics.is_empty(),
        "{} of {tried} bad values panic:\n{}",
        panics.len(),
        panics.join("\n")
    );
    assert!(
        unnamed.is_empty(),
        "{} errors do not name their key:\n{}",
        unnamed.len(),
        unnamed.join("\n")
    );
}
