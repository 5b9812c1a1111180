"""tools/ab_curves.py: the A/B curve table weights by ended episodes and marks missing windows."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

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
    assert lines[0] == "| iterations | env steps, M | a: level / goal / fall / tilt / wall / fall0-4 | b: level / goal / fall / tilt / wall / fall0-4 |"
    # Goals 1 of 4 episodes, falls 3 of 4, tilt 3 of the 3 episodes whose cause was logged; no
    # per-level columns, so no level 0-4 fall fraction.
    assert lines[2] == "| 0-1 | 2.00 | 1.50 / 0.25 / 0.75 / 1.00 / 0.00 / nan | 1.00 / 0.50 / 0.50 / 0.50 / 0.00 / nan |"
    assert lines[3] == "| 2-2 | 3.00 | 3.00 / 0.50 / 0.50 / 0.00 / 0.50 / nan | - |"


def test_distance_averages_each_arms_gap_to_the_first_over_shared_windows(tmp_path, capsys):
    # Windows of one iteration. a: levels 1, 2, 3; b: 1.5, 1.0 (no row at 2); c: 1, 2, 5.
    def rows(levels):
        return [[str(i), str((i + 1) * 1000), "2", "0.5", "0.5", "0.0", "0.0", str(lv)] for i, lv in enumerate(levels)]

    a = _write(tmp_path / "a" / "metrics.csv", rows([1.0, 2.0, 3.0]))
    b = _write(tmp_path / "b" / "metrics.csv", rows([1.5, 1.0]))
    c = _write(tmp_path / "c" / "metrics.csv", rows([1.0, 2.0, 5.0]))
    assert _tool().main([str(a), str(b), str(c), "--window", "1", "--upto", "3", "--distance"]) == 0
    lines = capsys.readouterr().out.splitlines()
    table = lines[lines.index("| arm | level | goal | fall | tilt | wall | fall0-4 |"):]
    # b: (0.5 + 1.0) / 2 windows it shares with a; c: (0 + 0 + 2) / 3. Equal goal and fall rates.
    assert table[2] == "| b | 0.750 | 0.000 | 0.000 | 0.000 | 0.000 | nan |"
    assert table[3] == "| c | 0.667 | 0.000 | 0.000 | 0.000 | 0.000 | nan |"


def test_low_level_falls_count_only_episodes_ended_on_levels_zero_to_four(tmp_path, capsys):
    # Two iterations. Level 0: 10 then 30 episodes, falls 0.1 then 0.0 (1 fall); level 4: 10
    # episodes, falls 0.3 (3); level 5: 20 episodes, all falls (not counted); levels 1-3 and
    # 6-9 end no episodes (their rates NaN). Falls on levels 0-4: 4 of 50.
    levels = [f"curriculum/{w}_level_{k}" for w in ("ended", "fall") for k in range(10)]
    cols = COLS + levels

    def row(it, ended, falls):
        e = [str(ended.get(k, 0)) for k in range(10)]
        f = [str(falls[k]) if k in falls else "nan" for k in range(10)]
        return [str(it), str((it + 1) * 1000), "40", "0.5", "0.5", "0.0", "0.0", "3.0"] + e + f

    path = tmp_path / "a" / "metrics.csv"
    path.parent.mkdir(parents=True)
    rows = [row(0, {0: 10, 5: 20}, {0: 0.1, 5: 1.0}), row(1, {0: 30, 4: 10}, {0: 0.0, 4: 0.3})]
    path.write_text("\n".join([",".join(cols)] + [",".join(r) for r in rows]) + "\n")
    assert _tool().main([str(path), "--window", "2"]) == 0
    line = capsys.readouterr().out.splitlines()[2]
    assert line.endswith(" / 0.08 |"), line


def test_env_step_windows_compare_arms_of_unequal_batch_from_the_branch(tmp_path, capsys):
    # Both arms share iterations 0-1 (2000 env steps), then a makes 1000 env steps an iteration,
    # b 4000. Two windows from the branch at iteration 1: (2000, 6000] and (6000, 10000] env steps
    # (b's last row, 10000, is the shortest end). a's iterations 2-5 fall in the first, 6-9 in the
    # second; b's 2 in the first, 3 in the second. Rows up to the branch are dropped.
    def rows(steps, levels):
        return [[str(i), str(s), "2", "0.5", "0.5", "0.0", "0.0", str(lv)] for i, (s, lv) in enumerate(zip(steps, levels))]

    a = _write(tmp_path / "a" / "metrics.csv", rows([1000 * (i + 1) for i in range(11)], [9.0, 9.0] + [1.0] * 4 + [3.0] * 5))
    b = _write(tmp_path / "b" / "metrics.csv", rows([1000, 2000, 6000, 10000], [9.0, 9.0, 2.0, 4.0]))
    assert _tool().main([str(a), str(b), "--since", "1", "--steps-windows", "2"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("| env steps, M | last iteration per arm | a: level")
    assert lines[2].startswith("| 0.00-0.01 | 5 / 2 | 1.00 / ") and "| 2.00 / " in lines[2]
    assert lines[3].startswith("| 0.01-0.01 | 9 / 3 | 3.00 / ") and "| 4.00 / " in lines[3]


def test_env_step_windows_need_a_row_at_the_branch(tmp_path, capsys):
    a = _write(tmp_path / "a" / "metrics.csv", [["0", "1000", "1", "1.0", "0.0", "0.0", "0.0", "1.0"]])
    with pytest.raises(SystemExit) as e:
        _tool().main([str(a), "--since", "7", "--steps-windows", "2"])
    assert e.value.code == 2
    assert "no row at iteration 7" in capsys.readouterr().err
