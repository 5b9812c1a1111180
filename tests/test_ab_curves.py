"""tools/ab_curves.py: the A/B curve table weights by ended episodes and marks missing windows."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COLS = ["iteration", "env_steps", "episode/count", "episode/success", "episode/fall",
        "episode/fall_tilt", "episode/fall_wall", "curriculum/mean_level"]


def _tool():
    spec = importlib.util.spec_from_file_location("ab_curves", ROOT / "tools" / "ab_curves.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _write(path: Path, rows: list[list[str]]) -> Path:
    path.parent.mkdir(parents=True)
    path.write_text("\n".join([",".join(COLS)] + [",".join(r) for r in rows]) + "\n")
    return path


def test_windows_weight_by_episodes_skip_unlogged_causes_and_mark_missing_rows(tmp_path, capsys):
    # Arm a: iteration 0 ended 1 episode (a goal), iteration 1 ended 3 (all falls, tilt cause
    # logged); iteration 0 predates the tilt column (empty cell).
    a = _write(tmp_path / "a" / "metrics.csv", [
        ["0", "1000000", "1", "1.0", "0.0", "", "0.0", "1.0"],
        ["1", "2000000", "3", "0.0", "1.0", "1.0", "0.0", "2.0"],
        ["2", "3000000", "2", "0.5", "0.5", "0.0", "0.5", "3.0"],
    ])
    b = _write(tmp_path / "b" / "metrics.csv", [
        ["0", "1000000", "2", "0.5", "0.5", "0.5", "0.0", "1.0"],
    ])
    assert _tool().main([str(a), str(b), "--window", "2", "--upto", "3"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "| iterations | env steps, M | a: level / goal / fall / tilt / wall | b: level / goal / fall / tilt / wall |"
    # Goals 1 of 4 episodes, falls 3 of 4, tilt 3 of the 3 episodes whose cause was logged.
    assert lines[2] == "| 0-1 | 2.00 | 1.50 / 0.25 / 0.75 / 1.00 / 0.00 | 1.00 / 0.50 / 0.50 / 0.50 / 0.00 |"
    assert lines[3] == "| 2-2 | 3.00 | 3.00 / 0.50 / 0.50 / 0.00 / 0.50 | - |"


def test_distance_averages_each_arms_gap_to_the_first_over_shared_windows(tmp_path, capsys):
    # Windows of one iteration. a: levels 1, 2, 3; b: 1.5, 1.0 (no row at 2); c: 1, 2, 5.
    def rows(levels):
        return [[str(i), str((i + 1) * 1000), "2", "0.5", "0.5", "0.0", "0.0", str(lv)] for i, lv in enumerate(levels)]

    a = _write(tmp_path / "a" / "metrics.csv", rows([1.0, 2.0, 3.0]))
    b = _write(tmp_path / "b" / "metrics.csv", rows([1.5, 1.0]))
    c = _write(tmp_path / "c" / "metrics.csv", rows([1.0, 2.0, 5.0]))
    assert _tool().main([str(a), str(b), str(c), "--window", "1", "--upto", "3", "--distance"]) == 0
    lines = capsys.readouterr().out.splitlines()
    table = lines[lines.index("| arm | level | goal | fall | tilt | wall |"):]
    # b: (0.5 + 1.0) / 2 windows it shares with a; c: (0 + 0 + 2) / 3. Equal goal and fall rates.
    assert table[2] == "| b | 0.750 | 0.000 | 0.000 | 0.000 | 0.000 |"
    assert table[3] == "| c | 0.667 | 0.000 | 0.000 | 0.000 | 0.000 |"
