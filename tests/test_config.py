"""The learner's config tables: defaults, `base` inheritance, strict keys, the resolved config file."""

from __future__ import annotations

import tomllib

import pytest

from conftest import STAGE1
from stairdog.config import (
    ConfigError,
    PpoCfg,
    RunnerCfg,
    load_config,
    resolved_config_text,
    table_dict,
)


def test_defaults_are_isaac_lab_go2_rough_and_the_papers_networks():
    ppo, runner = PpoCfg(), RunnerCfg()
    assert runner.num_steps_per_env == 24
    assert (ppo.num_learning_epochs, ppo.num_mini_batches) == (5, 4)
    assert ppo.learning_rate == 1e-3 and ppo.schedule == "adaptive" and ppo.desired_kl == 0.01
    assert (ppo.gamma, ppo.lam, ppo.clip_param, ppo.entropy_coef) == (0.99, 0.95, 0.2, 0.01)
    assert ppo.actor_hidden_dims == [128, 128, 64] == ppo.critic_hidden_dims
    assert ppo.cnn_features == 128 and ppo.share_cnn_encoder


def test_stage1_file_loads_with_its_values():
    cfg = load_config(STAGE1)
    assert cfg.ppo == PpoCfg()  # the file spells out the defaults
    assert cfg.runner.num_envs == 4096 and cfg.runner.max_iterations == 1500


def test_base_is_deep_merged_and_relative_to_the_file(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "a.toml").write_text("[ppo]\ngamma = 0.9\nlam = 0.8\n[runner]\nnum_envs = 8\n[terrain]\nkind = 'x'\n")
    (tmp_path / "sub" / "b.toml").write_text("base = '../a.toml'\n[ppo]\nlam = 0.7\n[runner]\nseed = 3\n")
    cfg = load_config(tmp_path / "sub" / "b.toml")
    assert (cfg.ppo.gamma, cfg.ppo.lam) == (0.9, 0.7)
    assert (cfg.runner.num_envs, cfg.runner.seed) == (8, 3)
    assert cfg.ppo.entropy_coef == PpoCfg().entropy_coef


def test_unknown_key_names_the_key_and_the_file(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[ppo]\nlearning_rat = 1e-3\n")
    with pytest.raises(ConfigError, match=r"bad\.toml.*'ppo\.learning_rat'"):
        load_config(p)
    p.write_text("[runner]\nnum_env = 3\n")
    with pytest.raises(ConfigError, match=r"'runner\.num_env'"):
        load_config(p)


def test_unknown_key_in_a_base_names_the_base(tmp_path):
    (tmp_path / "base.toml").write_text("[runner]\nbogus = 1\n")
    (tmp_path / "child.toml").write_text("base = 'base.toml'\n")
    with pytest.raises(ConfigError, match=r"base\.toml.*'runner\.bogus'"):
        load_config(tmp_path / "child.toml")


@pytest.mark.parametrize(
    "table, line, key",
    [
        ("ppo", "gamma = 'high'", "ppo.gamma"),
        ("ppo", "num_mini_batches = 4.5", "ppo.num_mini_batches"),
        ("ppo", "share_cnn_encoder = 1", "ppo.share_cnn_encoder"),
        ("ppo", "actor_hidden_dims = [128, 'x']", "ppo.actor_hidden_dims"),
        ("runner", "num_envs = true", "runner.num_envs"),
    ],
)
def test_wrong_types_name_the_key(tmp_path, table, line, key):
    p = tmp_path / "t.toml"
    p.write_text(f"[{table}]\n{line}\n")
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        load_config(p)


def test_int_is_accepted_for_a_float(tmp_path):
    p = tmp_path / "t.toml"
    p.write_text("[ppo]\nvalue_loss_coef = 2\n")
    v = load_config(p).ppo.value_loss_coef
    assert v == 2.0 and isinstance(v, float)


def test_base_cycle_and_missing_base_are_errors(tmp_path):
    (tmp_path / "a.toml").write_text("base = 'b.toml'\n")
    (tmp_path / "b.toml").write_text("base = 'a.toml'\n")
    with pytest.raises(ConfigError, match="cycle"):
        load_config(tmp_path / "a.toml")
    (tmp_path / "c.toml").write_text("base = 'nope.toml'\n")
    with pytest.raises(ConfigError, match="nope.toml"):
        load_config(tmp_path / "c.toml")


def test_invalid_toml_names_the_file(tmp_path):
    p = tmp_path / "broken.toml"
    p.write_text("[ppo\n")
    with pytest.raises(ConfigError, match="broken.toml"):
        load_config(p)


def test_resolved_config_round_trips(tmp_path):
    ppo = PpoCfg(learning_rate=3e-4, actor_hidden_dims=[64, 32], cnn_max_pool=[False, True, False])
    runner = RunnerCfg(run_name='we"ird\\name', init_from="runs/x/checkpoints/latest.pt", seed=7)
    env_part = "[terrain]\nkind = \"pyramid\"\n[[reward.terms]]\nname = \"a\"\n"
    text = resolved_config_text(env_part, ppo, runner)
    data = tomllib.loads(text)
    assert data["terrain"] == {"kind": "pyramid"} and data["reward"]["terms"] == [{"name": "a"}]
    assert data["ppo"] == table_dict(ppo) and data["runner"] == table_dict(runner)
    path = tmp_path / "resolved.toml"
    path.write_text(text)
    again = load_config(path)
    assert again.ppo == ppo and again.runner == runner


def test_resolved_config_refuses_an_unresolved_env_part():
    with pytest.raises(ConfigError, match="base"):
        resolved_config_text("base = 'x.toml'\n", PpoCfg(), RunnerCfg())
    with pytest.raises(ConfigError, match="differ"):
        resolved_config_text("[ppo]\ngamma = 0.5\n", PpoCfg(), RunnerCfg())


@pytest.mark.parametrize("path", sorted((STAGE1.parent).glob("*.toml")), ids=lambda p: p.name)
def test_every_shipped_config_has_valid_learner_tables(path):
    cfg = load_config(path)
    assert cfg.runner.num_steps_per_env > 0 and cfg.ppo.cnn_features == 128
