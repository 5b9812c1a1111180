//! Result files: `metrics.csv`, `metrics.json`, `episodes.csv` (and `stages.*` for the stage
//! comparison), and the Markdown tables printed at the end of a run.

use super::cell::CellResult;
use super::error::EvalError;
use crate::gait::GaitSummary;
use serde_json::{Value, json};
use std::path::Path;

/// `a` then `b` as one array of `N` (= A + B, checked at compile time).
const fn concat<const A: usize, const B: usize, const N: usize>(
    a: [&'static str; A],
    b: [&'static str; B],
) -> [&'static str; N] {
    assert!(A + B == N, "concat: N must be A + B");
    let mut out = [""; N];
    let mut i = 0;
    while i < A {
        out[i] = a[i];
        i += 1;
    }
    while i < N {
        out[i] = b[i - A];
        i += 1;
    }
    out
}

/// Columns of `metrics.csv`, in order: the paper's metrics, falls and time-outs, then the gait
/// figures (`GaitSummary::COLUMNS`).
pub const METRIC_COLUMNS: [&str; 20] = concat(
    [
        "terrain",
        "level",
        "riser_m",
        "episodes",
        "success_rate",
        "success_ci_low",
        "success_ci_high",
        "mean_lin_vel_mps",
        "climb_rate_mps",
        "pos_error_m",
        "heading_error_rad",
        "mean_power_w",
        "falls",
        "timeouts",
    ],
    GaitSummary::COLUMNS,
);

/// Columns of `episodes.csv`, in order, the gait figures last.
pub const EPISODE_COLUMNS: [&str; 19] = concat(
    [
        "policy",
        "terrain",
        "level",
        "episode",
        "end_reason",
        "success",
        "duration_s",
        "mean_speed_mps",
        "climb_rate_mps",
        "pos_error_m",
        "heading_error_rad",
        "mean_power_w",
        "fall_cause",
    ],
    GaitSummary::COLUMNS,
);

/// A float for CSV: `nan` where undefined (e.g. velocity with no successful episode).
fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        "nan".into()
    }
}

/// A float for JSON: `null` where undefined.
fn jnum(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

fn metric_cells(r: &CellResult) -> Vec<String> {
    let m = &r.metrics;
    vec![
        r.terrain.name().to_string(),
        r.level.to_string(),
        num(r.riser_m as f64),
        m.episodes.to_string(),
        num(m.success_rate),
        num(m.success_ci_low),
        num(m.success_ci_high),
        num(m.mean_lin_vel_mps),
        num(m.climb_rate_mps),
        num(m.pos_error_m),
        num(m.heading_error_rad),
        num(m.mean_power_w),
        m.falls.to_string(),
        m.timeouts.to_string(),
    ]
    .into_iter()
    .chain(m.gait.values().map(num))
    .collect()
}

/// `metrics.csv`: one row per (stair type, level).
pub fn metrics_csv(results: &[CellResult]) -> String {
    let mut s = METRIC_COLUMNS.join(",") + "\n";
    for r in results {
        s += &(metric_cells(r).join(",") + "\n");
    }
    s
}

/// `stages.csv`: `policy,stage,` then the `metrics.csv` columns.
pub fn stages_csv(results: &[(u8, CellResult)]) -> String {
    let mut s = format!("policy,stage,{}\n", METRIC_COLUMNS.join(","));
    for (stage, r) in results {
        s += &format!("{},{stage},{}\n", r.policy, metric_cells(r).join(","));
    }
    s
}

/// `episodes.csv`: one row per episode.
pub fn episodes_csv(results: &[CellResult]) -> String {
    let mut s = EPISODE_COLUMNS.join(",") + "\n";
    for r in results {
        for (i, e) in r.episodes.iter().enumerate() {
            let reason = serde_json::to_value(e.reason)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default();
            let cells = [
                r.policy.clone(),
                r.terrain.name().to_string(),
                r.level.to_string(),
                i.to_string(),
                reason,
                (e.success as u8).to_string(),
                num(e.duration_s as f64),
                num(e.mean_speed_mps as f64),
                num(e.climb_rate_mps as f64),
                num(e.pos_error_m as f64),
                num(e.heading_error_rad as f64),
                num(e.mean_power_w as f64),
                e.fall.label(),
            ]
            .into_iter()
            .chain(e.gait.summary().values().map(num));
            s += &(cells.collect::<Vec<_>>().join(",") + "\n");
        }
    }
    s
}

/// One result as a JSON object (metrics, provenance and timing).
pub fn cell_json(r: &CellResult) -> Value {
    let m = &r.metrics;
    let mut v = json!({
        "terrain": r.terrain.name(),
        "level": r.level,
        "riser_m": r.riser_m,
        "policy": r.policy,
        "episodes": m.episodes,
        "success_rate": jnum(m.success_rate),
        "success_ci_low": jnum(m.success_ci_low),
        "success_ci_high": jnum(m.success_ci_high),
        "mean_lin_vel_mps": jnum(m.mean_lin_vel_mps),
        "climb_rate_mps": jnum(m.climb_rate_mps),
        "pos_error_m": jnum(m.pos_error_m),
        "heading_error_rad": jnum(m.heading_error_rad),
        "mean_power_w": jnum(m.mean_power_w),
        "falls": m.falls,
        "timeouts": m.timeouts,
        "non_finite_resets": r.non_finite_resets,
        "env_steps": r.env_steps,
        "wall_s": r.wall_s,
        "inference_s": r.inference_s,
        "physics_s": r.physics_s,
        "recording": r.recording.as_ref().map(|p| p.display().to_string()),
    });
    if let Value::Object(o) = &mut v {
        for (k, x) in GaitSummary::COLUMNS.iter().zip(m.gait.values()) {
            o.insert(k.to_string(), jnum(x));
        }
    }
    v
}

fn pct(x: f64) -> String {
    format!("{:.1}", 100.0 * x)
}

fn fixed(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "-".into()
    }
}

/// A Markdown table: a header line of `columns`' names, a rule of their alignments (`---` left,
/// `---:` right), then one line per row, each with as many cells as there are columns.
fn markdown_table(columns: &[(&str, &str)], rows: impl IntoIterator<Item = Vec<String>>) -> String {
    let line = |cells: Vec<&str>| format!("| {} |\n", cells.join(" | "));
    let mut s = line(columns.iter().map(|c| c.0).collect());
    s += &line(columns.iter().map(|c| c.1).collect());
    for row in rows {
        assert_eq!(
            row.len(),
            columns.len(),
            "a table row needs one cell per column"
        );
        s += &line(row.iter().map(String::as_str).collect());
    }
    s
}

fn success_cell(m: &crate::metrics::LevelMetrics) -> String {
    format!(
        "{} [{}, {}]",
        pct(m.success_rate),
        pct(m.success_ci_low),
        pct(m.success_ci_high)
    )
}

/// The metrics as a Markdown table.
pub fn metrics_markdown(results: &[CellResult]) -> String {
    const COLUMNS: [(&str, &str); 12] = [
        ("terrain", "---"),
        ("level", "---:"),
        ("riser (m)", "---:"),
        ("policy", "---"),
        ("success % [95% CI]", "---:"),
        ("lin. vel (m/s)", "---:"),
        ("climb (m/s)", "---:"),
        ("pos. err (m)", "---:"),
        ("heading err (rad)", "---:"),
        ("power (W)", "---:"),
        ("falls", "---:"),
        ("time-outs", "---:"),
    ];
    markdown_table(
        &COLUMNS,
        results.iter().map(|r| {
            let m = &r.metrics;
            vec![
                r.terrain.name().to_string(),
                r.level.to_string(),
                format!("{:.3}", r.riser_m),
                r.policy.clone(),
                success_cell(m),
                fixed(m.mean_lin_vel_mps, 3),
                fixed(m.climb_rate_mps, 3),
                fixed(m.pos_error_m, 3),
                fixed(m.heading_error_rad, 3),
                fixed(m.mean_power_w, 1),
                m.falls.to_string(),
                m.timeouts.to_string(),
            ]
        }),
    )
}

/// The gait statistics as a Markdown table (`crate::gait`), one row per (stair type, level).
pub fn gait_markdown(results: &[CellResult]) -> String {
    const COLUMNS: [(&str, &str); 9] = [
        ("terrain", "---"),
        ("level", "---:"),
        ("policy", "---"),
        ("duty factor", "---:"),
        ("two-foot support on diagonals %", "---:"),
        ("on lateral pairs %", "---:"),
        ("steps with a calf on the terrain %", "---:"),
        ("steps with a hip or thigh on it %", "---:"),
        ("base clearance (m)", "---:"),
    ];
    let share = |x: f64| if x.is_finite() { pct(x) } else { "-".into() };
    markdown_table(
        &COLUMNS,
        results.iter().map(|r| {
            let g = &r.metrics.gait;
            vec![
                r.terrain.name().to_string(),
                r.level.to_string(),
                r.policy.clone(),
                fixed(g.duty_factor, 2),
                share(g.diagonal_support_share),
                share(g.lateral_support_share),
                share(g.calf_contact_share),
                share(g.upper_leg_contact_share),
                fixed(g.base_clearance_m, 3),
            ]
        }),
    )
}

/// The stage comparison as a Markdown table: one row per stair type, success of the stage-1
/// policy next to that of the type's stage-2 policy.
pub fn stages_markdown(results: &[(u8, CellResult)]) -> String {
    const COLUMNS: [(&str, &str); 6] = [
        ("terrain", "---"),
        ("level", "---:"),
        ("stage-1 policy", "---"),
        ("stage-1 success % [95% CI]", "---:"),
        ("stage-2 policy", "---"),
        ("stage-2 success % [95% CI]", "---:"),
    ];
    let mut kinds: Vec<(stairdog_terrain::TerrainKind, usize)> = Vec::new();
    for (_, r) in results {
        if !kinds.contains(&(r.terrain, r.level)) {
            kinds.push((r.terrain, r.level));
        }
    }
    markdown_table(
        &COLUMNS,
        kinds.into_iter().map(|(kind, level)| {
            let find = |stage: u8| {
                results
                    .iter()
                    .find(|(st, r)| *st == stage && r.terrain == kind && r.level == level)
                    .map(|(_, r)| r)
            };
            let mut row = vec![kind.name().to_string(), level.to_string()];
            for stage in [1, 2] {
                match find(stage) {
                    Some(r) => row.extend([r.policy.clone(), success_cell(&r.metrics)]),
                    None => row.extend(["-".to_string(), "-".to_string()]),
                }
            }
            row
        }),
    )
}

/// Write `text` to `path` atomically (a temporary file renamed over it).
pub fn write_atomic(path: &Path, text: &str) -> Result<(), EvalError> {
    let err = |e: std::io::Error| EvalError::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(err)?;
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    std::fs::write(&tmp, text).map_err(err)?;
    std::fs::rename(&tmp, path).map_err(err)
}
