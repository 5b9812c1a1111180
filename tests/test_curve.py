"""`python -m stairdog.analysis.curve` plots a run's training curve and names what is wrong with
a metrics file it cannot plot."""

from __future__ import annotations

import csv

import pytest

from stairdog.analysis import curve

PNG = b"\x89PNG\r\n\x1a\n"
COLUMNS = ["iteration", "env_steps", "curriculum/mean_level", "episode/success", "episode/fall", "episode/return"]


def write_metrics(path, rows, columns=COLUMNS):
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        w.writerows(rows)
    return path


def test_curve_of_a_run_is_a_png(tmp_path):
    rows = [[i, 49152 * i, 1.5 + 0.01 * i, 0.1 * (i % 10) / 10, "", -1.0 + 0.01 * i] for i in range(1, 40)]
    out = curve.plot_curve(write_metrics(tmp_path / "metrics.csv", rows), tmp_path / "img" / "c.png", title="t")
    assert out.read_bytes()[:8] == PNG
    data = curve.read_curve(tmp_path / "metrics.csv")
    assert data["env_steps"][-1] == 49152 * 39
    assert data["episode/fall"][0] != data["episode/fall"][0]  # empty cell read as NaN


def test_missing_columns_are_named(tmp_path):
    path = write_metrics(tmp_path / "m.csv", [[1, 10]], columns=["iteration", "env_steps"])
    with pytest.raises(curve.CurveError, match="curriculum/mean_level"):
        curve.read_curve(path)


def test_missing_file_and_empty_file_are_errors(tmp_path):
    with pytest.raises(curve.CurveError, match="no such metrics file"):
        curve.read_curve(tmp_path / "nope.csv")
    with pytest.raises(curve.CurveError, match="no rows"):
        curve.read_curve(write_metrics(tmp_path / "e.csv", []))


def test_cli_reports_a_bad_file_as_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        curve.main([str(tmp_path / "nope.csv"), "--out", str(tmp_path / "c.png")])
    assert e.value.code == 2
    assert "no such metrics file" in capsys.readouterr().err


def test_smoothing_is_a_trailing_mean_that_skips_empty_cells():
    nan = float("nan")
    assert curve.smooth([1.0, 3.0, nan, 5.0], 2) == [1.0, 2.0, 3.0, 5.0]
    assert curve.smooth([1.0, 2.0], 1) == [1.0, 2.0]
    first = curve.smooth([nan, 4.0], 3)[0]
    assert first != first  # nothing seen yet: NaN
    with pytest.raises(curve.CurveError, match=">= 1"):
        curve.smooth([1.0], 0)


def test_runs_are_overlaid_and_labels_must_match_files(tmp_path):
    rows = [[i, 6144 * i, 0.01 * i, 0.1, 0.0, 1.0] for i in range(1, 20)]
    a = write_metrics((tmp_path / "a").mkdir() or tmp_path / "a" / "metrics.csv", rows)
    b = write_metrics((tmp_path / "b").mkdir() or tmp_path / "b" / "metrics.csv", rows[:10])
    out = curve.plot_curve([a, b], tmp_path / "ab.png", labels=["paper terms", "+approach"], window=5)
    assert out.read_bytes()[:8] == PNG
    with pytest.raises(curve.CurveError, match="1 labels for 2 metrics files"):
        curve.plot_curve([a, b], tmp_path / "x.png", labels=["only one"])
    assert curve.main([str(a), str(b), "--smooth", "3", "--out", str(tmp_path / "cli.png")]) == 0
    assert (tmp_path / "cli.png").read_bytes()[:8] == PNG
