"""Task names and `--set` overrides: a name finds its shipped config, an override reaches the
run's resolved config, and a bad override is the same clear error as a bad file."""

from __future__ import annotations

import tomllib

import pytest

from conftest import write_config
from stairdog import train
from stairdog.config import ConfigError
from stairdog.tasks import configs_dir, nest, overrides_toml, parse_sets, resolve_task, tasks


def test_every_task_name_finds_a_shipped_config():
    names = tasks()
    assert set(names) >= {"Stairdog-Pyramid-v0", "Stairdog-Straight-v0", "Stairdog-LShaped-v0", "Stairdog-Spiral-v0"}
    for name, file in names.items():
        assert resolve_task(name) == configs_dir() / file and resolve_task(name).is_file()
    with pytest.raises(ConfigError, match="neither a task .*Stairdog-Straight-v0"):
        resolve_task("Stairdog-Stairs-v9")


def test_set_values_are_toml_with_bare_strings_allowed():
    got = parse_sets(["reward.weights.termination=-100", "runner.device=cuda", "task.terrains=[\"straight\"]", "obs.noise=false"])
    assert got == {"reward": {"weights": {"termination": -100}}, "runner": {"device": "cuda"}, "task": {"terrains": ["straight"]}, "obs": {"noise": False}}
    # Several items under one table merge; a later item wins for the same key.
    got = parse_sets(["reward.weights.termination=-100", "reward.weights.termination=-5", "reward.sigma_center_m=0.3"])
    assert got == {"reward": {"weights": {"termination": -5}, "sigma_center_m": 0.3}}
    for bad in ["novalue", "=3", "a..b=1"]:
        with pytest.raises(ConfigError, match="KEY=VALUE"):
            parse_sets([bad])


def test_dotted_and_nested_overrides_make_one_toml_document(tmp_path):
    tree = nest({"reward.weights.termination": -100.0, "reward": {"clip_negative_total": False}, "runner.num_envs": 8})
    assert tree == {"reward": {"weights": {"termination": -100.0}, "clip_negative_total": False}, "runner": {"num_envs": 8}}
    doc = tomllib.loads(overrides_toml(tmp_path / "c.toml", tree))
    assert doc["reward"]["weights"]["termination"] == -100.0 and doc["runner"]["num_envs"] == 8
    assert doc["base"] == str((tmp_path / "c.toml").resolve())
    with pytest.raises(ConfigError, match="top-level keys are tables"):
        overrides_toml(tmp_path / "c.toml", {"seed": 3})


def test_overrides_reach_the_runs_resolved_config(tmp_path, make_env):
    cfg = write_config(tmp_path)
    argv = ["--config", str(cfg), "--run-name", "o", "--set", "reward.weights.termination=-100", "--set", "runner.max_iterations=1"]
    assert train.main(argv, make_env=make_env) == 0
    resolved = tomllib.loads((tmp_path / "runs" / "o" / "config.toml").read_text())
    assert resolved["reward"]["weights"]["termination"] == -100.0
    assert resolved["runner"]["max_iterations"] == 1


def test_a_bad_override_is_an_error_naming_the_key(tmp_path, make_env, capsys):
    cfg = write_config(tmp_path)
    for key in ["ppo.gama=0.9", "reward.weights.no_such_term=1.0", "sim.decimation=0"]:
        assert train.main(["--config", str(cfg), "--set", key], make_env=make_env) == 2
        err = capsys.readouterr().err
        assert key.split("=")[0].split(".")[-1] in err, err
    assert not (tmp_path / "runs").exists()
