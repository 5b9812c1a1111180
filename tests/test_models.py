"""The paper's actor-critic from rsl_rl's CNNModel: one shared CNN encoder (128 features), two MLPs
of 128-128-64 with their own weights, and an optimizer that steps each parameter once."""

from __future__ import annotations

import warnings

import pytest
import torch
from rsl_rl.algorithms import PPO
from torch import nn

from conftest import STAGE1
from fake_env import FakeVecEnv
from stairdog.config import PpoCfg
from stairdog.envs import HEIGHT_MAP, RslEnvAdapter
from stairdog.models import build_actor, build_algorithm, rsl_train_cfg, unique_parameters


@pytest.fixture
def alg_env():
    env = RslEnvAdapter(FakeVecEnv(str(STAGE1), 8), device="cpu")
    torch.manual_seed(0)
    return build_algorithm(env.get_observations(), env, PpoCfg(), num_steps_per_env=4, device="cpu"), env


def linear_widths(mlp: nn.Module) -> list[tuple[int, int]]:
    return [(m.in_features, m.out_features) for m in mlp.modules() if isinstance(m, nn.Linear)]


def test_actor_and_critic_share_one_encoder_with_128_features(alg_env):
    alg, _ = alg_env
    assert alg.actor.cnns is alg.critic.cnns
    assert alg.actor.cnns[HEIGHT_MAP].output_dim == 128
    convs = [m for m in alg.actor.cnns[HEIGHT_MAP] if isinstance(m, nn.Conv2d)]
    pools = [m for m in alg.actor.cnns[HEIGHT_MAP] if isinstance(m, nn.MaxPool2d)]
    assert len(convs) == 3 and len(pools) == 2  # shallow conv + pooling
    x = torch.randn(5, 1, 21, 21)
    assert alg.actor.cnns[HEIGHT_MAP](x).shape == (5, 128)


def test_mlps_are_128_128_64_with_their_own_weights(alg_env):
    alg, _ = alg_env
    assert linear_widths(alg.actor.mlp) == [(208, 128), (128, 128), (128, 64), (64, 12)]
    assert linear_widths(alg.critic.mlp) == [(208, 128), (128, 128), (128, 64), (64, 1)]
    actor_mlp = {id(p) for p in alg.actor.mlp.parameters()}
    assert not actor_mlp & {id(p) for p in alg.critic.mlp.parameters()}


def test_rsl_rl_alone_would_give_adam_the_encoder_twice():
    # Why SharedEncoderPPO exists: plain rsl_rl PPO with share_cnn_encoders duplicates parameters.
    env = RslEnvAdapter(FakeVecEnv(str(STAGE1), 8), device="cpu")
    cfg = rsl_train_cfg(PpoCfg(), 4)
    cfg["algorithm"]["class_name"] = PPO
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plain = PPO.construct_algorithm(env.get_observations(), env, cfg, "cpu")
    params = plain.optimizer.param_groups[0]["params"]
    assert len(params) > len({id(p) for p in params})


def test_optimizer_holds_every_parameter_exactly_once(alg_env):
    alg, _ = alg_env
    params = [p for g in alg.optimizer.param_groups for p in g["params"]]
    ids = [id(p) for p in params]
    assert len(ids) == len(set(ids))
    assert set(ids) == {id(p) for p in unique_parameters(alg.actor, alg.critic)}
    encoder = {id(p) for p in alg.actor.cnns.parameters()}
    assert encoder <= set(ids)


def test_one_update_trains_encoder_and_both_mlps_and_steps_adam_once(alg_env):
    alg, env = alg_env
    snap = lambda mod: [p.detach().clone() for p in mod.parameters()]  # noqa: E731
    encoder, actor_mlp, critic_mlp = snap(alg.actor.cnns), snap(alg.actor.mlp), snap(alg.critic.mlp)
    obs = env.get_observations()
    with torch.inference_mode():
        for _ in range(4):
            actions = alg.act(obs)
            obs, rew, dones, extras = env.step(actions)
            alg.process_env_step(obs, rew, dones, extras)
        alg.compute_returns(obs)
    alg.update()
    moved = lambda mod, old: all(not torch.equal(p, q) for p, q in zip(mod.parameters(), old))  # noqa: E731
    assert moved(alg.actor.cnns, encoder)
    assert moved(alg.actor.mlp, actor_mlp)
    assert moved(alg.critic.mlp, critic_mlp)
    steps = {int(s["step"]) for s in alg.optimizer.state.values()}
    cfg = PpoCfg()
    assert steps == {cfg.num_learning_epochs * cfg.num_mini_batches}  # once per mini-batch, encoder included


def test_a_conv_stack_of_the_wrong_width_is_an_error():
    with pytest.raises(ValueError, match="cnn_features"):
        build_actor(PpoCfg(cnn_output_channels=[16, 32, 64]), 80, (1, 21, 21), 12)
    with pytest.raises(ValueError, match="cnn_kernel_sizes"):
        build_actor(PpoCfg(cnn_kernel_sizes=[5, 3]), 80, (1, 21, 21), 12)
