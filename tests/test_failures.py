"""`stairdog.analysis.failures`: each recorded episode gets the failure mode its path and its end
say, and a file that is not a recording is an error that names it."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from stairdog.analysis import failures
from stairdog.analysis.mcap_read import Episode

# An L seen from above: 2 m along +x, then 3 m along -y (a right turn).
L_LINE = np.array([[-1.5, 0.0, 0.0], [0.5, 0.0, 0.2], [0.5, -3.0, 0.6]])


def _off(x, y):
    """Horizontal distance from L_LINE (what eval records as `centerline_distance_m`)."""
    p, q = L_LINE[:-1, :2], L_LINE[1:, :2]
    d = q - p
    t = np.clip(((np.array([x, y]) - p) * d).sum(axis=1) / (d * d).sum(axis=1), 0.0, 1.0)
    return float(np.linalg.norm(p + t[:, None] * d - np.array([x, y]), axis=1).min())


def episode(path_xy, end_reason, speeds, goal_distance, success=False, terrain="lshaped", level=2):
    """A recording of one episode as eval writes it: a step record per control step (50 Hz) along
    `path_xy`, then the end record (done, end reason, final goal distance, no speed)."""
    ep = Episode(index=0, terrain=terrain, level=level, centerline=L_LINE)
    ep.base_xyz = [(x, y, 0.3) for x, y in path_xy]
    n = len(path_xy)
    ep.steps = [
        {
            "episode": 7,
            "t_s": 0.02 * (i + 1),
            "speed_mps": speeds[i],
            "goal_distance_m": goal_distance,
            "centerline_distance_m": _off(x, y),
            "done": False,
            "success": False,
            "end_reason": None,
        }
        for i, (x, y) in enumerate(path_xy)
    ]
    ep.steps.append(
        {
            "episode": 7,
            "t_s": 0.02 * n,
            "speed_mps": 0.0,
            "goal_distance_m": goal_distance,
            "centerline_distance_m": 0.0,
            "done": True,
            "success": success,
            "end_reason": end_reason,
        }
    )
    return ep


def line(a, b, n=100):
    return list(zip(np.linspace(a[0], b[0], n), np.linspace(a[1], b[1], n)))


def test_distances_and_speeds_come_from_the_step_records_not_the_end_record():
    ep = episode([(-0.5, 0.4), (0.5, -1.5), (1.7, -2.0)], "fall", [0.5] * 3, 1.0)
    v = failures.classify(ep)
    # The largest recorded centerline distance (1.2 m, from the vertical leg's segment, not its
    # vertices), and the end record's zero speed does not pull the last second's mean down.
    assert v.max_off_path_m == pytest.approx(1.2, abs=1e-6)
    assert v.last_second_speed_mps == pytest.approx(0.5)
    assert v.duration_s == pytest.approx(0.06) and v.end_goal_distance_m == 1.0
    # The recorded distance, not one re-projected from the base positions: moved onto the line,
    # the positions alone would say 0.
    ep.base_xyz = [(-1.0, 0.0, 0.3)] * len(ep.base_xyz)
    assert failures.classify(ep).max_off_path_m == pytest.approx(1.2, abs=1e-6)
    # An episode that ends on a non-finite physics state is none of the fall or time-out modes.
    assert failures.classify(episode([(0.0, 0.0)], "non_finite", [0.0], 3.0)).mode == "other"


def test_each_mode_from_path_and_end():
    rules = failures.Rules()
    on_stairs = line((-1.0, 0.1), (0.5, -2.0))  # along the L, never more than 0.5 m off
    across = line((-1.2, 0.0), (-1.2, -2.5)) + line((-1.2, -2.5), (-0.5, -2.8))  # 1.7 m off
    still = [0.5] * 100 + [0.0] * 100
    cases = [
        (episode(on_stairs, "success", [0.5] * 100, 0.2, success=True), "success"),
        (episode(across, "fall", [2.0] * 200, 1.8), "short-cut fall"),
        (episode(on_stairs, "fall", [1.0] * 100, 1.5), "fall on the stairs"),
        (episode(across, "time_out", still, 0.5), "short-cut time-out"),
        (episode(on_stairs + on_stairs[-1:] * 100, "time_out", still, 0.5), "near-miss time-out"),
        # Still, but 2 m short of the goal; or near, but walking about: plain time-outs.
        (episode(on_stairs + on_stairs[-1:] * 100, "time_out", still, 2.0), "time-out"),
        (episode(on_stairs + on_stairs[-1:] * 100, "time_out", [0.5] * 200, 0.5), "time-out"),
    ]
    for ep, want in cases:
        v = failures.classify(ep, rules)
        assert v.mode == want, (want, v)
        assert v.episode == 7 and v.terrain == "lshaped" and v.level == 2
    # The thresholds are the caller's: with 2.5 m allowed off the path, the detour is a plain fall.
    assert failures.classify(cases[1][0], failures.Rules(off_path_m=2.5)).mode == "fall on the stairs"


def test_table_counts_each_mode_per_cell():
    on_stairs = line((-1.0, 0.1), (0.5, -2.0))
    vs = [failures.classify(episode(on_stairs, "fall", [1.0] * 100, 1.5, level=lv)) for lv in (1, 1, 3)]
    text = failures.table(vs)
    rows = [r for r in text.splitlines() if r.startswith("| lshaped")]
    assert rows == [
        "| lshaped | 1 | 2 | 0 | 0 | 2 | 0 | 0 | 0 | 0 |",
        "| lshaped | 3 | 1 | 0 | 0 | 1 | 0 | 0 | 0 | 0 |",
    ]


def test_an_episode_without_steps_is_an_error():
    with pytest.raises(ValueError, match="no /eval/step"):
        failures.classify(Episode(index=3, centerline=L_LINE))


def test_cli_rejects_a_file_that_is_not_a_recording(tmp_path, capsys):
    bad = tmp_path / "notes.mcap"
    bad.write_bytes(b"not an mcap file")
    assert failures.main([str(bad), "--csv", str(tmp_path / "out.csv")]) == 2
    assert "notes.mcap" in capsys.readouterr().err
    assert not (tmp_path / "out.csv").exists()
    with pytest.raises(SystemExit):
        failures.main([str(bad), "--off-path-m", "0"])


def test_cli_writes_a_row_per_episode(tmp_path, monkeypatch, capsys):
    on_stairs = line((-1.0, 0.1), (0.5, -2.0))
    eps = [episode(on_stairs, "fall", [1.0] * 100, 1.5), episode(on_stairs, "success", [0.5] * 100, 0.2, success=True)]
    monkeypatch.setattr(failures, "check_crcs", lambda path: 1)
    monkeypatch.setattr(failures, "read_episodes", lambda path: eps)
    out = tmp_path / "sub" / "modes.csv"
    assert failures.main(["fake.mcap", "--csv", str(out)]) == 0
    assert "| lshaped | 2 | 2 | 1 | 0 | 1 |" in capsys.readouterr().out
    rows = list(csv.DictReader(open(out)))
    assert [r["mode"] for r in rows] == ["fall on the stairs", "success"]
    assert float(rows[0]["max_off_path_m"]) < 1.0
