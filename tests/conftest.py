"""Shared fixtures for the Python tests.

Every test that needs an env gets it through the `env_cls` fixture. It returns the numpy test
double (tests/fake_env.py) until the Rust binding lands; then switch `ENV_BACKEND` below to
"native" (or run with `STAIRDOG_TEST_ENV=native`). Tests marked `binding` pin the binding's own
contract (errors, shapes, info dict): they are the ones to run against the real binding.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "python"))  # use the checkout's package without installing it

import torch  # noqa: E402

torch.set_num_threads(1)  # the test machine is small and shared

# The real binding by default; STAIRDOG_TEST_ENV=fake runs the learner tests on the numpy double.
ENV_BACKEND = os.environ.get("STAIRDOG_TEST_ENV", "native")

STAGE1 = REPO / "configs" / "stage1_pyramid.toml"


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "binding: pins the VecEnv binding's contract; run against the real binding")


@pytest.fixture(scope="session")
def env_cls():
    """The VecEnv class under test (see ENV_BACKEND)."""
    if ENV_BACKEND == "native":
        from stairdog import VecEnv

        return VecEnv
    from fake_env import FakeVecEnv

    return FakeVecEnv


@pytest.fixture(scope="session")
def make_env(env_cls):
    """`make_env(config, num_envs, seed=0, threads=0)` as train.main expects it."""

    def make(config: str, num_envs: int, seed: int = 0, threads: int = 0):
        return env_cls(config, num_envs, seed=seed, threads=threads)

    return make


def write_config(folder: Path, name: str = "tiny.toml", ppo: dict | None = None, runner: dict | None = None) -> Path:
    """A config inheriting the stage-1 file, with small learner overrides for fast tests."""
    from stairdog.config import dump_table

    runner_table = {"num_envs": 16, "max_iterations": 2, "save_interval": 1, "device": "cpu", "progress_bar": False}
    runner_table["runs_dir"] = str(folder / "runs")
    runner_table.update(runner or {})
    text = f"base = {json.dumps(str(STAGE1))}\n\n"
    if ppo:
        text += dump_table("ppo", ppo) + "\n"
    text += dump_table("runner", runner_table)
    path = folder / name
    path.write_text(text)
    return path


@pytest.fixture(scope="session")
def exe(tmp_path_factory):
    """The `eval` executable (tests/eval_support.py builds it once per session)."""
    from eval_support import eval_binary

    return eval_binary(tmp_path_factory)


@pytest.fixture(scope="session")
def policy(tmp_path_factory):
    """An untrained exported policy whose card matches the env (tests/eval_support.py)."""
    from eval_support import untrained_policy

    return untrained_policy(tmp_path_factory)


@pytest.fixture
def tiny_config(tmp_path: Path) -> Path:
    """A 16-env, 2-iteration CPU config writing runs under tmp_path/runs."""
    return write_config(tmp_path)
