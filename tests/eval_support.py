"""Helpers shared by the evaluation tests (test_eval_*, test_mcap*, test_analysis*): the `eval`
binary, an untrained exported policy, and one small recorded evaluation run.

Each is made once per pytest session and cached under pytest's base temp folder, so the test
modules that need them share them.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _cached(tmp_path_factory: pytest.TempPathFactory, name: str) -> tuple[Path, bool]:
    """A session-wide folder `name`, and whether it is already complete."""
    folder = tmp_path_factory.getbasetemp() / name
    return folder, (folder / ".done").exists()


def eval_binary(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The `eval` executable, built with cargo in the release profile (a no-op after scripts/test's
    `cargo test --release` built it)."""
    folder, done = _cached(tmp_path_factory, "eval-bin")
    if done:
        return Path((folder / "path").read_text())
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.skip("cargo is not installed")
    proc = subprocess.run(
        [cargo, "build", "--release", "-p", "stairdog-rl", "--bin", "eval", "--message-format=json"],
        cwd=REPO, capture_output=True, text=True, check=False,
    )
    if proc.returncode != 0:
        raise RuntimeError(f"cargo build --release --bin eval failed:\n{proc.stderr[-4000:]}")
    exe = None
    for line in proc.stdout.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg.get("target", {}).get("name") == "eval" and msg.get("executable"):
            exe = msg["executable"]
    assert exe, "cargo reported no eval executable"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "path").write_text(exe)
    (folder / ".done").touch()
    return Path(exe)


def untrained_policy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """`policies/untrained.onnx` (+ sidecar JSON) exported by `python -m stairdog.export` from a
    freshly initialised checkpoint of the real env (so its card matches the env)."""
    folder, done = _cached(tmp_path_factory, "untrained-policy")
    onnx = folder / "policies" / "untrained.onnx"
    if done:
        return onnx
    import torch

    from stairdog import VecEnv, export
    from stairdog.config import load_config, resolved_config_text
    from stairdog.runner import Trainer
    from stairdog.runs import RunDir

    config = REPO / "configs" / "stage1_pyramid.toml"
    cfg = load_config(config)
    runner = dataclasses.replace(cfg.runner, num_envs=2, device="cpu", seed=7)
    env = VecEnv(str(config), 2, seed=0, threads=1)
    torch.manual_seed(7)
    trainer = Trainer(env, cfg.ppo, runner, "cpu")
    run = RunDir.create(folder / "runs", "untrained")
    trainer.attach(run, resolved_config_text(env.config_toml, cfg.ppo, runner))
    trainer.save(deliver_sigint=False)
    assert export.main([str(run.root), "--out", str(onnx)]) == 0
    (folder / ".done").touch()
    return onnx


def short_config(folder: Path, episode_s: float) -> Path:
    """An env config like configs/eval.toml with `episode_s`-second episodes (pass `--episode-s 0`
    with it, or the protocol's 20 s time-out overrides it)."""
    path = folder / f"eval_{episode_s:g}s.toml"
    path.write_text(f'base = {json.dumps(str(REPO / "configs" / "eval.toml"))}\n\n[task]\nepisode_length_s = {episode_s}\n')
    return path


def run_eval(exe: Path, *args: str, timeout: float = 600) -> subprocess.CompletedProcess[str]:
    """Run `eval ARGS` from the repository root (no progress bar)."""
    return subprocess.run([str(exe), "--quiet", *args], cwd=REPO, capture_output=True, text=True, timeout=timeout, check=False)


RECORDED_RUN_ARGS = ["--terrain", "straight,spiral", "--levels", "1,6", "--episodes", "3", "--envs", "3", "--record", "2", "--seed", "5"]
"""The small recorded run the MCAP and replay tests read (4 cells x 3 episodes, 2 recorded)."""


def recorded_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Results folder of one small `eval --record 2` run with the untrained policy and 2 s
    episodes: metrics.csv, metrics.json, episodes.csv and mcap/<terrain>_L<level>.mcap."""
    folder, done = _cached(tmp_path_factory, "recorded-run")
    out = folder / "results"
    if done:
        return out
    exe, policy = eval_binary(tmp_path_factory), untrained_policy(tmp_path_factory)
    folder.mkdir(parents=True, exist_ok=True)
    cfg = short_config(folder, 2.0)
    proc = run_eval(exe, "--policy", str(policy), "--config", str(cfg), "--episode-s", "0", "--out", str(out), *RECORDED_RUN_ARGS)
    assert proc.returncode == 0, proc.stderr
    (folder / "stdout.txt").write_text(proc.stdout)
    (folder / ".done").touch()
    return out

