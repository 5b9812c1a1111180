"""`python -m stairdog.analysis` draws Figs. 2-7 and 9 from small synthetic results files, and
`python -m stairdog.analysis.replay` plots a recorded episode."""

from __future__ import annotations

import csv
import math

import pytest

from eval_support import recorded_run
from stairdog.analysis import __main__ as analysis
from stairdog.analysis import replay
from stairdog.analysis.figures import LEVEL_FIGURES
from stairdog.analysis.results import METRIC_COLUMNS, ResultsError, read_metrics

PNG = b"\x89PNG\r\n\x1a\n"


def synthetic_rows(stage_columns: bool = False):
    rows = []
    for k, terrain in enumerate(["straight", "lshaped", "spiral"]):
        for level in range(1, 7):
            success = max(0.0, 1.0 - 0.1 * level - 0.1 * k)
            row = {
                "terrain": terrain, "level": level, "riser_m": 0.02 + 0.02 * level, "episodes": 300,
                "success_rate": success, "success_ci_low": max(0.0, success - 0.05), "success_ci_high": min(1.0, success + 0.05),
                "mean_lin_vel_mps": 0.6 - 0.05 * level if success > 0 else math.nan,
                "climb_rate_mps": 0.05 + 0.01 * level, "pos_error_m": 0.1 * level, "heading_error_rad": 0.05 * level,
                "mean_power_w": 80 + 5 * level, "falls": 10 * level, "timeouts": 5,
            }
            rows.append(row)
    return rows


def write_csv(path, rows, columns):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        for r in rows:
            w.writerow({c: ("nan" if isinstance(r[c], float) and math.isnan(r[c]) else r[c]) for c in columns})


def test_level_figures_and_stage_bars_from_synthetic_results(tmp_path, capsys):
    results = tmp_path / "results"
    results.mkdir()
    rows = synthetic_rows()
    rows[-1]["mean_lin_vel_mps"] = math.nan  # no success at spiral level 6: a gap, not a crash
    write_csv(results / "metrics.csv", rows, METRIC_COLUMNS)
    stage_rows = []
    for terrain, s1, s2 in [("straight", 0.6, 0.9), ("lshaped", 0.1, 0.8), ("spiral", 0.2, 0.7)]:
        for stage, s, policy in [(1, s1, "stage1_pyramid"), (2, s2, f"stage2_{terrain}")]:
            r = {**synthetic_rows()[2], "terrain": terrain, "level": 3, "success_rate": s,
                 "success_ci_low": s - 0.05, "success_ci_high": s + 0.05, "policy": policy, "stage": stage}
            stage_rows.append(r)
    write_csv(results / "stages.csv", stage_rows, ["policy", "stage", *METRIC_COLUMNS])
    assert analysis.main([str(results), "--out", str(tmp_path / "fig")]) == 0
    names = sorted(p.name for p in (tmp_path / "fig").iterdir())
    expected = sorted([f"fig{f.number}_{f.column}.png" for f in LEVEL_FIGURES] + ["fig9_stage_comparison.png"])
    assert names == expected
    for name in names:
        data = (tmp_path / "fig" / name).read_bytes()
        assert data.startswith(PNG) and len(data) > 10_000
    assert "fig2_success_rate.png" in capsys.readouterr().out


def test_missing_or_malformed_results_are_errors(tmp_path):
    assert analysis.main([str(tmp_path), "--out", str(tmp_path / "fig")]) == 2
    (tmp_path / "metrics.csv").write_text("terrain,level\nstraight,1\n")
    with pytest.raises(ResultsError, match="lacks columns"):
        read_metrics(tmp_path)
    assert analysis.main([str(tmp_path), "--out", str(tmp_path / "fig")]) == 2


def test_replay_plots_a_recorded_episode(tmp_path_factory, tmp_path):
    mcap = recorded_run(tmp_path_factory) / "mcap" / "spiral_L6.mcap"
    out = tmp_path / "traj.png"
    assert replay.main([str(mcap), "--out", str(out), "--episode", "1"]) == 0
    data = out.read_bytes()
    assert data.startswith(PNG) and len(data) > 20_000
    assert replay.main([str(mcap), "--out", str(out), "--episode", "2"]) == 2
    broken = tmp_path / "broken.mcap"
    broken.write_bytes(mcap.read_bytes()[: len(mcap.read_bytes()) // 2])
    assert replay.main([str(broken), "--out", str(out)]) == 2
