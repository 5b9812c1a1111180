"""`stairdog.make_vec`: a Gymnasium vector env over the Rust env (spaces, seeding, same-step
autoreset with `final_obs`), and `gymnasium.make_vec` on the registered task names."""

from __future__ import annotations

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import data_equivalence  # noqa: E402

import stairdog  # noqa: E402
import stairdog.vector  # noqa: E402  (registers the task names with gymnasium)
from stairdog.config import ConfigError  # noqa: E402

SHORT = {"task.episode_length_s": 0.1, "task.variants_per_level": 1}  # 5-step episodes


def test_spaces_and_the_step_contract():
    envs = stairdog.make_vec("Stairdog-Straight-v0", num_envs=3, seed=0, threads=1, overrides=SHORT)
    assert isinstance(envs, gym.vector.VectorEnv)
    assert envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.SAME_STEP
    assert envs.single_observation_space.shape == (envs.native.obs_dim,)
    assert envs.action_space.shape == (3, 12) and envs.observation_space.shape == (3, envs.native.obs_dim)
    obs, info = envs.reset(seed=1)
    assert obs.dtype == np.float32 and envs.observation_space.contains(obs) and info == {}
    envs.action_space.seed(0)
    obs, rew, term, trunc, info = envs.step(envs.action_space.sample())
    assert rew.shape == (3,) and rew.dtype == np.float32 and term.dtype == bool and trunc.dtype == bool
    with pytest.raises(ValueError, match="shape"):
        envs.step(np.zeros((2, 12), np.float32))
    envs.close()


def test_same_seed_same_observations_and_steps():
    a = stairdog.make_vec("Stairdog-Pyramid-v0", num_envs=2, seed=0, threads=1, overrides=SHORT)
    b = stairdog.make_vec("Stairdog-Pyramid-v0", num_envs=2, seed=5, threads=2, overrides=SHORT)
    oa, _ = a.reset(seed=42)
    ob, _ = b.reset(seed=42)
    assert data_equivalence(oa, ob, exact=True)
    acts = np.random.default_rng(0).uniform(-1, 1, (4, 2, 12)).astype(np.float32)
    for act in acts:
        assert data_equivalence(a.step(act)[:4], b.step(act)[:4], exact=True)
    oc, _ = a.reset(seed=43)
    assert not np.array_equal(oa, oc)


def test_an_ended_episode_reports_its_final_observation():
    envs = stairdog.make_vec("Stairdog-Straight-v0", num_envs=2, seed=0, threads=1, overrides=SHORT)
    envs.reset(seed=0)
    act = np.full((2, 12), 0.3, np.float32)  # every step's action, so the last one is known
    la = next(slice(o, o + n) for name, o, n in envs.native.obs_layout if name == "last_action")
    seen = 0
    for _ in range(12):
        obs, _, term, trunc, info = envs.step(act)
        done = term | trunc
        if not done.any():
            assert "final_obs" not in info
            continue
        seen += 1
        assert np.array_equal(info["_final_obs"], done)
        for i in range(2):
            if done[i]:
                final = info["final_obs"][i]
                assert final.shape == obs[i].shape and np.isfinite(final).all()
                assert not np.array_equal(final, obs[i])  # obs[i] is the new episode's first
                # The ended episode's last observation saw the action; the new episode's none yet.
                assert np.allclose(final[la], 0.3) and np.all(obs[i][la] == 0.0)
            else:
                assert info["final_obs"][i] is None
    assert seen >= 2  # 5-step episodes in 12 steps


def test_gymnasium_make_vec_knows_the_task_names():
    envs = gym.make_vec("Stairdog-Spiral-v0", num_envs=2, seed=0, threads=1, overrides=SHORT)
    obs, _ = envs.reset(seed=0)
    assert isinstance(envs, stairdog.vector.StairdogVectorEnv) and obs.shape == (2, envs.native.obs_dim)


def test_bad_task_or_override_is_a_clear_error():
    with pytest.raises(ConfigError, match="neither a task"):
        stairdog.make_vec("Stairdog-Ladder-v0")
    with pytest.raises(ValueError, match="no_such_key"):
        stairdog.make_vec("Stairdog-Straight-v0", overrides={"task.no_such_key": 1})
