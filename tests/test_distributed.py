"""Data-parallel training with torchrun (2 CPU ranks, gloo): one run, its env steps counted over
both ranks, every rank's curriculum levels in the checkpoint, the ranks' weights identical, and a
resume that carries on; the metrics of the ranks merged by episode counts."""

from __future__ import annotations

import csv
import math
import subprocess
import sys

import pytest

from conftest import STAGE1
from stairdog.metrics import merge_rows
from stairdog.runs import load_checkpoint

pytest.importorskip("stairdog._native")


def torchrun(*args: str, cwd) -> subprocess.CompletedProcess[str]:
    cmd = [sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc-per-node=2", "-m", "stairdog.train", *args]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=600)


def test_two_ranks_train_one_run_and_resume_it(tmp_path):
    cfg = tmp_path / "tiny.toml"
    cfg.write_text(
        f'base = "{STAGE1}"\n[task]\nvariants_per_level = 1\n[ppo]\nnum_mini_batches = 2\nnum_learning_epochs = 1\n'
        f'[runner]\nnum_envs = 4\nnum_steps_per_env = 8\nsave_interval = 1\nthreads = 1\nprogress_bar = false\n'
        f'max_iterations = 3\nruns_dir = "{tmp_path / "runs"}"\ndevice = "cpu"\n'
    )
    proc = torchrun("--config", str(cfg), "--run-name", "dp", cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "2 ranks in sync at iteration 3" in proc.stdout
    run = tmp_path / "runs" / "dp"
    with open(run / "metrics.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["env_steps"]) for r in rows] == [64, 128, 192]  # 2 ranks x 4 envs x 8 steps
    _, ckpt = load_checkpoint(run)
    assert ckpt["world_size"] == 2 and len(ckpt["curriculum_levels"]) == 8
    assert (run / "command.txt").read_text().startswith("torchrun --nproc-per-node=2")
    proc = torchrun("--resume", str(run), "--max-iterations", "5", cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "2 ranks in sync at iteration 5" in proc.stdout
    with open(run / "metrics.csv", newline="") as f:
        assert [int(r["iteration"]) for r in csv.DictReader(f)] == [1, 2, 3, 4, 5]


def test_rank_metrics_merge_by_episode_counts():
    a = {"episode/count": 3.0, "episode/success": 1.0, "reward/x": 2.0, "episode/step_reward": 0.1, "curriculum/mean_level": 1.0,
         "curriculum/ended_level_0": 3.0, "curriculum/success_level_0": 1.0, "curriculum/fall_level_0": 0.0, "losses/value": 5.0}
    b = {"episode/count": 1.0, "episode/success": 0.0, "reward/x": 6.0, "episode/step_reward": 0.3, "curriculum/mean_level": 3.0,
         "curriculum/ended_level_0": 1.0, "curriculum/success_level_0": 0.0, "curriculum/fall_level_0": 1.0, "losses/value": 7.0}
    m = merge_rows([a, b])
    assert m["episode/count"] == 4 and m["episode/success"] == pytest.approx(0.75) and m["reward/x"] == pytest.approx(3.0)
    assert m["episode/step_reward"] == pytest.approx(0.2) and m["curriculum/mean_level"] == pytest.approx(2.0)
    assert m["curriculum/ended_level_0"] == 4 and m["curriculum/fall_level_0"] == pytest.approx(0.25)
    assert m["losses/value"] == 5.0  # rank 0's: the update is the same all-reduced one
    none = merge_rows([{**a, "episode/count": 0.0, "episode/success": math.nan}, {**b, "episode/count": 0.0, "episode/success": math.nan}])
    assert math.isnan(none["episode/success"])


def test_a_one_process_run_continues_as_two_ranks_with_the_same_batch(tmp_path):
    cfg = tmp_path / "tiny.toml"
    cfg.write_text(
        f'base = "{STAGE1}"\n[task]\nvariants_per_level = 1\n[ppo]\nnum_mini_batches = 2\nnum_learning_epochs = 1\n'
        f'[runner]\nnum_envs = 4\nnum_steps_per_env = 8\nsave_interval = 1\nthreads = 1\nprogress_bar = false\n'
        f'max_iterations = 2\nruns_dir = "{tmp_path / "runs"}"\ndevice = "cpu"\n'
    )
    one = subprocess.run([sys.executable, "-m", "stairdog.train", "--config", str(cfg), "--run-name", "mix"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=600)
    assert one.returncode == 0, one.stderr[-3000:]
    run = tmp_path / "runs" / "mix"
    _, before = load_checkpoint(run)
    proc = torchrun("--resume", str(run), "--num-envs", "2", "--max-iterations", "3", cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    with open(run / "metrics.csv", newline="") as f:
        assert [int(r["env_steps"]) for r in csv.DictReader(f)] == [32, 64, 96]  # 4 envs, then 2 ranks x 2
    _, after = load_checkpoint(run)
    assert len(after["curriculum_levels"]) == len(before["curriculum_levels"]) == 4
