"""`eval` end to end with a tiny budget (CleanRL-style): the result files and table, the default
policy choice with its stage-1 fallback, the stage comparison, thread-count independence, and
clear errors for missing, corrupt and mismatched policies."""

from __future__ import annotations

import csv
import json
import math
import shutil

import pytest

from eval_support import recorded_run, run_eval, short_config

COLUMNS = ("terrain,level,riser_m,episodes,success_rate,success_ci_low,success_ci_high,mean_lin_vel_mps,"
           "climb_rate_mps,pos_error_m,heading_error_rad,mean_power_w,falls,timeouts,duty_factor,"
           "diagonal_support_share,lateral_support_share,calf_contact_share,upper_leg_contact_share,"
           "base_clearance_m").split(",")
GAIT_SHARES = ("duty_factor", "diagonal_support_share", "lateral_support_share", "calf_contact_share",
               "upper_leg_contact_share")


def read_csv(path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return reader.fieldnames, list(reader)


def test_results_files_and_table(tmp_path_factory):
    out = recorded_run(tmp_path_factory)
    header, rows = read_csv(out / "metrics.csv")
    assert header == COLUMNS
    assert [(r["terrain"], r["level"]) for r in rows] == [("straight", "1"), ("straight", "6"), ("spiral", "1"), ("spiral", "6")]
    risers = {r["level"]: float(r["riser_m"]) for r in rows}
    assert risers == {"1": pytest.approx(0.04), "6": pytest.approx(0.14)}
    for r in rows:
        n = int(r["episodes"])
        assert n == 3
        successes = round(float(r["success_rate"]) * n)
        assert successes + int(r["falls"]) + int(r["timeouts"]) == n  # evaluation stops at the goal
        assert float(r["success_ci_low"]) <= float(r["success_rate"]) <= float(r["success_ci_high"])
        assert float(r["mean_power_w"]) > 0 and float(r["pos_error_m"]) >= 0
        # Gait shares are fractions (NaN only where no step had exactly two feet down); the base
        # rides above the terrain under it.
        for c in GAIT_SHARES:
            x = float(r[c])
            assert (0.0 <= x <= 1.0) or (c.endswith("support_share") and math.isnan(x)), (c, r)
        assert 0.05 < float(r["base_clearance_m"]) < 0.6, r
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["protocol"]["episodes"] == 3 and doc["protocol"]["observation_noise"] is False
    assert len(doc["cells"]) == 4 and doc["interrupted"] is False
    assert doc["policies"][0]["name"] == "untrained"
    _, eps = read_csv(out / "episodes.csv")
    assert len(eps) == 12
    for e in eps:  # a fall names its conditions; nothing else has a fall cause
        causes = set(e["fall_cause"].split("+")) - {""}
        assert causes <= {"base", "head", "tilt", "wall"}, e
        assert bool(causes - {"wall"}) == (e["end_reason"] == "fall"), e
    stdout = (out.parent / "stdout.txt").read_text()
    assert "| terrain | level |" in stdout and "| spiral | 6 |" in stdout
    lines = stdout.splitlines()
    start = next(i for i, line in enumerate(lines) if "| duty factor |" in line)
    gait = [line for line in lines[start:start + 6] if line.startswith("|")]
    assert len(gait) == 6  # header, rule, one row per cell
    assert {line.count("|") for line in gait} == {10}, gait  # nine columns on every line


def test_results_do_not_depend_on_the_thread_count(exe, policy, tmp_path):
    cfg = short_config(tmp_path, 1.0)
    common = ["--policy", str(policy), "--config", str(cfg), "--episode-s", "0", "--terrain", "lshaped", "--levels", "4", "--episodes", "4", "--envs", "2", "--record", "1"]
    for t in ("1", "2"):
        proc = run_eval(exe, *common, "--threads", t, "--out", str(tmp_path / t))
        assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "1" / "metrics.csv").read_text() == (tmp_path / "2" / "metrics.csv").read_text()
    assert (tmp_path / "1" / "episodes.csv").read_text() == (tmp_path / "2" / "episodes.csv").read_text()
    mcap = "mcap/lshaped_L4.mcap"
    assert (tmp_path / "1" / mcap).read_bytes() == (tmp_path / "2" / mcap).read_bytes()


def test_default_choice_falls_back_to_stage1_and_says_so(exe, policy, tmp_path):
    folder = tmp_path / "policies"
    folder.mkdir()
    for name in ("stage1_pyramid", "stage2_straight"):
        shutil.copy(policy, folder / f"{name}.onnx")
        shutil.copy(policy.with_suffix(".json"), folder / f"{name}.json")
    cfg = short_config(tmp_path, 0.5)
    proc = run_eval(exe, "--policies", str(folder), "--config", str(cfg), "--episode-s", "0", "--terrain", "straight,spiral", "--levels", "2", "--episodes", "2", "--record", "0", "--out", str(tmp_path / "out"))
    assert proc.returncode == 0, proc.stderr
    assert "note: no" in proc.stdout and "stage2_spiral.onnx" in proc.stdout
    doc = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert [c["policy"] for c in doc["cells"]] == ["stage2_straight", "stage1_pyramid"]

    proc = run_eval(exe, "--compare-stages", "--policies", str(folder), "--config", str(cfg), "--episode-s", "0", "--terrain", "straight,spiral", "--episodes", "2", "--record", "0", "--out", str(tmp_path / "stages"))
    assert proc.returncode == 0, proc.stderr
    header, rows = read_csv(tmp_path / "stages" / "stages.csv")
    assert header[:2] == ["policy", "stage"] and header[2:] == COLUMNS
    assert [(r["policy"], r["stage"], r["terrain"], r["level"]) for r in rows] == [
        ("stage1_pyramid", "1", "straight", "3"), ("stage2_straight", "2", "straight", "3"), ("stage1_pyramid", "1", "spiral", "3")]
    assert "stage-1 success" in proc.stdout and "stage2_spiral.onnx" in proc.stdout


def test_no_policy_is_an_error_telling_how_to_make_one(exe, tmp_path):
    proc = run_eval(exe, "--policies", str(tmp_path), "--out", str(tmp_path / "out"))
    assert proc.returncode == 2
    assert "stage2_straight.onnx" in proc.stderr and "python -m stairdog.export" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_corrupt_and_mismatched_policies_are_clear_errors(exe, policy, tmp_path):
    corrupt = tmp_path / "corrupt.onnx"
    corrupt.write_bytes(b"not an onnx file at all")
    shutil.copy(policy.with_suffix(".json"), tmp_path / "corrupt.json")
    proc = run_eval(exe, "--policy", str(corrupt), "--out", str(tmp_path / "o1"))
    assert proc.returncode == 2 and "corrupt.onnx" in proc.stderr and "ONNX" in proc.stderr

    other = tmp_path / "other.onnx"
    shutil.copy(policy, other)
    card = json.loads(policy.with_suffix(".json").read_text())
    card["obs_layout"][-1]["name"] = "scandots"
    card["action_scale"] = 0.5
    (tmp_path / "other.json").write_text(json.dumps(card))
    proc = run_eval(exe, "--policy", str(other), "--out", str(tmp_path / "o2"))
    assert proc.returncode == 2
    assert "does not match" in proc.stderr and "scandots" in proc.stderr and "action scale" in proc.stderr


def test_bad_levels_are_usage_errors(exe, policy, tmp_path):
    proc = run_eval(exe, "--policy", str(policy), "--levels", "0-2", "--out", str(tmp_path / "o"))
    assert proc.returncode == 2 and "level 0" in proc.stderr
