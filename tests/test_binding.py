"""The VecEnv binding's Python contract (docs/architecture.md): attributes, shapes, the info dict,
and the errors it raises for bad input. Runs against `env_cls` (the test double for now)."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from conftest import STAGE1

pytestmark = pytest.mark.binding

N = 4


@pytest.fixture
def env(env_cls):
    return env_cls(str(STAGE1), N, seed=1, threads=1)


def buffers(env):
    n = env.num_envs
    return (
        np.zeros((n, env.obs_dim), np.float32),
        np.zeros(n, np.float32),
        np.zeros(n, bool),
        np.zeros(n, bool),
    )


def test_attributes_follow_the_contract(env):
    assert env.num_envs == N
    assert (env.obs_dim, env.action_dim, env.proprio_dim) == (521, 12, 80)
    assert tuple(env.height_map_shape) == (1, 21, 21)
    names = [s[0] for s in env.obs_layout]
    assert names == [
        "base_lin_vel", "base_ang_vel", "projected_gravity", "joint_pos", "joint_vel",
        "last_action", "goal", "foot_heights", "height_grid",
    ]
    offsets = [s[1] for s in env.obs_layout]
    sizes = [s[2] for s in env.obs_layout]
    assert offsets == list(np.cumsum([0] + sizes[:-1]))
    assert sum(sizes[:-1]) == 80 and sizes[-1] == 441
    assert env.step_dt == pytest.approx(0.02)
    assert env.max_episode_length > 0
    assert env.action_scale > 0
    dj = np.asarray(env.default_joint_pos)
    assert dj.dtype == np.float32 and dj.shape == (12,)
    assert len(env.joint_names) == 12 and len(set(env.joint_names)) == 12
    assert len(env.reward_terms) > 0
    tomllib.loads(env.config_toml)  # the resolved config is TOML


def test_reset_and_step_shapes(env):
    obs = env.reset()
    assert obs.shape == (N, 521) and obs.dtype == np.float32 and np.isfinite(obs).all()
    obs, rew, term, trunc, info = env.step(np.zeros((N, 12), np.float32))
    assert obs.shape == (N, 521) and obs.dtype == np.float32
    assert rew.shape == (N,) and rew.dtype == np.float32
    assert term.dtype == np.bool_ and trunc.dtype == np.bool_
    assert "episode" in info and "count" in info["episode"]
    assert isinstance(info["curriculum/mean_level"], float)
    hist = np.asarray(info["curriculum/level_hist"])
    assert hist.dtype == np.int64 and hist.shape == (10,) and hist.sum() == N
    assert isinstance(info["non_finite_resets"], int)


def test_step_into_writes_the_callers_arrays(env):
    env.reset()
    obs, rew, term, trunc = buffers(env)
    obs[:] = np.nan
    ids = [id(a) for a in (obs, rew, term, trunc)]
    info = env.step_into(np.zeros((N, 12), np.float32), obs, rew, term, trunc)
    assert [id(a) for a in (obs, rew, term, trunc)] == ids
    assert np.isfinite(obs).all() and np.isfinite(rew).all()
    assert "episode" in info


def test_episodes_end_and_report_means(env):
    env.reset()
    obs, rew, term, trunc = buffers(env)
    ended = 0
    for _ in range(env.max_episode_length + 1):
        info = env.step_into(np.zeros((N, 12), np.float32), obs, rew, term, trunc)
        ep = info["episode"]
        if ep["count"] > 0:
            ended += ep["count"]
            for key in ("episode/length_s", "episode/success", "episode/fall", "episode/timeout"):
                assert key in ep
            for term_name in env.reward_terms:
                assert f"reward/{term_name}" in ep
            assert 0.0 <= ep["episode/fall"] + ep["episode/timeout"] <= 1.0 + 1e-6
    assert ended >= N  # every env finished at least one episode within max_episode_length + 1 steps


@pytest.mark.parametrize(
    "bad, what",
    [
        (np.zeros((N, 12), np.float64), "float32|dtype"),
        (np.zeros((N, 11), np.float32), "shape"),
        (np.zeros((N + 1, 12), np.float32), "shape"),
        (np.asfortranarray(np.zeros((N, 12), np.float32)), "contiguous"),
        (np.zeros((N, 24), np.float32)[:, ::2], "contiguous"),
        (np.full((N, 12), np.nan, np.float32), "finite"),
        (np.full((N, 12), np.inf, np.float32), "finite"),
    ],
)
def test_bad_actions_raise_value_error_naming_the_problem(env, bad, what):
    env.reset()
    with pytest.raises(ValueError, match=what):
        env.step(bad)
    with pytest.raises(ValueError, match=what):
        env.step_into(bad, *buffers(env))


def test_bad_output_buffers_raise_value_error(env):
    env.reset()
    act = np.zeros((N, 12), np.float32)
    obs, rew, term, trunc = buffers(env)
    with pytest.raises(ValueError):
        env.step_into(act, obs.astype(np.float64), rew, term, trunc)
    with pytest.raises(ValueError):
        env.step_into(act, obs[:, :100], rew, term, trunc)
    with pytest.raises(ValueError):
        env.step_into(act, obs, rew.astype(np.float64), term, trunc)
    with pytest.raises(ValueError):
        env.step_into(act, obs, rew, term.astype(np.uint8), trunc)
    obs.flags.writeable = False
    with pytest.raises(ValueError):
        env.step_into(act, obs, rew, term, trunc)


def test_non_array_actions_are_rejected(env):
    env.reset()
    with pytest.raises((TypeError, ValueError)):
        env.step([[0.0] * 12] * N)


def test_missing_config_names_the_file(env_cls, tmp_path):
    missing = tmp_path / "no_such_config.toml"
    with pytest.raises((OSError, ValueError), match="no_such_config"):
        env_cls(str(missing), N)
