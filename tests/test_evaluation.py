"""`stairdog.evaluate`: the eval protocol from Python gives the `eval` binary's numbers for the
same arguments (from an ONNX file, a checkpoint or an in-memory torch module), and `eval --set` / `--config TASK` reach the
env; bad arguments are clear errors."""

from __future__ import annotations

import csv

import pytest

from eval_support import run_eval, short_config
from stairdog.config import ConfigError
from stairdog.evaluation import evaluate, parse_levels

ARGS = {"terrain": "straight", "levels": "1,5", "episodes": 3, "seed": 4}


def binary_cells(exe, policy, cfg, out, *extra):
    proc = run_eval(exe, "--policy", str(policy), "--config", str(cfg), "--episode-s", "0", "--terrain", ARGS["terrain"],
                    "--levels", ARGS["levels"], "--episodes", str(ARGS["episodes"]), "--seed", str(ARGS["seed"]),
                    "--record", "0", "--out", str(out), *extra)
    assert proc.returncode == 0, proc.stderr
    with open(out / "metrics.csv", newline="") as f:
        return list(csv.DictReader(f)), proc


def test_python_evaluation_matches_the_binary(exe, policy, tmp_path):
    cfg = short_config(tmp_path, 1.0)
    rows, _ = binary_cells(exe, policy, cfg, tmp_path / "bin")
    res = evaluate(policy, config=cfg, episode_s=0, out=tmp_path / "py", **ARGS)
    assert "| terrain | level |" in res.table
    assert [(c["terrain"], c["level"]) for c in res.cells] == [("straight", 1), ("straight", 5)]
    for row, cell in zip(rows, res.cells):
        m = cell["metrics"]
        assert float(row["success_rate"]) == pytest.approx(m["success_rate"], abs=1e-12)
        assert float(row["mean_power_w"]) == pytest.approx(m["mean_power_w"], rel=1e-9)
        assert int(row["falls"]) == m["falls"] and int(row["timeouts"]) == m["timeouts"]
    # With `out`, the same files as the binary's, byte for byte.
    assert (tmp_path / "py" / "metrics.csv").read_text() == (tmp_path / "bin" / "metrics.csv").read_text()
    assert (tmp_path / "py" / "episodes.csv").read_text() == (tmp_path / "bin" / "episodes.csv").read_text()


def test_a_checkpoint_is_evaluated_as_its_export(policy, tmp_path):
    run = policy.parents[1] / "runs" / "untrained"
    cfg = short_config(tmp_path, 1.0)
    a = evaluate(policy, config=cfg, episode_s=0, **ARGS)
    b = evaluate(run / "checkpoints" / "latest.pt", config=cfg, episode_s=0, **ARGS)
    assert [c["metrics"] for c in a.cells] == [c["metrics"] for c in b.cells]


def test_a_torch_module_is_evaluated_as_the_checkpoint_it_holds(policy, tmp_path):
    from stairdog.export import load_policy

    run = policy.parents[1] / "runs" / "untrained"
    cfg = short_config(tmp_path, 1.0)
    _, _, module = load_policy(run / "checkpoints" / "latest.pt")
    module.train()
    a = evaluate(module, config=cfg, episode_s=0, **ARGS)
    b = evaluate(run / "checkpoints" / "latest.pt", config=cfg, episode_s=0, **ARGS)
    assert [c["metrics"] for c in a.cells] == [c["metrics"] for c in b.cells]
    assert module.training, "the module's train/eval mode is left as it was"


def test_a_module_with_the_wrong_output_is_a_clear_error(policy):
    import torch

    with pytest.raises(ValueError, match=r"cannot take observations \[batch, \d+\]"):
        evaluate(torch.nn.Linear(10, 12), terrain="straight", levels=1, episodes=1)
    with pytest.raises(ValueError, match=r"expected actions \[batch, 12\]"):
        evaluate(torch.nn.LazyLinear(3), terrain="straight", levels=1, episodes=1)


def test_overrides_and_task_names_reach_the_env(exe, policy, tmp_path):
    cfg = short_config(tmp_path, 1.0)
    plain, _ = binary_cells(exe, policy, cfg, tmp_path / "plain")
    pushed, proc = binary_cells(exe, policy, cfg, tmp_path / "pushed", "--set", "randomization.enabled=true",
                                "--set", "randomization.in_eval=true", "--set", "randomization.friction=[0.2, 0.2]")
    assert "with --set randomization.enabled=true" in proc.stdout
    assert [r["mean_power_w"] for r in plain] != [r["mean_power_w"] for r in pushed]
    res = evaluate(policy, config=cfg, episode_s=0, overrides={"randomization.enabled": True, "randomization.in_eval": True,
                                                               "randomization.friction": [0.2, 0.2]}, **ARGS)
    assert [c["metrics"]["mean_power_w"] for c in res.cells] == pytest.approx([float(r["mean_power_w"]) for r in pushed], rel=1e-9)
    # A task name for --config: the policy is checked against that config (a stage-2 one here).
    proc = run_eval(exe, "--policy", str(policy), "--config", "Stairdog-Straight-v0", "--terrain", "straight", "--levels", "1",
                    "--episodes", "1", "--record", "0", "--out", str(tmp_path / "task"))
    assert "neither a file nor a task name" not in proc.stderr
    assert proc.returncode == 0 and "env config from configs/stage2_straight.toml" in proc.stdout, proc.stderr
    proc = run_eval(exe, "--policy", str(policy), "--config", "Stairdog-Ladder-v0", "--out", str(tmp_path / "x"))
    assert proc.returncode == 2 and "neither a file nor a task name" in proc.stderr
    proc = run_eval(exe, "--policy", str(policy), "--set", "task.no_such=1", "--out", str(tmp_path / "y"))
    assert proc.returncode == 2 and "no_such" in proc.stderr


def test_bad_arguments_are_clear_errors(policy):
    with pytest.raises(ValueError, match="terrain"):
        evaluate(policy, terrain="ladder", levels=1, episodes=1)
    with pytest.raises(ValueError, match="record"):
        evaluate(policy, terrain="straight", levels=1, episodes=1, record=1)
    with pytest.raises(ConfigError, match="range"):
        parse_levels("4-2")
    assert parse_levels("2-4,6") == [2, 3, 4, 6] and parse_levels(3) == [3]
