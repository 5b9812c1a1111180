"""The adapter from the numpy VecEnv to rsl_rl's VecEnv: observation groups, episode-end signals
(time-outs reach rsl_rl as `time_outs`, terminations only as `dones`), buffers and actions."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from conftest import STAGE1
from fake_env import FakeVecEnv, ScriptedEnv
from stairdog.config import PpoCfg
from stairdog.envs import HEIGHT_MAP, PROPRIO, RslEnvAdapter
from stairdog.models import build_algorithm


def adapter(env_cls=FakeVecEnv, n=4, **kw) -> RslEnvAdapter:
    return RslEnvAdapter(env_cls(str(STAGE1), n, seed=0, **kw), device="cpu")


def test_groups_have_the_right_shapes_and_are_views_of_the_flat_obs():
    a = adapter(ScriptedEnv)
    obs = a.get_observations()
    assert obs[PROPRIO].shape == (4, 80) and obs[PROPRIO].dtype == torch.float32
    assert obs[HEIGHT_MAP].shape == (4, 1, 21, 21)
    obs, _, _, _ = a.step(torch.zeros(4, 12))
    flat = a.env.last_obs
    assert np.array_equal(obs[PROPRIO].numpy(), flat[:, :80])
    # Row-major: row r, column c of the grid is obs[80 + 21 r + c].
    assert np.array_equal(obs[HEIGHT_MAP][:, 0].numpy(), flat[:, 80:].reshape(4, 21, 21))
    assert obs[HEIGHT_MAP][2, 0, 3, 5].item() == flat[2, 80 + 21 * 3 + 5]


def test_time_outs_and_terminations_map_to_rsl_rl_signals():
    # env 0 falls, env 1 times out, env 2 both at once (a fall), env 3 continues
    script = [([True, False, True, False], [False, True, True, False])]
    a = adapter(ScriptedEnv, script=script)
    _, _, dones, extras = a.step(torch.zeros(4, 12))
    assert dones.tolist() == [True, True, True, False]
    assert extras["time_outs"].tolist() == [False, True, False, False]
    assert a.episode_length_buf.tolist() == [0, 0, 0, 1]


def test_time_out_is_bootstrapped_by_rsl_rl_and_a_fall_is_not():
    script = [([True, False, False, False], [False, True, False, False])]
    a = adapter(ScriptedEnv, script=script)
    alg = build_algorithm(a.get_observations(), a, PpoCfg(), num_steps_per_env=2, device="cpu")
    with torch.inference_mode():
        obs = a.get_observations()
        alg.act(obs)
        values = alg.transition.values.clone().squeeze(1)
        obs, rew, dones, extras = a.step(alg.transition.actions)
        raw = rew.clone()
        alg.process_env_step(obs, rew, dones, extras)
    stored = alg.storage.rewards[0].squeeze(1)
    expected = raw.clone()
    expected[1] += PpoCfg().gamma * values[1]
    assert torch.allclose(stored, expected)
    assert values[1].abs() > 0  # otherwise the check above would not tell anything
    assert alg.storage.dones[0].squeeze(1).tolist() == [1, 1, 0, 0]


def test_episode_length_buf_counts_steps_and_resets():
    a = adapter(ScriptedEnv, script=[([False] * 4, [False] * 4)] * 2 + [([False, True, False, False], [False] * 4)])
    for _ in range(3):
        a.step(torch.zeros(4, 12))
    assert a.episode_length_buf.tolist() == [3, 0, 3, 3]
    assert a.max_episode_length == a.env.max_episode_length and a.num_actions == 12


def test_buffers_are_reused_and_a_returned_obs_survives_the_next_step():
    a = adapter(ScriptedEnv)
    ptrs = set()
    o1, r1, d1, _ = a.step(torch.zeros(4, 12))
    kept = o1[PROPRIO].clone(), r1.clone()
    ptrs.add(o1[PROPRIO].data_ptr())
    o2, _, _, _ = a.step(torch.ones(4, 12))
    ptrs.add(o2[PROPRIO].data_ptr())
    # rsl_rl stores the pre-step observation after the next step: it must still be intact.
    assert torch.equal(o1[PROPRIO], kept[0]) and torch.equal(r1, kept[1])
    assert not torch.equal(o1[PROPRIO], o2[PROPRIO])
    for _ in range(4):
        o, _, _, _ = a.step(torch.zeros(4, 12))
        ptrs.add(o[PROPRIO].data_ptr())
    assert len(ptrs) == 2  # two buffer sets, used in turn; nothing new per step


def test_actions_reach_the_env_as_float32_c_contiguous_copies():
    a = adapter(ScriptedEnv)
    acts = torch.arange(48, dtype=torch.float64).reshape(12, 4).T / 100.0  # non-contiguous float64
    a.step(acts)
    got = a.env.seen_actions[-1]
    assert a.env.seen_flags == (True, np.float32)
    assert np.allclose(got, acts.numpy().astype(np.float32))


def test_rsl_rl_log_has_namespaced_scalars_only_when_episodes_ended():
    a = adapter(n=64)
    saw_episode = False
    for _ in range(25):
        _, _, dones, extras = a.step(torch.zeros(64, 12))
        log = extras["log"]
        assert "curriculum/mean_level" in log
        assert all("/" in k for k in log)
        if bool(dones.any()):
            saw_episode = True
            assert "episode/length_s" in log and "reward/goal_distance_tanh" in log
        else:
            assert "episode/length_s" not in log
    assert saw_episode


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda e: setattr(e, "proprio_dim", 81), "proprio_dim"),
        (lambda e: setattr(e, "height_map_shape", (1, 20, 21)), "height_map_shape"),
        (lambda e: setattr(e, "obs_layout", e.obs_layout[::-1]), "starts at"),
        (lambda e: setattr(e, "obs_dim", 522), "obs_dim"),
    ],
)
def test_a_layout_the_adapter_cannot_split_is_an_error(change, message):
    env = FakeVecEnv(str(STAGE1), 2)
    change(env)
    with pytest.raises(ValueError, match=message):
        RslEnvAdapter(env)
